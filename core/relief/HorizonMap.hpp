#pragma once
// Horizon maps (ALGORITHMS.md §11): per texel centre p and azimuth sector j the steepest rise of
// the height field seen from p,
//
//     H_j(p) = max(0, max over r in (0, R] of (d(p) − d(p + r·u_j)) / r),
//
// with d the bilinear surface of HeightField.hpp (clamped or wrapped), u_j = (cos φ_j, sin φ_j)
// in plane units (φ_j = 2πj/S from +u toward +v; a texel is 1/W on both axes) and r in plane
// widths. H is depth per plane width, independent of the depth scale s: a light with tangent
// direction L is above p's horizon when L.z / |L.xy| > s·H(φ_L). Because d ≥ 0, a rise farther
// than d(p)·s·|L.xy|/L.z cannot block the light, so the whole-map range is exact for shadows.
#include "core/image/Image.hpp"
#include "core/Progress.hpp"

#include <cstdint>
#include <optional>
#include <string>

namespace relievo {

struct HorizonMapOptions {
    int sectors = 16;        // S, a multiple of 4 from 4 to 64
    bool tiling = false;
    double maxDistance = 0;  // R in plane widths; 0 = the whole map (tiling: one period; else the diagonal)
    int threads = 0;         // 0 = all cores
};

// S channels per texel (channel j = sector j), rows as the depth map's (row 0 at the top).
struct HorizonMap {
    Image slopes;
    int sectors() const { return slopes.channels; }
    bool empty() const { return slopes.empty(); }
};

// The fast generator: along each direction the samples spread out with distance (¼ texel up
// to 16 texels, r/64 beyond), and a profile stops once the map's highest point could not be
// steeper. Texels run in parallel (TBB). Throws Cancelled when `progress` asks; Error on bad input.
HorizonMap computeHorizonMap(const Image& depth, const HorizonMapOptions& options, Progress* progress = nullptr);

// The reference: the bilinear surface sampled every ¼ texel along every direction.
HorizonMap computeHorizonMapBruteForce(const Image& depth, const HorizonMapOptions& options);

// H at texture coordinate (u, v) toward azimuth phi (radians, plane frame): bilinear between
// texel centres, linear between the two nearest sectors; what the shader computes.
double horizonSlopeAt(const HorizonMap& map, bool tiling, double u, double v, double phi);

// Version of the definition above and of the fast generator; cache entries of another are ignored.
inline constexpr int horizonDefinitionVersion = 1;

// Horizon maps on disk: a small binary file (header "RLVHZN01", version, size, sectors, tiling,
// R, the depth's hash, a checksum of the data, then float32 values). Written atomically.
void writeHorizonMapFile(const std::string& path, const HorizonMap& map, const HorizonMapOptions& options,
                         std::uint64_t sourceHash);
// Throws Error naming the file and the problem (not a horizon map, truncated, checksum).
HorizonMap readHorizonMapFile(const std::string& path, HorizonMapOptions* options = nullptr,
                              std::uint64_t* sourceHash = nullptr);

// Computed horizon maps in the cone maps' cache folder (ConeCache::defaultFolder()), keyed by the
// depth and the options. A damaged or mismatched entry is removed and recomputed; `message`
// (if given) then says so.
HorizonMap horizonMapFor(const Image& depth, const HorizonMapOptions& options, const std::string& cacheFolder,
                         Progress* progress = nullptr, bool* fromCache = nullptr, std::string* message = nullptr);

}  // namespace relievo
