#pragma once
// Two rough, real-world-like depth maps of our own making (issue 13: benchmarks beside the demo
// wall): a weathered rock face and cracked dry ground. Procedural and deterministic (a seed),
// tileable, 0 = the highest point, 1 = the deepest (docs/ALGORITHMS.md §1.1).
#include "core/image/Image.hpp"

#include <cstdint>
#include <string>

namespace relievo {

enum class RoughMap { Rock, Cracks };

// "rock" or "cracks"; Error listing both otherwise.
RoughMap roughMapFromName(const std::string& name);
const char* roughMapName(RoughMap map);

// A size × size depth map (16 ≤ size ≤ 8192, a multiple of 16 so that the map tiles):
// - Rock: fractal (ridged) value noise over 7 octaves, normalised to [0, 1]: a broad relief with
//   sharp ridges and fine grain at every scale.
// - Cracks: jittered-grid Voronoi plates (about size/48 across) with slightly tilted, grainy tops
//   and narrow, deep cracks along the cell borders, normalised to [0, 1].
Image makeRoughMap(RoughMap map, int size, std::uint32_t seed = 1);

}  // namespace relievo
