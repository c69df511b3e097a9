#pragma once
// Everything one frame depends on besides the textures: method, steps, camera, light, display.
// Plain data, shared by the renderer, the project files and the CLI. Ranges, JSON keys and
// what a change invalidates are in core/project/Parameters.hpp.
#include "core/relief/Method.hpp"

#include <glm/vec3.hpp>

namespace relievo {

// Orbit camera around the plane's centre (ALGORITHMS.md §1 plane: width 1, height H/W, normal +z).
struct OrbitCamera {
    double azimuth = 30.0;    // degrees, from +u toward +v
    double elevation = 60.0;  // degrees above the plane; 90 = straight down
    double distance = 1.6;    // plane widths
    double fovY = 45.0;       // vertical field of view, degrees
    double panX = 0.0, panY = 0.0;  // target offset on the plane (plane units)
    // The orbit centre (world units): the plane's centre, or a model's bounding-sphere centre
    // when the view frames it (render/Camera.hpp, frameSphere). The pan is added in x and y.
    double targetX = 0.0, targetY = 0.0, targetZ = 0.0;
    bool operator==(const OrbitCamera&) const = default;
};

struct Light {
    double azimuth = 135.0;   // direction toward the light, degrees
    double elevation = 45.0;
    bool isPoint = false;     // point light at `distance` from the centre (no falloff)
    double distance = 2.0;
    glm::vec3 color{1.0f};
    bool operator==(const Light&) const = default;
};

struct Material {
    float ambient = 0.1f;
    float specular = 0.3f;
    float shininess = 32.0f;
    bool operator==(const Material&) const = default;
};

enum class ToneMap { Clamp, Reinhard, Aces };

// How a light set's self-shadows are found (ALGORITHMS.md §11): a ray marched through the
// relief per light (the method's own search), or one horizon-map lookup per pixel shared by all
// lights (needs the horizon map; the renderer marches until it has one).
enum class ShadowMethod { March, Horizon };

// How the relief is lit: the single point/distant light, a light set sampled from an HDR probe
// (all lights in one pass, each with its relief self-shadow), or the probe's SH9 irradiance
// (fast, unshadowed).
enum class LightingMode { PointLight, LightSet, SH9 };

// What the viewport shows: the lit result, or one of the inputs at the method's hit point.
// Wireframe: the sampled macro triangles over the albedo; TangentFrame: the interpolated tangent
// (RGB = T·½ + ½ in world space); HoleMask: white where the surface has data, yellow where the colour
// map marks texels no photograph saw, black where a geometry image has no surface.
enum class DisplayMode { Shaded, Albedo, Normals, Depth, HitSteps, Wireframe, TangentFrame, HoleMask };

// Linear steps that grow toward grazing views (ALGORITHMS.md §3.7): n = mix(grazing, normal,
// cos θ_V), rounded, with `normal` = StepCounts::linear (the count straight down) and `grazing`
// the count as the ray approaches the plane. The GPU computes the same in 32-bit floats.
inline int adaptiveLinearSteps(int normal, int grazing, double cosTheta) {
    const double c = cosTheta < 0.0 ? 0.0 : (cosTheta > 1.0 ? 1.0 : cosTheta);
    const double n = grazing + (normal - grazing) * c;
    return int(n + 0.5) < 1 ? 1 : int(n + 0.5);
}

struct RenderSettings {
    Method method = Method::Relief;
    StepCounts steps;
    // Adaptive linear steps (on by default): steps.linear straight down, grazingLinearSteps at
    // grazing incidence; off, every ray takes steps.linear (the seed's fixed count).
    bool adaptiveSteps = true;
    int grazingLinearSteps = 64;
    // Filtered lookups at every scale (ALGORITHMS.md §3.10): mipmapped, trilinear and
    // anisotropic colour and normal maps, and the depth search of the linear-search methods at
    // the level of detail of the pixel's footprint. Off: level 0 everywhere, as before.
    bool filtering = true;
    double depthScale = 0.075;
    bool tiling = false;
    bool shadows = true;
    double shadowEpsilon = -1.0;  // < 0: shadowEpsilon(method, steps)
    ShadowMethod shadowMethod = ShadowMethod::March;
    // Light sets: lights whose luminance is below this fraction of the set's brightest light are
    // dropped (0 = keep all). A sky with a sun loses its faint lights and their shadow rays.
    double lightCutoff = 0.0;
    OrbitCamera camera;
    Light light;
    Material material;
    float exposure = 0.0f;  // EV
    ToneMap toneMap = ToneMap::Clamp;
    DisplayMode display = DisplayMode::Shaded;
    LightingMode lighting = LightingMode::PointLight;
    bool probeOnFloor = true;       // placement preset: floor (normal to the zenith) or wall
    double probeRotation = 0.0;     // degrees about the probe's z, counter-clockwise from above
    bool environmentBackground = false;  // draw the probe where no relief is
    glm::vec3 background{0.05f, 0.055f, 0.06f};  // linear, shown where no relief is
    // Defaulted, so a field added later takes part in every comparison (Document::edit drops
    // edits that compare equal).
    bool operator==(const RenderSettings&) const = default;
};

}  // namespace relievo
