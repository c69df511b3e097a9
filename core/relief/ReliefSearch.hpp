#pragma once
// CPU versions of every method of ALGORITHMS.md §3, step for step as the shaders do them. They are the
// plain reference the GPU path is tested against, and they let tests predict where the unsafe
// methods must go wrong.
#include "core/relief/HeightField.hpp"
#include "core/relief/MaxMip.hpp"
#include "core/relief/Method.hpp"

#include <vector>

namespace relievo {

struct ViewRay {
    ReliefRay ray;        // entry and uv step per unit depth
    double viewZ = -1.0;  // tangent-space z of the normalised view direction (< 0)
    double viewX = 0.0, viewY = 0.0;
};

struct SearchResult {
    double t = 0.0;
    double u = 0.0, v = 0.0;
};

// What cone stepping did along one ray (for tests of its safety).
struct ConeTrace {
    std::vector<double> positions;  // t after each cone step
    bool landedInside = false;      // a cone step ended inside the solid
    double bracketStart = 0, bracketEnd = 0;
    bool fellBack = false;          // the cone steps ended above the surface: linear fallback
    std::vector<bool> probes;       // per position: an exact cell test (true) or a cone step
    bool exact = false;             // the loop ended with an exact cell intersection
};

// The cone loop's exact cell tests per ray (ALGORITHMS.md §3.6), beside its cone steps; the
// shader's CONE_EXACT_CELLS.
inline constexpr int coneExactCells = 16;

// `normals` (3 channels, signed) is needed by parallax-slope and parallax-iterative; `cones`
// (the cone map as a HeightField, read with nearest filtering as the shader does) by the cone
// methods.
class ReliefSearch {
public:
    ReliefSearch(const HeightField& field, const Image* normals = nullptr, const HeightField* cones = nullptr)
        : field_(field), normals_(normals), cones_(cones) {}
    // The minimum-depth pyramid of the same map, for Method::MaxMip (without it maxmip falls back
    // to HeightField::firstHit, the same answer without the pyramid).
    void setMaxMip(const MaxMipPyramid* pyramid) { maxmip_ = pyramid; }

    SearchResult run(Method method, const ViewRay& view, const StepCounts& steps) const;

    // The pieces, exposed for tests.
    // Linear search: samples t = i/N, i = 0..N; returns the first inside (tHit) and the one before.
    void linear(const ReliefRay& ray, int n, double& tAbove, double& tInside) const;
    double binary(const ReliefRay& ray, double tAbove, double tInside, int halvings) const;
    double secant(const ReliefRay& ray, double tAbove, double tInside, int steps) const;
    // Cone stepping (ALGORITHMS.md §3): returns the bracket to refine, [tAbove, tInside].
    // Whether coneSteps() may assume conservative cones (no surface test after a full cone step).
    // run() sets it from the method; the default (relaxed) tests after every step.
    void setRelaxedCones(bool relaxed) { conesRelaxed_ = relaxed; }
    void coneSteps(const ReliefRay& ray, const StepCounts& steps, double& tAbove, double& tInside,
                   ConeTrace* trace = nullptr) const;

private:
    void coneStepsFor(const ReliefRay& ray, const StepCounts& steps, bool relaxed, double& tAbove, double& tInside,
                      ConeTrace* trace) const;
    double normalZ(double u, double v) const;
    void normalAt(double u, double v, double n[3]) const;
    const HeightField& field_;
    const Image* normals_;
    const HeightField* cones_;
    bool conesRelaxed_ = true;
    const MaxMipPyramid* maxmip_ = nullptr;
};

}  // namespace relievo
