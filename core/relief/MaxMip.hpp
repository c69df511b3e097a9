#pragma once
// Exact tracing with a minimum-depth pyramid (ALGORITHMS.md §3.11, method `maxmip`): the
// "maximum-height" pyramid of quadtree displacement mapping in this project's depth convention
// (depth grows down, so the highest point of a region is its smallest depth).
//
// Level 0 has one node per bilinear cell: cell (a, b) spans the texel centres a..a+1 and b..b+1
// and stores the smallest of the texels {a, (a+1) mod W} × {b, (b+1) mod H}. That is the exact
// minimum of the bilinear patch over the cell when tiling, and a lower bound of it otherwise (the
// clamped last cell repeats texel W-1), so one pyramid serves both modes. Level 0 is padded to
// powers of two per axis with a depth no ray reaches (noDepth); a node of level L + 1 is the
// minimum of its (up to) four children, down to one node at the top.
#include "core/relief/HeightField.hpp"

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace relievo {

class MaxMipPyramid {
public:
    // Depth of the padding nodes: beyond any ray depth (rays end at t = 1).
    static constexpr float noDepth = 1e30f;

    MaxMipPyramid() = default;
    // From a 1-channel depth map, rows top first (as Image stores them); `source` names it in
    // the Error thrown for an empty map or one with another channel count.
    explicit MaxMipPyramid(const Image& depth, const std::string& source = "the depth map");

    bool empty() const { return levels_.empty(); }
    int mapWidth() const { return w_; }    // texels of the depth map
    int mapHeight() const { return h_; }
    int levels() const { return int(levels_.size()); }
    int levelWidth(int level) const { return dims_[std::size_t(level)].first; }
    int levelHeight(int level) const { return dims_[std::size_t(level)].second; }
    // Node (a, b) of `level`, b counted from the bottom row (v grows with b), as GL stores it.
    float at(int level, int a, int b) const {
        return levels_[std::size_t(level)][std::size_t(b) * std::size_t(levelWidth(level)) + std::size_t(a)];
    }
    const std::vector<float>& level(int l) const { return levels_[std::size_t(l)]; }

private:
    int w_ = 0, h_ = 0;
    std::vector<std::pair<int, int>> dims_;
    std::vector<std::vector<float>> levels_;
};

// The shader's fixed bound on node visits (shaders/maxmip.glsl gets it as MAXMIP_MAX_ITERATIONS).
inline constexpr int maxMipIterations = 1024;

struct MaxMipTrace {
    RayHit hit;           // as HeightField::firstHit reports it
    int iterations = 0;   // node visits
    int fetches = 0;      // pyramid nodes + texels read (the shader's count)
    bool limited = false; // stopped by the iteration bound, above the surface
};

// The exact first hit of `ray` on `field` (HeightField::firstHit's answer), found by descending
// `pyramid` (built from the same map): skip every node whose minimum depth the ray passes
// before leaving it, solve the bilinear patch exactly in the cells it reaches.
MaxMipTrace traceMaxMip(const HeightField& field, const MaxMipPyramid& pyramid, const ReliefRay& ray,
                        int maxIterations = maxMipIterations);

}  // namespace relievo
