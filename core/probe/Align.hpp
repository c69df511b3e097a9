#pragma once
// Two views of a mirrored ball → one light probe (docs/ALGORITHMS.md §6.3).
// Both inputs are latitude-longitude maps of the same size (§1.5), already unwrapped from the
// ball photos: view A defines the probe frame, view B is rotated onto it and the two are blended
// with a mask C: result = A·C + B·(1 − C).
//
// Rotation convention: r maps directions of B's frame onto A's frame. The feature seen at
// direction ω_b in B is seen at r·ω_b in A; equivalently B(ω) = A(r·ω).
#include "core/image/Image.hpp"

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace relievo {

class Progress;

// The same feature in both maps, in continuous pixel coordinates measured from the top-left
// corner (pixel centres at +0.5): x in [0, width], y in [0, height].
struct PointPair {
    glm::dvec2 a;  // in lat-long A
    glm::dvec2 b;  // in lat-long B
};

struct Rotation {
    glm::dmat3 r{1.0};               // B's frame → A's frame (see above)
    double rmsResidualDegrees = 0.0;  // over the pairs used: angle between r·ω_b and ω_a
    double maxResidualDegrees = 0.0;
    int inliers = 0;                  // pairs used for the final least-squares fit
};

// The exact least-squares rotation (Wahba's problem, solved by SVD of Σ ω_a ω_bᵀ with the
// reflection fix, i.e. Kabsch) minimising Σ |ω_a − r·ω_b|² over all pairs. Needs at least two
// pairs whose directions in A are not parallel (nor in B). Throws Error for fewer than two pairs,
// a non-positive size, coordinates outside the image or not finite, and degenerate pairs (all
// directions of A, or of B, within 0.5° of one line: coincident or antipodal points).
Rotation rotationFromPairs(const std::vector<PointPair>& pairs, int width, int height);

// Map B resampled into A's frame: out(ω) = B(rᵀ·ω), same size and channels as b. Bilinear lookup
// wrapping in φ and clamping rows at the poles, supersample × supersample samples per output
// pixel (1 to 8), rows in parallel. r must be a rotation (orthonormal, det +1, within 1e-6).
Image rotateLatLong(const Image& b, const glm::dmat3& r, int supersample = 2);

struct AutoAlignOptions {
    double inlierDegrees = 1.0;     // RANSAC inlier threshold: angle between r·ω_b and ω_a
    int maxIterations = 2000;       // RANSAC hypotheses at most (adaptive stop at 99.9 % confidence)
    int minInliers = 8;             // fewer consistent matches than this: Error
    double ratio = 0.75;            // Lowe's ratio test on the two nearest descriptors
    int maxFeatures = 4000;         // per map, strongest first
    std::uint32_t seed = 12345;     // RANSAC sampling (mt19937): results are deterministic
    // Optional masks (same size as the maps, 1 channel, or the luminance of 3–4): features are
    // kept only where the mask is ≥ 0.5, e.g. away from each ball's poorly sampled rim.
    Image maskA, maskB;
};

// Finds r automatically: both maps tone-mapped to 8 bits (log luminance stretched between its 1st
// and 99th percentiles), SIFT features (the maps wrapped by 1/8 of their width at the φ seam),
// ratio-test matches A → B, RANSAC over rotations from minimal samples of two matches, then
// least squares on all inliers (three rounds, re-collecting them). Throws Error "too few matching
// features (N); click two point pairs instead" when fewer than minInliers matches agree, Error for
// maps of different sizes or bad options, Cancelled when progress asks to stop.
Rotation alignAutomatically(const Image& a, const Image& b, const AutoAlignOptions& options = {},
                            Progress* progress = nullptr);

// result = A·C + B·(1 − C) per pixel and channel. a and bAligned have the same size and channels;
// mask has the same size, with 1 or 2 channels (the first is C) or 3 or 4 channels (C is the
// Rec. 709 luminance 0.2125 R + 0.7154 G + 0.0721 B; alpha ignored); C is clamped to [0, 1].
// Mismatched sizes or channels and non-finite mask values are errors naming both sizes.
Image blendProbes(const Image& a, const Image& bAligned, const Image& mask);

// The automatic blend mask C (1 channel, in [0, 1]) for two mirrored-ball views whose cameras look
// along forwardA and forwardB, both in A's probe frame (for B: r times its forward in B's frame).
// A ball photographed looking along f shows the directions near +f on its rim (poorly sampled)
// and the camera itself near −f. Each view's weight, with α₊ = angle(ω, f), α₋ = angle(ω, −f):
//   w(ω) = s((α₊ − rim) / feather) · s((α₋ − camera) / feather),  s(t) = smoothstep on [0, 1],
// so w = 0 within rimDegrees of f and within cameraDegrees of −f, 1 beyond a further
// featherDegrees. C = wA / (wA + wB), and 0.5 where both weights are 0.
Image proposeBlendMask(int width, int height, const glm::dvec3& forwardA, const glm::dvec3& forwardB,
                       double rimDegrees = 30.0, double cameraDegrees = 12.0, double featherDegrees = 20.0);

}  // namespace relievo
