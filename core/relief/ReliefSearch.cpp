#include "core/relief/ReliefSearch.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

void ReliefSearch::linear(const ReliefRay& ray, int n, double& tAbove, double& tInside) const {
    tAbove = 0.0;
    tInside = 1.0;
    for (int i = 0; i <= n; ++i) {
        // float, as the shader computes it: ties on planes at exactly i/N resolve alike.
        const double t = double(float(i) / float(n));
        if (field_.f(ray, t) <= 0.0) {
            tInside = t;
            tAbove = i > 0 ? double(float(i - 1) / float(n)) : 0.0;
            return;
        }
    }
}

double ReliefSearch::binary(const ReliefRay& ray, double lo, double hi, int halvings) const {
    for (int i = 0; i < halvings; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (field_.f(ray, mid) <= 0.0) hi = mid;
        else lo = mid;
    }
    return 0.5 * (lo + hi);
}

double ReliefSearch::secant(const ReliefRay& ray, double ta, double tb, int steps) const {
    if (tb <= ta) return tb;
    double fa = field_.f(ray, ta), fb = field_.f(ray, tb);
    double t = tb;
    for (int i = 0; i < steps; ++i) {
        const double denom = fa - fb;
        if (denom <= 0.0) break;
        t = ta + fa * (tb - ta) / denom;
        const double ft = field_.f(ray, t);
        if (ft > 0.0) ta = t, fa = ft;
        else tb = t, fb = ft;
        if (std::fabs(ft) < 1e-5) break;
    }
    return t;
}

void ReliefSearch::coneSteps(const ReliefRay& r, const StepCounts& steps, double& tAbove, double& tInside,
                             ConeTrace* trace) const {
    coneStepsFor(r, steps, conesRelaxed_, tAbove, tInside, trace);
}

void ReliefSearch::coneStepsFor(const ReliefRay& r, const StepCounts& steps, bool relaxed, double& tAbove,
                                double& tInside, ConeTrace* trace) const {
    // Horizontal travel per unit depth, in plane widths (the cone ratio's units).
    const double aspect = field_.aspect();
    const double rho = std::hypot(r.du, r.dv * aspect);
    const int W = field_.width(), H = field_.height();
    // A cone step shorter than a 1/8 texel of travel (or 1/1024 of the depth) gives way to the
    // exact test of the cell under the ray.
    const double minStep = std::min(rho > 0.0 ? 0.125 / (W * rho) : 1e30, 1.0 / 1024.0);
    double t = 0.0;
    tAbove = 0.0;
    tInside = 1.0;
    int cones = steps.cone, cells = coneExactCells;
    while (true) {
        const double u = r.u0 + t * r.du, v = r.v0 + t * r.dv;
        // The texel the ray is over, its centre, and the ray's distance from the apex's axis.
        const int ti = int(std::floor(u * W)), tk = int(std::floor(v * H));
        const int ci = field_.tiling() ? ti : std::clamp(ti, 0, W - 1), ck = field_.tiling() ? tk : std::clamp(tk, 0, H - 1);
        const double delta = std::hypot(u - (ci + 0.5) / W, (v - (ck + 0.5) / H) * aspect);
        const double dk = field_.texel(ci, ck), c = cones_ ? cones_->texel(ci, ck) : 0.0;
        const double s = rho + c > 0.0 ? (c * (dk - t) - delta) / (rho + c) : -1.0;
        if (s >= minStep) {
            if (cones == 0) break;
            --cones;
            const double next = std::min(t + s, 1.0);
            if (trace) trace->positions.push_back(next), trace->probes.push_back(false);
            // Conservative steps never enter the solid; relaxed ones may, once.
            if ((relaxed || next >= 1.0) && field_.f(r, next) <= 0.0) {
                tAbove = t;
                tInside = next;
                if (trace) trace->landedInside = true, trace->bracketStart = t, trace->bracketEnd = next;
                return;
            }
            t = next;
            continue;
        }
        // Close to the surface (or to a texel's corner): the exact intersection with the cell
        // under the ray, up to where it leaves the cell.
        if (cells == 0) break;
        --cells;
        double tHit, tExit;
        if (field_.cellHit(r, t, tHit, tExit)) {
            tAbove = tInside = tHit;
            if (trace) trace->exact = true, trace->landedInside = true, trace->bracketStart = trace->bracketEnd = tHit;
            if (trace) trace->positions.push_back(tHit), trace->probes.push_back(true);
            return;
        }
        if (trace) trace->positions.push_back(tExit), trace->probes.push_back(true);
        t = tExit;
        if (t >= 1.0) break;
    }
    // The steps ran out above the surface: linear steps on to the end of the volume.
    if (trace) trace->fellBack = true;
    const double dt = (1.0 - t) / steps.linear;
    tAbove = t;
    tInside = 1.0;
    for (int i = 1; i <= steps.linear; ++i) {
        const double s = t + i * dt;
        if (field_.f(r, s) <= 0.0) {
            tInside = s;
            tAbove = s - dt;
            return;
        }
    }
}

