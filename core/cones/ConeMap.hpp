#pragma once
// Cone maps (ALGORITHMS.md §4): per texel the ratio c = radius / height of an upward-opening cone, with
// horizontal distances in plane widths (texels / W on both axes) and heights in normalised depth.
//
// The definition used here (both kinds), made safe for the bilinear surface and for a shader
// that reads the cone map with nearest filtering (GL_NEAREST) at any point:
//
// - Texel k's cone must hold for an apex at *every* surface point q of its footprint F_k, the
//   texel's own square (the points whose nearest texel is k), widened by 1/64 texel for the
//   GPU's rounding. d_F is the largest depth of the bilinear surface over F_k.
// - The surface is the bilinear interpolation of texel centres, clamped (or wrapped when
//   tiling); its cells are the squares between four texel centres, including the border cells
//   whose corners are clamped.
// - Near cells, the 4×4 cells around texel k: for a near cell C, with L the largest gradient
//   norm of the surface (depth per plane width, at cell corners) over the cells of the bounding
//   box of F_k and C, any q in F_k and x in C satisfy d(q) − d(x) ≤ L·|x − q| (the segment stays
//   in the box), so C allows c ≤ max(1/L, its distance bound below). For relaxed cones a
//   point that falls away from q and lies above it also satisfies d(q) − d(x) < G·|x − q|, G
//   the spread of the gradient over the box (max − min of each component), so C allows
//   c ≤ max(1/L, 1/G, distance bound): planes and gentle curvature constrain nothing.
// - Far cells C (all others): for q in F_k and x in C, |x − q| ≥ dist(F_k, C) and
//   d(q) − d(x) ≤ d_F − min depth of C, so C allows c ≤ dist(F_k, C) / (d_F − min depth of C).
// - Conservative (Dummer): every cell that rises above d_F constrains.
// - Relaxed (Policarpo and Oliveira, with the bilinear-exact view of Bán et al.): a ray that
//   starts on q's vertical axis can leave the solid only where the surface falls away from q
//   (∇d(x)·(x − q) > 0). A cell constrains only if it rises above d_F *and* may fall away from
//   some q of F_k, which is tested with interval bounds: the cell's gradient components
//   (linear over the cell, so bounded by their corner values) times the range of x − q.
// - c = min(maxRatio, all constraints); flat maps get maxRatio. Because each constraint is a
//   lower bound of the true ratio for every apex q in F_k, cone steps with either filter never
//   cross the surface (conservative) or never cross it twice (relaxed). Relaxed ≥ conservative
//   texel by texel, since relaxed uses a subset of the same constraints.
#include "core/image/Image.hpp"
#include "core/Progress.hpp"

#include <cstdint>
#include <string>

namespace relievo {

enum class ConeKind { Relaxed, Conservative };
const char* coneKindName(ConeKind k);

struct ConeMapOptions {
    ConeKind kind = ConeKind::Relaxed;
    bool tiling = false;
    double maxRatio = 1.0;
    int threads = 0;  // 0 = all cores
};

// The fast generator: a min-depth / gradient-bound quadtree over the cells prunes whole regions
// that cannot narrow the current cone; texels run in parallel (TBB). Same result as the brute
// force, bit for bit. Throws Cancelled when `progress` asks.
Image computeConeMap(const Image& depth, const ConeMapOptions& options, Progress* progress = nullptr);

// The plain reference: every texel against every cell. O(texels × cells).
Image computeConeMapBruteForce(const Image& depth, const ConeMapOptions& options);

// 64-bit hash of depth values and size (FNV-1a over the float bits), for cache keys.
std::uint64_t hashDepth(const Image& depth);

}  // namespace relievo
