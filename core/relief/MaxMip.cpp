#include "core/relief/MaxMip.hpp"

#include "core/Error.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace relievo {

namespace {

int ceilPow2(int n) {
    int p = 1;
    while (p < n) p *= 2;
    return p;
}

// Rows [first, end) of `out` (width ow) from `rows` of the work: in parallel for big levels.
template <class F>
void forRows(int rows, std::size_t workPerRow, F&& f) {
    if (std::size_t(rows) * workPerRow < (std::size_t(1) << 16)) {
        f(0, rows);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, rows, 16), [&](const tbb::blocked_range<int>& r) { f(r.begin(), r.end()); });
}

}  // namespace

MaxMipPyramid::MaxMipPyramid(const Image& depth, const std::string& source) {
    if (depth.empty() || depth.width <= 0 || depth.height <= 0)
        throw Error("maxmip: " + source + " is empty: there is no surface to build the pyramid of");
    if (depth.channels != 1)
        throw Error("maxmip: " + source + " has " + std::to_string(depth.channels) +
                    " channels; the pyramid needs a 1-channel depth map");
    w_ = depth.width;
    h_ = depth.height;
    int pw = ceilPow2(w_), ph = ceilPow2(h_);
    dims_.push_back({pw, ph});
    levels_.emplace_back(std::size_t(pw) * std::size_t(ph), noDepth);
    // Level 0: cell (a, b) = min of texels {a, (a+1) mod W} × {b, (b+1) mod H}, b from the bottom
    // (image row h-1-b).
    {
        std::vector<float>& l0 = levels_[0];
        const int W = w_, H = h_;
        forRows(H, std::size_t(W), [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                const float* r0 = &depth.pixels[std::size_t(H - 1 - b) * std::size_t(W)];
                const float* r1 = &depth.pixels[std::size_t(H - 1 - (b + 1) % H) * std::size_t(W)];
                float* out = &l0[std::size_t(b) * std::size_t(pw)];
                for (int a = 0; a + 1 < W; ++a)
                    out[a] = std::min(std::min(r0[a], r0[a + 1]), std::min(r1[a], r1[a + 1]));
                out[W - 1] = std::min(std::min(r0[W - 1], r0[0]), std::min(r1[W - 1], r1[0]));
            }
        });
    }
    while (pw > 1 || ph > 1) {
        const int cw = std::max(1, pw / 2), ch = std::max(1, ph / 2);
        std::vector<float> next(std::size_t(cw) * std::size_t(ch));
        const std::vector<float>& prev = levels_.back();
        const int sx = pw > 1 ? 2 : 1, sy = ph > 1 ? 2 : 1;
        forRows(ch, std::size_t(cw), [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b)
                for (int a = 0; a < cw; ++a) {
                    float m = noDepth;
                    for (int j = 0; j < sy; ++j)
                        for (int i = 0; i < sx; ++i)
                            m = std::min(m, prev[std::size_t(b * sy + j) * std::size_t(pw) + std::size_t(a * sx + i)]);
                    next[std::size_t(b) * std::size_t(cw) + std::size_t(a)] = m;
                }
        });
        levels_.push_back(std::move(next));
        dims_.push_back({cw, ch});
        pw = cw;
        ph = ch;
    }
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// Smallest root of c2 t^2 + c1 t + c0 in [lo, hi], or NaN (the tolerances of HeightField's solver).
double smallestRootIn(double c2, double c1, double c0, double lo, double hi) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    double r[2] = {nan, nan};
    const double scale = std::max({std::fabs(c2), std::fabs(c1), std::fabs(c0), 1e-300});
    if (std::fabs(c2) <= 1e-12 * scale) {
        if (c1 != 0.0) r[0] = -c0 / c1;
    } else {
        double disc = c1 * c1 - 4.0 * c2 * c0;
        if (disc < 0.0) {
            if (disc > -1e-12 * c1 * c1) disc = 0.0;
            else return nan;
        }
        const double sq = std::sqrt(disc);
        const double q = -0.5 * (c1 + (c1 >= 0 ? sq : -sq));
        r[0] = q / c2;
        r[1] = q != 0.0 ? c0 / q : -c1 / (2.0 * c2);
    }
    double best = nan;
    for (double t : r)
        if (std::isfinite(t) && t >= lo - 1e-12 && t <= hi + 1e-12 && !(best <= t)) best = std::clamp(t, lo, hi);
    return best;
}

