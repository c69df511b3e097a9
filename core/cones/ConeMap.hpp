#pragma once
// Cone maps (ALGORITHMS.md §4): per texel the ratio c = radius / height of an upward-opening cone
// with its apex on the surface at the texel's centre, horizontal distances in plane widths
// (texels / W on both axes) and heights in normalised depth.
//
// The definitions (definition version 2, "centre cones"):
//
// - The surface is the bilinear interpolation of texel centres, clamped (or wrapped when
//   tiling); its cells are the squares between four texel centres, including the border cells
//   whose corners are clamped. The apex of texel k is its centre p_k at its own depth d_k (the
//   bilinear surface passes through texel values at texel centres).
// - Conservative (Dummer): c_k = inf |x − p_k| / (d_k − d(x)) over every surface point x higher
//   than the apex (d(x) < d_k). The cone above the apex then holds no surface point: a ray
//   inside it is outside the solid.
// - Relaxed (Policarpo and Oliveira, in the bilinear-exact form of Bán et al.): only points that
//   a ray can leave the solid through constrain. A ray that starts anywhere over texel k's
//   square S_k (widened by 1/64 texel) moves away from its start q, so it leaves the solid only
//   where the surface falls away from q (∇d(x)·(x − q) > 0). c_k = inf over points x higher than
//   the apex that fall away from some q in S_k. A ray inside this cone crosses the surface at
//   most once (it may enter the solid, never leave it). Relaxed ≥ conservative texel by texel
//   (a subset of the same points).
// - Both are capped at maxRatio; flat maps get maxRatio.
//
// How they are used (the shader's cone step, ALGORITHMS.md §4): a ray point at depth t over
// texel k, δ plane widths from the apex's axis, is inside the cone while δ ≤ c_k (d_k − t); it
// may advance by s = (c_k (d_k − t) − δ) / (ρ + c_k), ρ the ray's horizontal travel per unit
// depth, and stay inside the cone. So the offset from the axis shrinks the step, not the cone.
//
// Computation: the infimum over each cell is bounded from below by branch and bound over
// sub-boxes of the cell (polar boxes in the four cells around the apex, where the ratio tends
// to the inverse slope), each box refined until its lower bound is within 3% of the ratio at
// its centre or it is 1/32 of a cell. The stored value is the smallest of these lower bounds:
// never wider than the definition, and close to it (ALGORITHMS.md §4.5 has the measured widths
// against a dense sampling of the definitions).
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

// The plain reference: every texel against every cell, the same per-cell bound. O(texels × cells).
Image computeConeMapBruteForce(const Image& depth, const ConeMapOptions& options);

// The definitions evaluated by dense sampling (n × n points per cell plus the cell corners,
// apex at the texel centre; relaxed: points falling away from the apex itself, as Bán et al.
// define it): an estimate of the exact cones from above (a sample can only miss the narrowest
// point). For measuring how wide the stored cones are; O(texels × cells × n²).
Image sampleConeDefinition(const Image& depth, const ConeMapOptions& options, int samplesPerCell);

// 64-bit hash of depth values and size (FNV-1a over the float bits), for cache keys.
std::uint64_t hashDepth(const Image& depth);

}  // namespace relievo
