#pragma once
// Measures a method's hits against the exact first intersection, pixel by pixel.
#include "core/relief/HeightField.hpp"
#include "core/image/Image.hpp"

#include <vector>

namespace relievo {

struct PixelHit {
    int x = 0, y = 0;
    ReliefRay ray;       // as the renderer traced it
    double t = 0;        // where the method stopped
    double u = 0, v = 0;
    bool valid = false;  // shown (not a silhouette)
    RayHit exact;        // the ground truth for the same ray
    double errorTexels = 0;  // max(|du|*W, |dv|*H) between method and exact hit
};

struct HitAccuracy {
    std::vector<PixelHit> pixels;  // covered pixels: the ray meets the plane and the exact hit is valid
    double fractionWithinOneTexel = 0;
    double meanErrorTexels = 0;
    double maxErrorTexels = 0;
};

// `rays`: entry.u, entry.v, step.u, step.v; `hits`: hit.u, hit.v, t, valid (4 channels each, as
// the renderer reads them back). Pixels with a zero step and entry are treated as uncovered.
HitAccuracy measureHits(const Image& rays, const Image& hits, const HeightField& field);

}  // namespace relievo