// One axis of the traversal: cell coordinate X = u·W − 0.5 along the ray X0 + t·dX; n cells.
struct Axis {
    double X0, dX;
    int n;
    bool tiling;
    // Node `a` of `level` spans [lo, hi): clipped to the tile when tiling; without tiling the
    // first and last nodes reach to infinity (the clamped surface repeats the border outside).
    double lo(int level, int a) const { return !tiling && a == 0 ? -inf : double(a << level); }
    double hi(int level, int a) const {
        const int e = (a + 1) << level;
        if (e >= n) return tiling ? double(n) : inf;
        return double(e);
    }
    double crossing(double bound) const { return (bound - X0) / dX; }
    double exit(int level, int a) const {
        if (dX > 0) return crossing(hi(level, a));
        if (dX < 0) return crossing(lo(level, a));
        return inf;
    }
    // Which child of node `a` (level L > 0) holds the ray at depth t: decided with the same
    // crossing parameter the exit test uses, so that a ray on the boundary always goes on.
    int child(int level, int a, double t) const {
        const int left = 2 * a, right = 2 * a + 1;
        if ((right << (level - 1)) >= n) return left;
        const double mid = double(right << (level - 1));
        if (dX > 0) return t >= crossing(mid) ? right : left;
        if (dX < 0) return t < crossing(mid) ? right : left;
        return X0 >= mid ? right : left;
    }
    // To the neighbour in the direction of travel; false past the last node (tiling wraps).
    void step(int level, int& a) {
        a += dX > 0 ? 1 : -1;
        if (!tiling) return;  // the border nodes are infinite: never stepped past
        if ((a << level) >= n) {
            a = 0;
            X0 -= n;
        } else if (a < 0) {
            a = (n - 1) >> level;
            X0 += n;
        }
    }
};

}  // namespace

MaxMipTrace traceMaxMip(const HeightField& field, const MaxMipPyramid& pyr, const ReliefRay& ray, int maxIterations) {
    MaxMipTrace out;
    const int W = field.width(), H = field.height();
    const bool tiling = field.tiling();
    Axis ax{ray.u0 * W - 0.5, ray.du * W, W, tiling};
    Axis ay{ray.v0 * H - 0.5, ray.dv * H, H, tiling};
    if (tiling) {
        ax.X0 -= W * std::floor(ax.X0 / W);
        ay.X0 -= H * std::floor(ay.X0 / H);
    }
    const int top = pyr.levels() - 1;
    int L = top, a = 0, b = 0;
    double t = 0.0, tHit = 1.0;
    bool done = false;
    while (!done) {
        if (out.iterations >= maxIterations) {
            out.limited = true;
            tHit = t;
            break;
        }
        ++out.iterations;
        const double tx = ax.exit(L, a), ty = ay.exit(L, b);
        const double tExit = std::min({tx, ty, 1.0});
        const double m = pyr.at(L, a, b);
        ++out.fetches;
        if (m < tExit) {
            t = std::max(t, m);
            if (L > 0) {
                a = ax.child(L, a, t);
                b = ay.child(L, b, t);
                --L;
                continue;
            }
            // One cell (with the clamped outside beyond the border ones): solve each bilinear
            // patch the ray crosses in [t, tExit] exactly.
            double cuts[4] = {t, tExit, tExit, tExit};
            int nc = 1;
            if (!tiling && a == 0 && ax.dX != 0.0) {
                const double c = ax.crossing(0.0);
                if (c > t && c < tExit) cuts[nc++] = c;
            }
            if (!tiling && b == 0 && ay.dX != 0.0) {
                const double c = ay.crossing(0.0);
                if (c > t && c < tExit) cuts[nc++] = c;
            }
            cuts[nc++] = tExit;
            std::sort(cuts, cuts + nc);
            for (int s = 0; s + 1 < nc && !done; ++s) {
                const double s0 = cuts[s], s1 = cuts[s + 1];
                const double mid = 0.5 * (s0 + s1);
                const int ix = !tiling && a == 0 && ax.X0 + mid * ax.dX < 0.0 ? -1 : a;
                const int iy = !tiling && b == 0 && ay.X0 + mid * ay.dX < 0.0 ? -1 : b;
                const double A = field.texel(ix, iy), B = field.texel(ix + 1, iy) - A, C = field.texel(ix, iy + 1) - A;
                const double D = A - field.texel(ix + 1, iy) - field.texel(ix, iy + 1) + field.texel(ix + 1, iy + 1);
                out.fetches += 4;
                const double px = ax.X0 - ix, py = ay.X0 - iy;
                const double dX = ax.dX, dY = ay.dX;
                const double c0 = A + B * px + C * py + D * px * py;
                const double c1 = B * dX + C * dY + D * (px * dY + dX * py) - 1.0;
                const double c2 = D * dX * dY;
                if (c0 + s0 * (c1 + s0 * c2) <= 0.0) {
                    tHit = s0;
                    done = true;
                    break;
                }
                const double r = smallestRootIn(c2, c1, c0, s0, s1);
                if (std::isfinite(r)) {
                    tHit = r;
                    done = true;
                }
            }
            if (done) break;
        }
        // The ray leaves the node above its surface: on to the neighbour, one level up.
        if (tExit >= 1.0) break;  // reached the bottom of the volume: t = 1
        t = tExit;
        const bool stepX = tx <= ty, stepY = ty <= tx;
        if (stepX) ax.step(L, a);
        if (stepY) ay.step(L, b);
        if (L < top) {
            ++L;
            a >>= 1;
            b >>= 1;
        }
    }
    out.hit.t = tHit;
    out.hit.u = ray.u0 + tHit * ray.du;
    out.hit.v = ray.v0 + tHit * ray.dv;
    out.hit.valid = tiling || (out.hit.u >= 0.0 && out.hit.u <= 1.0 && out.hit.v >= 0.0 && out.hit.v <= 1.0);
    return out;
}

}  // namespace relievo