void ReliefSearch::normalAt(double u, double v, double n[3]) const {
    n[0] = 0, n[1] = 0, n[2] = 1;
    if (!normals_ || normals_->empty()) return;
    const Image& img = *normals_;
    const int W = img.width, H = img.height;
    const double X = u * W - 0.5, Yr = (1.0 - v) * H - 0.5;  // row coordinate from the top
    const int i = int(std::floor(X)), j = int(std::floor(Yr));
    const double fx = X - i, fy = Yr - j;
    auto idx = [&](int a, int size) { return field_.tiling() ? ((a % size) + size) % size : std::clamp(a, 0, size - 1); };
    double len = 0;
    for (int c = 0; c < 3; ++c) {
        const double a = img.at(idx(i, W), idx(j, H), c), b = img.at(idx(i + 1, W), idx(j, H), c);
        const double d = img.at(idx(i, W), idx(j + 1, H), c), e = img.at(idx(i + 1, W), idx(j + 1, H), c);
        n[c] = (a * (1 - fx) + b * fx) * (1 - fy) + (d * (1 - fx) + e * fx) * fy;
        len += n[c] * n[c];
    }
    len = std::sqrt(len);
    if (len > 0)
        for (int c = 0; c < 3; ++c) n[c] /= len;
}

double ReliefSearch::normalZ(double u, double v) const {
    double n[3];
    normalAt(u, v, n);
    return n[2];
}

SearchResult ReliefSearch::run(Method method, const ViewRay& view, const StepCounts& steps) const {
    const ReliefRay& r = view.ray;
    const double cosV = -view.viewZ;  // > 0
    double t = 0.0;
    switch (method) {
    case Method::Texture:
    case Method::Normal: t = 0.0; break;
    case Method::Parallax: t = field_.sample(r.u0, r.v0); break;
    case Method::ParallaxLimited: t = field_.sample(r.u0, r.v0) * cosV; break;
    case Method::ParallaxSlope: {
        // Intersect the ray with the tangent plane of the surface at the entry point.
        double n[3];
        normalAt(r.u0, r.v0, n);
        const double d0 = field_.sample(r.u0, r.v0);
        const double nv = n[0] * view.viewX + n[1] * view.viewY + n[2] * view.viewZ;
        t = -nv > 1e-4 ? d0 * n[2] * cosV / -nv : d0;
        t = std::clamp(t, 0.0, 1.0);
        break;
    }
    case Method::ParallaxIterative:
        for (int i = 0; i < steps.iterations; ++i) {
            const double u = r.u0 + t * r.du, v = r.v0 + t * r.dv;
            t += (field_.sample(u, v) - t) * normalZ(u, v) * cosV;
            t = std::clamp(t, 0.0, 1.0);
        }
        break;
    case Method::Linear: {
        double a, b;
        linear(r, steps.linear, a, b);
        t = b;
        break;
    }
    case Method::Binary: t = binary(r, 0.0, 1.0, steps.binary); break;
    case Method::Relief: {
        double a, b;
        linear(r, steps.linear, a, b);
        t = b > 0.0 ? binary(r, a, b, steps.binary) : 0.0;
        break;
    }
    case Method::Interval: {
        double a, b;
        linear(r, steps.linear, a, b);
        t = b > 0.0 ? secant(r, a, b, steps.secant) : 0.0;
        break;
    }
    case Method::Cone:
    case Method::ConeSecant:
    case Method::ConeConservative: {
        double a, b;
        coneStepsFor(r, steps, methodNeedsRelaxedCones(method), a, b, nullptr);
        if (b <= 0.0 || a == b) t = b;  // an exact hit (or the top)
        else t = method == Method::ConeSecant ? secant(r, a, b, steps.secant) : binary(r, a, b, steps.binary);
        break;
    }
    case Method::MaxMip:
        // The shader's trace (maxmip.glsl), with its iteration bound; exact, so its answer is
        // HeightField::firstHit's.
        t = maxmip_ ? traceMaxMip(field_, *maxmip_, r).hit.t : field_.firstHit(r).t;
        break;
    }
    return {t, r.u0 + t * r.du, r.v0 + t * r.dv};
}

}  // namespace relievo
