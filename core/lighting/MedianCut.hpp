#pragma once
// Median-cut light sampling (Debevec 2005) with the deterministic rules of ALGORITHMS.md §5:
// - energy per pixel: Y = 0.2125 R + 0.7154 G + 0.0721 B times the pixel's solid angle;
// - a region splits along its longest dimension, its width measured as pixels × cos(latitude at
//   its centre) and its height in pixels (ties split along x), at the cut between two columns
//   (rows) that minimises |E_left − E_right| (ties take the lower index);
// - 2^k lights: k full rounds; other counts: ⌊log₂ n⌋ rounds, then the most energetic regions
//   split one at a time; a region of one pixel cannot split, and in its place the most energetic
//   region that can split does (so there are always exactly n lights, for maps of ≥ n pixels);
// - one light per region at its energy centroid (the Y·Ω-weighted mean of pixel centres), with
//   power = Σ RGB radiance × solid angle over the region. Total power = the map's integral.
#include "core/lighting/LightSet.hpp"
#include "core/Progress.hpp"

#include <array>
#include <vector>

namespace relievo {

struct CutRegion {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open pixel rectangle
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
};

struct MedianCutResult {
    LightSet lights;
    std::vector<CutRegion> regions;  // one per light, in the same order
};

// Fast: a summed-area table of the energy over bands of 16 rows (double precision, 1/16 of a
// per-pixel table) plus direct sums of the rows outside a region's whole bands; the lights'
// colours and centroids are then summed once over each final region. Reports exactly 0 as it
// starts and 1 when the lights are summed (relievo-cli lights times the cut between the two).
MedianCutResult medianCut(const Image& probe, int count, Progress* progress = nullptr);
// Plain reference: sums every pixel of a region directly. Same rules, same result.
MedianCutResult medianCutReference(const Image& probe, int count);

// Region overlay for display: the tone-mapped probe (exposure EV, sRGB) with region borders and
// a dot per light. RGB in [0,1].
Image medianCutOverlay(const Image& probe, const MedianCutResult& cut, double exposure = 0.0);

// Spherical-harmonic irradiance (Ramamoorthi & Hanrahan 2001): 9 RGB coefficients of the probe's
// radiance (probe frame), and the irradiance they give for a unit normal.
struct SH9 {
    std::array<glm::dvec3, 9> coefficients{};
    glm::dvec3 irradiance(const glm::dvec3& normal) const;
};
SH9 projectSH9(const Image& probe);
// The same for distant lights (each a delta of its power): SH9 of a saved light set.
SH9 projectSH9(const LightSet& lights);

// The probe's integral Σ RGB radiance × solid angle (double precision).
glm::dvec3 probeIntegral(const Image& probe);

}  // namespace relievo
