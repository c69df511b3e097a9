#pragma once
// Distant lights sampled from a probe: unit directions toward each light in the probe frame
// (ALGORITHMS.md §1, before placement) and RGB powers (Σ radiance × solid angle over the light's region).
#include "core/Limits.hpp"
#include "core/image/Image.hpp"

#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace relievo {

struct SampledLight {
    glm::dvec3 direction{0, 0, 1};
    glm::dvec3 power{0};
};

inline constexpr int maxLightSetSize = limits::maxLightSetSize;

struct LightSet {
    std::string sampler = "median-cut";
    std::string probe;  // the probe's file, informative
    std::vector<SampledLight> lights;
    glm::dvec3 totalPower() const;
};

// JSON: {"format": 1, "sampler": ..., "probe": ..., "lights": [{"direction": [x,y,z], "power": [r,g,b]}]},
// numbers with 17 significant digits (they round-trip a double). Atomic write. Loading checks every
// light (unit direction; finite, non-negative powers that fit a float) and the count (1 to
// maxLightSetSize): an empty set is an error, not "no light".
void saveLightSetJson(const LightSet& set, const std::string& path);
LightSet loadLightSetJson(const std::string& path);
// 32-bit float EXR, n × 2, channels R G B: row 0 directions, row 1 powers.
void saveLightSetExr(const LightSet& set, const std::string& path);
LightSet loadLightSetExr(const std::string& path);

// By extension: .exr is the image form, anything else JSON.
LightSet loadLightSetFile(const std::string& path);

// Probe placement around the model (ALGORITHMS.md §1): world (tangent) frame T = +u, B = +v, N = out.
enum class ProbePlacement { Wall, Floor };
// The world direction of a probe-frame direction, after an azimuth rotation (degrees,
// counter-clockwise seen from above) of the probe about its z axis.
glm::dvec3 probeToWorld(const glm::dvec3& probeDirection, ProbePlacement placement, double azimuthDegrees);
glm::dvec3 worldToProbe(const glm::dvec3& worldDirection, ProbePlacement placement, double azimuthDegrees);

}  // namespace relievo
