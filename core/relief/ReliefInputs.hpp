#pragma once
// The inputs of one relief, loaded and checked together: depth, normals (computed by Sobel
// or supplied, or from a packed relief texture) and an optional colour map.
#include "core/image/ColorMap.hpp"
#include "core/image/DepthMap.hpp"
#include "core/Progress.hpp"

#include <string>
#include <vector>

namespace relievo {

struct ReliefInputOptions {
    std::string depthPath;       // may be empty when reliefPath is given (depth = its alpha)
    std::string colorPath;       // optional
    std::string normalsPath;     // optional supplied normal map
    std::string reliefPath;      // optional packed RGBA relief texture
    bool demo = false;           // use the procedural demo wall instead of files
    DepthOptions depth;
    double depthScale = 0.075;
    bool tiling = false;
    bool computeNormals = true;  // false: normals stay empty unless a file supplies them
};

struct ReliefInputs {
    Image depth;    // 1 channel
    Image normals;  // 3 channels, signed
    Image color;    // RGBA linear (A = data mask) or empty
    std::vector<std::string> warnings;
};

// Throws Error naming the file and the problem (unreadable, bad values, aspect mismatch...).
ReliefInputs loadReliefInputs(const ReliefInputOptions& options, Progress* progress = nullptr);

// Whether two images have the same aspect within rounding of one pixel.
bool sameAspect(int w1, int h1, int w2, int h2);

}  // namespace relievo
