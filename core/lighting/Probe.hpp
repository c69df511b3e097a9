#pragma once
// HDR environment maps in latitude-longitude form (ALGORITHMS.md §1): width = 2 × height, linear RGB,
// not mirrored seen from inside, the centre column looks along −x, z is up. Pixel (x, y) has
// polar angle θ = π(y + 0.5)/H, azimuth φ = 2π((x + 0.5)/W − 0.5), direction
// (−sin θ cos φ, sin θ sin φ, cos θ) and solid angle (2π/W)(π/H) sin θ.
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace relievo {

struct Probe {
    Image radiance;  // 3 channels, linear, >= 0
    std::vector<std::string> warnings;
};

// Loads EXR, Radiance .hdr or float TIFF. Negative values (lossy compression) are clamped to
// zero with a warning; NaN/Inf, a map that is not 2:1, or fewer than 3 channels (grey maps are
// accepted as grey) are errors naming the file.
Probe loadProbe(const std::string& path, const ImageLimits& limits = {});
// The same checks for an image in memory (`name` for messages).
Probe probeFromImage(Image image, const std::string& name);

// Direction in the probe frame at continuous pixel coordinates (x, y) measured from the top-left
// corner (pixel centres at +0.5).
glm::dvec3 probeDirection(double x, double y, int width, int height);
double pixelSolidAngle(int y, int width, int height);

// A procedural clear sky with a sun (Preetham et al. 1999 luminance distribution with a fixed
// blue tint, plus a sun disc of the given angular radius), in linear radiance; the ground below
// the horizon is a dim grey. Sun azimuth in degrees measured like the probe's φ (0 = the centre
// column, −x), elevation above the horizon. The disc is drawn by its covered fraction of each
// pixel, so its power Σ radiance × solid angle is sunRadiance × 2π(1 − cos r) wherever it lies
// (less what the ground hides).
struct SkyParameters {
    double sunAzimuth = 40.0;
    double sunElevation = 35.0;
    double turbidity = 3.0;
    double sunRadiance = 2.0e4;       // at the disc
    double sunRadiusDegrees = 0.27;
    double skyZenithRadiance = 0.6;
};
Image makeSkyProbe(int width, int height, const SkyParameters& p = {});
// The demo sky everywhere (studio, CLI, projects): 1024 x 512.
inline constexpr int demoSkyHeight = 512;

}  // namespace relievo
