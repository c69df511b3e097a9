#pragma once
// What LightSet.hpp promises of a set that loaded: 1 to maxLightSetSize lights, unit directions,
// finite, non-negative powers that fit a float.
#include "FuzzInput.hpp"

#include "core/lighting/LightSet.hpp"

#include <cfloat>
#include <cmath>

namespace relievo::fuzz {

inline void checkLightSet(const LightSet& set) {
    fuzzContract(!set.lights.empty() && set.lights.size() <= std::size_t(maxLightSetSize));
    for (const SampledLight& l : set.lights) {
        const glm::dvec3& d = l.direction;
        fuzzContract(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
        fuzzContract(std::fabs(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) - 1.0) < 1e-5);
        for (int c = 0; c < 3; ++c) fuzzContract(std::isfinite(l.power[c]) && l.power[c] >= 0.0 && l.power[c] <= FLT_MAX);
    }
}

}  // namespace relievo::fuzz
