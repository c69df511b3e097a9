#pragma once
// The per-pixel displacement methods of ALGORITHMS.md §3 and the step counts they share.
#include "core/Limits.hpp"
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace relievo {

enum class Method {
    Texture,
    Normal,
    Parallax,
    ParallaxLimited,
    ParallaxSlope,
    ParallaxIterative,
    Linear,
    Binary,
    Relief,
    Interval,
    Cone,              // relaxed cone stepping + binary refinement in the last bracket
    ConeSecant,        // relaxed cone stepping + secant refinement
    ConeConservative,  // conservative cone stepping + binary refinement
    MaxMip,            // exact trace down a minimum-depth pyramid (MaxMip.hpp)
};

inline constexpr std::array<Method, 14> allMethods = {
    Method::Texture,  Method::Normal,   Method::Parallax, Method::ParallaxLimited, Method::ParallaxSlope,
    Method::ParallaxIterative, Method::Linear, Method::Binary, Method::Relief, Method::Interval,
    Method::Cone,     Method::ConeSecant, Method::ConeConservative, Method::MaxMip};

std::string_view methodName(Method m);
std::optional<Method> parseMethod(std::string_view name);
std::string methodList();  // "texture, normal, ..." for help texts

// One value per kind of step, shared by every method that uses that kind (ALGORITHMS.md §3 defaults).
struct StepCounts {
    int linear = 10;
    int binary = 8;
    int secant = 2;
    int iterations = 4;  // iterative parallax
    int cone = 16;       // cone steps (besides up to coneExactCells exact cell tests, ReliefSearch.hpp)
    bool operator==(const StepCounts&) const = default;
};
inline constexpr int maxStepCount = limits::maxStepCount;

enum class StepKind { Linear, Binary, Secant, Iterations, Cone };
bool methodUses(Method m, StepKind k);
// Methods that search along the ray; only these get self-shadows (ALGORITHMS.md §3).
bool methodSearches(Method m);
// Methods that step with a cone map; `relaxedCones` tells which kind they need.
bool methodUsesConeMap(Method m);
bool methodNeedsRelaxedCones(Method m);

// Precision of the hit in ray depth t that a method's search guarantees on a surface it does
// not skip: the width of the last bracket it leaves. Used to size the shadow epsilon.
double methodResolution(Method m, const StepCounts& steps);
// Shadow test epsilon (ALGORITHMS.md §3): a light-ray hit counts as an occluder only when it lies
// above the shaded point by more than this in normalised depth.
double shadowEpsilon(Method m, const StepCounts& steps);

}  // namespace relievo
