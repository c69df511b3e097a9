#include "core/relief/Method.hpp"

#include <cmath>

namespace relievo {

namespace {
struct Entry {
    Method method;
    std::string_view name;
};
constexpr Entry names[] = {
    {Method::Texture, "texture"},          {Method::Normal, "normal"},
    {Method::Parallax, "parallax"},        {Method::ParallaxLimited, "parallax-limited"},
    {Method::ParallaxSlope, "parallax-slope"}, {Method::ParallaxIterative, "parallax-iterative"},
    {Method::Linear, "linear"},            {Method::Binary, "binary"},
    {Method::Relief, "relief"},            {Method::Interval, "interval"},
    {Method::Cone, "cone"},                {Method::ConeSecant, "cone-secant"},
    {Method::ConeConservative, "cone-conservative"},
    {Method::MaxMip, "maxmip"},
};
}  // namespace

std::string_view methodName(Method m) {
    for (const auto& e : names)
        if (e.method == m) return e.name;
    return "unknown";
}

std::optional<Method> parseMethod(std::string_view name) {
    for (const auto& e : names)
        if (e.name == name) return e.method;
    return std::nullopt;
}

std::string methodList() {
    std::string out;
    for (const auto& e : names) {
        if (!out.empty()) out += ", ";
        out += e.name;
    }
    return out;
}

bool methodUses(Method m, StepKind k) {
    const bool cone = methodUsesConeMap(m);
    switch (k) {
    // Linear steps also drive the cone methods' fallback when their cone steps end above the surface.
    case StepKind::Linear: return m == Method::Linear || m == Method::Relief || m == Method::Interval || cone;
    case StepKind::Binary: return m == Method::Binary || m == Method::Relief || m == Method::Cone || m == Method::ConeConservative;
    case StepKind::Secant: return m == Method::Interval || m == Method::ConeSecant;
    case StepKind::Iterations: return m == Method::ParallaxIterative;
    case StepKind::Cone: return cone;
    }
    return false;
}

bool methodSearches(Method m) {
    return m == Method::Linear || m == Method::Binary || m == Method::Relief || m == Method::Interval ||
           methodUsesConeMap(m) || m == Method::MaxMip;
}

bool methodUsesConeMap(Method m) { return m == Method::Cone || m == Method::ConeSecant || m == Method::ConeConservative; }
bool methodNeedsRelaxedCones(Method m) { return m == Method::Cone || m == Method::ConeSecant; }

double methodResolution(Method m, const StepCounts& s) {
    switch (m) {
    case Method::Linear: return 1.0 / s.linear;
    case Method::Binary: return std::ldexp(1.0, -s.binary);
    case Method::Relief: return std::ldexp(1.0 / s.linear, -s.binary);
    // False-position steps may keep one end of the bracket fixed where the surface curves, so
    // the only guarantee is the linear bracket itself.
    case Method::Interval: return 1.0 / s.linear;
    // Cone methods refine a bracket no longer than one linear step of their fallback; on
    // their usual path the bracket is a single cone step, which is shorter.
    case Method::Cone:
    case Method::ConeConservative: return std::ldexp(1.0 / s.linear, -s.binary);
    case Method::ConeSecant: return 1.0 / s.linear;
    // Exact: the hit is a root of the cell's quadratic, solved in float on the GPU; the rounding
    // of t there stays well below 2^-16 (a thousandth of a texel at the depth scales in use).
    case Method::MaxMip: return std::ldexp(1.0, -16);
    default: return 0.0;
    }
}

double shadowEpsilon(Method m, const StepCounts& s) {
    // The view search stops at most one resolution past the surface crossing, and the light
    // search meets the same surface at most one resolution past it, so a point compared with
    // itself differs by less than one resolution; the 0.01 floor absorbs the texture filter's
    // limited weight precision. Anything occluding by more (1% of the relief depth plus the
    // search's own resolution) casts a shadow, so there is no visible leak.
    // Interval mapping: its guaranteed bound (the linear step) would leak light under every
    // small occluder, so use its typical convergence instead, the bracket halved per secant
    // step (exact on planes; over 20 000 random rays at the defaults 2 exceeded it, by 1.5x).
    if (m == Method::Interval || m == Method::ConeSecant) return 0.01 + std::ldexp(1.0 / s.linear, -s.secant);
    return 0.01 + methodResolution(m, s);
}

}  // namespace relievo
