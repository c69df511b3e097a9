#include "core/cones/ConeMap.hpp"

#include "core/Error.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <vector>

namespace relievo {

const char* coneKindName(ConeKind k) { return k == ConeKind::Relaxed ? "relaxed" : "conservative"; }

std::uint64_t hashDepth(const Image& depth) {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](std::uint64_t v) {
        for (int i = 0; i < 8; ++i) {
            h ^= (v >> (8 * i)) & 0xffu;
            h *= 1099511628211ull;
        }
    };
    mix(std::uint64_t(depth.width));
    mix(std::uint64_t(depth.height));
    mix(std::uint64_t(depth.channels));
    for (float f : depth.pixels) {
        std::uint32_t bits;
        std::memcpy(&bits, &f, 4);
        mix(bits);
    }
    return h;
}

namespace {

constexpr double kHalfPi = 1.57079632679489661923;
// Refinement of a cell: a box stops when its lower bound is within this share of the ratio at
// its centre, or at these depths (1/32 of a cell; polar boxes: 1/64 of the quadrant's angle).
constexpr double kTightness = 0.03;
constexpr int kMaxDepthBox = 5;
constexpr int kMaxDepthPolar = 6;
// The relaxed cones' start square: the texel's square widened by 1/64 texel, against the
// rounding of the position a shader computes the texel from.
constexpr double kSquareHalfWidth = 0.5 + 1.0 / 64.0;

// Bounds of one cell, or of a block of cells (a quadtree node).
struct Bounds {
    double dmin = 1e300;
    double gxlo = 1e300, gxhi = -1e300, gylo = 1e300, gyhi = -1e300;  // gradient, depth per texel
    void merge(const Bounds& o) {
        dmin = std::min(dmin, o.dmin);
        gxlo = std::min(gxlo, o.gxlo), gxhi = std::max(gxhi, o.gxhi);
        gylo = std::min(gylo, o.gylo), gyhi = std::max(gyhi, o.gyhi);
    }
};

double maxProduct(double a1, double a2, double b1, double b2) {
    return std::max(std::max(a1 * b1, a1 * b2), std::max(a2 * b1, a2 * b2));
}

// One cell's bilinear patch: d(u, w) over local u, w in [0, 1] from its corner values (x right,
// y down); the lerp form is exact at the corners.
struct Patch {
    double v00, v10, v01, v11;
    double at(double u, double w) const { return (v00 * (1 - u) + v10 * u) * (1 - w) + (v01 * (1 - u) + v11 * u) * w; }
    double B() const { return v10 - v00; }
    double C() const { return v01 - v00; }
    double D() const { return v00 - v10 - v01 + v11; }
};

// The surface's cells in grid units (texel centres at integer points, x right, y down).
class Cells {
public:
    Cells(const Image& depth, bool tiling, Progress* progress) : img_(depth), tiling_(tiling) {
        W_ = depth.width, H_ = depth.height;
        // Non-tiling: cells -1..W-1 (border cells have clamped corners); tiling: 0..W-1 wrapped.
        off_ = tiling ? 0 : 1;
        cw_ = tiling ? W_ : W_ + 1;
        ch_ = tiling ? H_ : H_ + 1;
        // Filled row by row (reserve, then push_back): first touching this memory is slow on
        // some machines, and a cancel must be seen between rows, not after the whole array.
        cells_.reserve(std::size_t(cw_) * ch_);
        patches_.reserve(std::size_t(cw_) * ch_);
        std::vector<int> colIndex(std::size_t(cw_) + 1), rowIndex(std::size_t(ch_) + 1);
        for (int a = 0; a <= cw_; ++a) colIndex[a] = wrapOrClamp(a - off_, W_);
        for (int b = 0; b <= ch_; ++b) rowIndex[b] = wrapOrClamp(b - off_, H_);
        for (int b = 0; b < ch_; ++b) {
            if (progress && (b & 3) == 0 && progress->cancelled()) throw Cancelled();
            const float* r0 = depth.pixels.data() + std::size_t(rowIndex[b]) * W_;
            const float* r1 = depth.pixels.data() + std::size_t(rowIndex[b + 1]) * W_;
            for (int a = 0; a < cw_; ++a) {
                const int x0 = colIndex[a], x1 = colIndex[a + 1];
                const Patch p{r0[x0], r0[x1], r1[x0], r1[x1]};
                const double B = p.B(), C = p.C(), D = p.D();
                Bounds& c = cells_.emplace_back();
                c.dmin = std::min(std::min(p.v00, p.v10), std::min(p.v01, p.v11));
                c.gxlo = std::min(B, B + D), c.gxhi = std::max(B, B + D);
                c.gylo = std::min(C, C + D), c.gyhi = std::max(C, C + D);
                patches_.push_back(p);
            }
        }
    }
    int wrapOrClamp(int v, int n) const { return tiling_ ? ((v % n) + n) % n : std::clamp(v, 0, n - 1); }
    double texel(int x, int y) const { return img_.at(wrapOrClamp(x, W_), wrapOrClamp(y, H_), 0); }
    int W_, H_, off_, cw_, ch_;
    const Image& img_;
    bool tiling_;
    std::vector<Bounds> cells_;
    std::vector<Patch> patches_;
};

// Where the previous texel's cone was narrowest (grid units): a good first guess for its
// neighbour, whose ratio there bounds the search from the start (ConeSolver::fast).
struct Hint {
    bool valid = false;
    double x = 0, y = 0;
    void set(double px, double py) { valid = true, x = px, y = py; }
};

// The apex of one texel: its centre (grid units) and depth.
struct Apex {
    double px, py, dk;
    int i, j;
};

class ConeSolver {
public:
    ConeSolver(const Image& depth, const ConeMapOptions& o, Progress* progress = nullptr)
        : cells_(depth, o.tiling, progress), o_(o) {
        invW_ = 1.0 / depth.width;
        relaxed_ = o.kind == ConeKind::Relaxed;
        // Periodic images to visit when tiling: enough to cover the largest possible cone radius
        // (maxRatio plane widths per unit depth, depth differences at most 1) plus the block.
        if (o.tiling) {
            const double reach = o.maxRatio * depth.width + 4.0;
            imagesX_ = int(std::ceil(reach / depth.width));
            imagesY_ = int(std::ceil(reach / depth.height));
        }
    }

    Apex apex(int i, int j) const { return {double(i), double(j), cells_.texel(i, j), i, j}; }

    // May a point of the box [x0,x1]×[y0,y1] (grid units) with gradient in the given ranges fall
    // away from some start q of the apex's square?
    bool mayFallAway(double gxlo, double gxhi, double gylo, double gyhi, double x0, double x1, double y0, double y1,
                     const Apex& a) const {
        const double h = kSquareHalfWidth;
        const double rx0 = x0 - (a.px + h), rx1 = x1 - (a.px - h), ry0 = y0 - (a.py + h), ry1 = y1 - (a.py - h);
        return maxProduct(gxlo, gxhi, rx0, rx1) + maxProduct(gylo, gyhi, ry0, ry1) > 0.0;
    }

    // Lower bound of the ratio over the box (grid units) with these bounds, or +inf when it
    // cannot constrain (not above the apex, or, relaxed, never falling away).
    double boxBound(const Bounds& c, double x0, double x1, double y0, double y1, const Apex& a) const {
        return boxBound(c, x0, x1, y0, y1, a, relaxed_);
    }
    double boxBound(const Bounds& c, double x0, double x1, double y0, double y1, const Apex& a, bool relaxed) const {
        if (!(c.dmin < a.dk)) return INFINITY;
        if (relaxed && !mayFallAway(c.gxlo, c.gxhi, c.gylo, c.gyhi, x0, x1, y0, y1, a)) return INFINITY;
        const double dx = std::max({0.0, x0 - a.px, a.px - x1});
        const double dy = std::max({0.0, y0 - a.py, a.py - y1});
        return std::sqrt(dx * dx + dy * dy) * invW_ / (a.dk - c.dmin);
    }

    // Whether a point of the patch at local (u, w), grid position (x, y), constrains the cone,
    // and its ratio.
    double pointRatio(const Patch& p, double u, double w, double x, double y, const Apex& a, bool exactApex) const {
        return pointRatio(p, u, w, x, y, a, exactApex, relaxed_);
    }
    double pointRatio(const Patch& p, double u, double w, double x, double y, const Apex& a, bool exactApex, bool relaxed) const {
        const double d = p.at(u, w);
        if (!(d < a.dk)) return INFINITY;
        const double rx = x - a.px, ry = y - a.py;
        if (relaxed) {
            const double gx = p.B() + p.D() * w, gy = p.C() + p.D() * u;
            // Falls away from the apex itself (the definition sampled), or from some q of its
            // square (what is stored).
            const double reach = exactApex ? 0.0 : kSquareHalfWidth * (std::fabs(gx) + std::fabs(gy));
            if (!(gx * rx + gy * ry + reach > 0.0)) return INFINITY;
        }
        return std::sqrt(rx * rx + ry * ry) * invW_ / (a.dk - d);
    }

    // Branch and bound over a sub-box [u0,u1]×[w0,w1] of the cell with corner (ox, oy). Which
    // boxes are refined depends on the conservative bounds only (`parentC`), so both kinds refine
    // the same boxes and relaxed ≥ conservative holds texel by texel; `parent` is the bound of
    // the kind computed, the largest along the path (so a box's bound never falls below its
    // parent's and pruning against the current c cannot change the result).
    double refineBox(const Patch& p, double ox, double oy, double u0, double u1, double w0, double w1, int depth,
                     double parent, double parentC, double c, const Apex& a, Hint* hint) const {
        Bounds b;
        b.dmin = std::min(std::min(p.at(u0, w0), p.at(u1, w0)), std::min(p.at(u0, w1), p.at(u1, w1)));
        const double B = p.B(), C = p.C(), D = p.D();
        b.gxlo = std::min(B + D * w0, B + D * w1), b.gxhi = std::max(B + D * w0, B + D * w1);
        b.gylo = std::min(C + D * u0, C + D * u1), b.gyhi = std::max(C + D * u0, C + D * u1);
        const double boundC = std::max(parentC, boxBound(b, ox + u0, ox + u1, oy + w0, oy + w1, a, false));
        const double bound = relaxed_ ? std::max(parent, boxBound(b, ox + u0, ox + u1, oy + w0, oy + w1, a, true)) : boundC;
        if (bound >= c) return c;
        const double um = 0.5 * (u0 + u1), wm = 0.5 * (w0 + w1);
        if (depth >= kMaxDepthBox || boundC >= (1.0 - kTightness) * pointRatio(p, um, wm, ox + um, oy + wm, a, false, false)) {
            if (hint) hint->set(ox + um, oy + wm);
            return bound;  // < c
        }
        c = refineBox(p, ox, oy, u0, um, w0, wm, depth + 1, bound, boundC, c, a, hint);
        c = refineBox(p, ox, oy, um, u1, w0, wm, depth + 1, bound, boundC, c, a, hint);
        c = refineBox(p, ox, oy, u0, um, wm, w1, depth + 1, bound, boundC, c, a, hint);
        c = refineBox(p, ox, oy, um, u1, wm, w1, depth + 1, bound, boundC, c, a, hint);
        return c;
    }

    // A cell with the apex at its corner, in the frame where the cell is [0,1]² and the apex at
    // the origin: d = dk + gu·u + gv·w + Dl·u·w. Along a direction θ at distance r the ratio is
    // 1 / (−gu cos θ − gv sin θ − r Dl cos θ sin θ) (per texel), so polar boxes bound it tightly
    // up to the apex, where Cartesian distance bounds vanish.
    struct ApexCell {
        Patch local;  // corners in the local frame: (0,0) = apex
        double sx, sy;  // local axis directions in the grid
    };

    // Angles in steps of (π/2)/2^kMaxDepthPolar, their cosines and sines from a table.
    static constexpr int kAngleSteps = 1 << kMaxDepthPolar;
    struct AngleTable {
        double cosine[kAngleSteps + 1], sine[kAngleSteps + 1];
        AngleTable() {
            for (int k = 0; k <= kAngleSteps; ++k) cosine[k] = std::cos(k * kHalfPi / kAngleSteps), sine[k] = std::sin(k * kHalfPi / kAngleSteps);
        }
    };
    static const AngleTable& angles() {
        static const AngleTable table;
        return table;
    }

    double refinePolar(const ApexCell& cell, int k0, int k1, double r0, double r1, int depth, double parent,
                       double parentC, double c, const Apex& a, Hint* hint) const {
        const Patch& p = cell.local;
        const AngleTable& at = angles();
        const double c0 = at.cosine[k0], c1 = at.cosine[k1], s0 = at.sine[k0], s1 = at.sine[k1];
        double boundC = INFINITY, bound = INFINITY;
        const bool straddles = 2 * k0 <= kAngleSteps && kAngleSteps <= 2 * k1;
        const double nearest = straddles ? at.cosine[kAngleSteps / 2] : std::min(std::max(c0, s0), std::max(c1, s1));
        if (r0 * nearest <= 1.0) {  // some of the box lies in the cell
            const double gu = p.B(), gv = p.C(), Dl = p.D();
            const double csLo = std::min(c0 * s0, c1 * s1), csHi = straddles ? 0.5 : std::max(c0 * s0, c1 * s1);
            const double den = std::max(-gu * c0, -gu * c1) + std::max(-gv * s0, -gv * s1) +
                               std::max(-Dl * r0 * csLo, -Dl * r1 * csHi);
            if (den > 0.0) {
                boundC = bound = invW_ / den;
                if (relaxed_) {
                    const double ulo = std::min(1.0, r0 * c1), uhi = std::min(1.0, r1 * c0);
                    const double wlo = std::min(1.0, r0 * s0), whi = std::min(1.0, r1 * s1);
                    const double h = kSquareHalfWidth;
                    const bool fallsAway = maxProduct(gu + Dl * wlo, gu + Dl * whi, ulo - h, uhi + h) +
                                               maxProduct(gv + Dl * ulo, gv + Dl * uhi, wlo - h, whi + h) >
                                           0.0;
                    if (!fallsAway) bound = INFINITY;
                }
            }
        }
        boundC = std::max(parentC, boundC);
        bound = relaxed_ ? std::max(parent, bound) : boundC;
        if (bound >= c) return c;
        const int km = (k0 + k1) / 2;
        const double rm = 0.5 * (r0 + r1);
        double sample = INFINITY;
        const double um = rm * at.cosine[km], wm = rm * at.sine[km];
        if (um <= 1.0 && wm <= 1.0 && rm > 0.0) sample = pointRatio(p, um, wm, um, wm, Apex{0.0, 0.0, a.dk, a.i, a.j}, false, false);
        if (depth >= kMaxDepthPolar || boundC >= (1.0 - kTightness) * sample) {
            if (hint) hint->set(a.px + cell.sx * std::min(um, 1.0), a.py + cell.sy * std::min(wm, 1.0));
            return bound;  // < c
        }
        c = refinePolar(cell, k0, km, r0, rm, depth + 1, bound, boundC, c, a, hint);
        c = refinePolar(cell, km, k1, r0, rm, depth + 1, bound, boundC, c, a, hint);
        c = refinePolar(cell, k0, km, rm, r1, depth + 1, bound, boundC, c, a, hint);
        c = refinePolar(cell, km, k1, rm, r1, depth + 1, bound, boundC, c, a, hint);
        return c;
    }

    // Cell (a, b) in storage indices shifted by (sx, sy) grid units: its contribution to c.
    double cellRatio(int ca, int cb, int sx, int sy, double c, const Apex& a, Hint* hint = nullptr) const {
        const double ox = ca - cells_.off_ + sx, oy = cb - cells_.off_ + sy;
        const std::size_t idx = std::size_t(cb) * cells_.cw_ + ca;
        const double root = boxBound(cells_.cells_[idx], ox, ox + 1, oy, oy + 1, a);
        if (root >= c) return c;
        const double rootC = relaxed_ ? boxBound(cells_.cells_[idx], ox, ox + 1, oy, oy + 1, a, false) : root;
        const bool atApex = (ox == a.px || ox + 1 == a.px) && (oy == a.py || oy + 1 == a.py);
        if (!atApex) return refineBox(cells_.patches_[idx], ox, oy, 0.0, 1.0, 0.0, 1.0, 0, root, rootC, c, a, hint);
        // The apex is one of this cell's corners: the local frame puts it at the origin.
        const double ax = ox == a.px ? 1.0 : -1.0, ay = oy == a.py ? 1.0 : -1.0;
        const int ix = a.i, jy = a.j, nx = a.i + int(ax), ny = a.j + int(ay);
        ApexCell cell{{cells_.texel(ix, jy), cells_.texel(nx, jy), cells_.texel(ix, ny), cells_.texel(nx, ny)}, ax, ay};
        return refinePolar(cell, 0, kAngleSteps, 0.0, std::sqrt(2.0), 0, root, rootC, c, a, hint);
    }

    // Reference: every cell, every needed periodic image.
    double bruteForce(int i, int j) const {
        const Apex a = apex(i, j);
        double c = o_.maxRatio;
        forEachImage([&](int sx, int sy) {
            for (int b = 0; b < cells_.ch_; ++b)
                for (int ca = 0; ca < cells_.cw_; ++ca) c = std::min(c, cellRatio(ca, b, sx, sy, c, a));
        });
        return c;
    }

    // The definition by dense sampling (sampleConeDefinition).
    double sampled(int i, int j, int n) const {
        const Apex a = apex(i, j);
        double c = o_.maxRatio;
        forEachImage([&](int sx, int sy) {
            for (int b = 0; b < cells_.ch_; ++b)
                for (int ca = 0; ca < cells_.cw_; ++ca) {
                    const double ox = ca - cells_.off_ + sx, oy = b - cells_.off_ + sy;
                    const Patch& p = cells_.patches_[std::size_t(b) * cells_.cw_ + ca];
                    for (int v = 0; v <= n; ++v)
                        for (int u = 0; u <= n; ++u) {
                            const double fu = double(u) / n, fw = double(v) / n;
                            if (ox + fu == a.px && oy + fw == a.py) continue;  // the apex itself
                            c = std::min(c, pointRatio(p, fu, fw, ox + fu, oy + fw, a, true));
                        }
                }
        });
        return c;
    }

    template <class F>
    void forEachImage(F&& f) const {
        for (int ny = -imagesY_; ny <= imagesY_; ++ny)
            for (int nx = -imagesX_; nx <= imagesX_; ++nx) f(nx * cells_.W_, ny * cells_.H_);
    }

    // Fast: the same cells through a quadtree of cell bounds, nearest nodes first.
    void buildTree(Progress* progress = nullptr) {
        // Level 0 is the cells themselves (not copied); each level above halves both sides.
        levels_.clear();
        dims_.assign(1, {cells_.cw_, cells_.ch_});
        while (dims_.back().first > 1 || dims_.back().second > 1) {
            const auto [w, h] = dims_.back();
            const int nw = (w + 1) / 2, nh = (h + 1) / 2;
            std::vector<Bounds> next;
            next.reserve(std::size_t(nw) * nh);
            const std::vector<Bounds>& prev = level(int(dims_.size()) - 1);
            for (int y2 = 0; y2 < nh; ++y2) {
                if (progress && (y2 & 3) == 0 && progress->cancelled()) throw Cancelled();
                const std::size_t start = next.size();
                next.resize(start + std::size_t(nw));  // within capacity: touches this row only
                Bounds* out = next.data() + start;
                for (int y = 2 * y2; y < std::min(h, 2 * y2 + 2); ++y) {
                    const Bounds* row = prev.data() + std::size_t(y) * w;
                    for (int x = 0; x < w; ++x) out[x / 2].merge(row[x]);
                }
            }
            levels_.push_back(std::move(next));
            dims_.push_back({nw, nh});
        }
    }

    const std::vector<Bounds>& level(int l) const { return l == 0 ? cells_.cells_ : levels_[std::size_t(l) - 1]; }

    // The ratio of the definition at grid point (x, y) seen from apex a (+inf when the point does
    // not constrain or lies outside the cells).
    double ratioAt(double x, double y, const Apex& a) const {
        const double X = std::floor(x), Y = std::floor(y);
        int ca = int(X) + cells_.off_, cb = int(Y) + cells_.off_;
        if (cells_.tiling_) {
            ca = ((ca % cells_.cw_) + cells_.cw_) % cells_.cw_;
            cb = ((cb % cells_.ch_) + cells_.ch_) % cells_.ch_;
        } else if (ca < 0 || cb < 0 || ca >= cells_.cw_ || cb >= cells_.ch_) {
            return INFINITY;
        }
        if (x == a.px && y == a.py) return INFINITY;
        return pointRatio(cells_.patches_[std::size_t(cb) * cells_.cw_ + ca], x - X, y - Y, x, y, a, false);
    }

    // `hint` (may be null): in, where the neighbour's cone was narrowest; out, where this one's
    // is. The ratio there is an upper bound of this texel's ratio, and slightly above it the
    // search starts: every leaf that can lower the cone lies below it (its box holds a point no
    // wider), so the result is the same as without the hint, bit for bit.
    double fast(int i, int j, Hint* hint = nullptr) const {
        const Apex a = apex(i, j);
        double c = o_.maxRatio;
        double seeded = INFINITY;
        if (hint && hint->valid) {
            const double u = ratioAt(hint->x, hint->y, a);
            if (std::isfinite(u)) c = seeded = std::min(c, u * (1.0 + 1e-6) + 1e-12);
        }
        if (hint) hint->valid = false;
        struct Node {
            int level, x, y;
            double bound;
        };
        std::vector<Node> stack;
        stack.reserve(256);
        const int top = int(dims_.size()) - 1;
        forEachImage([&](int sx, int sy) {
            stack.push_back({top, 0, 0, 0.0});
            while (!stack.empty()) {
                const Node n = stack.back();
                stack.pop_back();
                if (n.bound >= c) continue;
                if (n.level == 0) {
                    c = std::min(c, cellRatio(n.x, n.y, sx, sy, c, a, hint));
                    continue;
                }
                // Children, pushed farthest first so the nearest is explored first.
                const int size = 1 << n.level;
                Node kids[4];
                int count = 0;
                const int cl = n.level - 1;
                const auto [cw, ch] = dims_[cl];
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int kx = n.x * 2 + dx, ky = n.y * 2 + dy;
                        if (kx >= cw || ky >= ch) continue;
                        const int ks = size / 2;
                        const double x0 = double(kx) * ks - cells_.off_ + sx, y0 = double(ky) * ks - cells_.off_ + sy;
                        const double x1 = std::min(double(kx + 1) * ks, double(cells_.cw_)) - cells_.off_ + sx;
                        const double y1 = std::min(double(ky + 1) * ks, double(cells_.ch_)) - cells_.off_ + sy;
                        const double b = boxBound(level(cl)[std::size_t(ky) * cw + kx], x0, x1, y0, y1, a);
                        if (b < c) kids[count++] = {cl, kx, ky, b};
                    }
                for (int k = 1; k < count; ++k)  // at most four: insertion sort, largest bound first
                    for (int m = k; m > 0 && kids[m - 1].bound < kids[m].bound; --m) std::swap(kids[m - 1], kids[m]);
                for (int k = 0; k < count; ++k) stack.push_back(kids[k]);
            }
        });
        // No leaf below the seed cannot happen (its own leaf is below it); should rounding ever
        // say otherwise, search again from the cap.
        if (c == seeded) return fast(i, j, nullptr);
        return c;
    }

private:
    Cells cells_;
    ConeMapOptions o_;
    double invW_;
    bool relaxed_;
    int imagesX_ = 0, imagesY_ = 0;
    std::vector<std::vector<Bounds>> levels_;
    std::vector<std::pair<int, int>> dims_;
};

void checkInput(const Image& depth, const ConeMapOptions& o) {
    if (depth.empty() || depth.channels != 1) throw Error("cone map: the depth map needs one channel");
    if (!(o.maxRatio > 0.0)) throw Error("cone map: the maximum ratio must be positive");
}

}  // namespace

Image computeConeMapBruteForce(const Image& depth, const ConeMapOptions& o) {
    checkInput(depth, o);
    ConeSolver solver(depth, o);
    Image out(depth.width, depth.height, 1);
    for (int j = 0; j < depth.height; ++j)
        for (int i = 0; i < depth.width; ++i) out.at(i, j) = float(solver.bruteForce(i, j));
    return out;
}

Image sampleConeDefinition(const Image& depth, const ConeMapOptions& o, int samplesPerCell) {
    checkInput(depth, o);
    if (samplesPerCell < 1) throw Error("cone map: at least one sample per cell");
    ConeSolver solver(depth, o);
    Image out(depth.width, depth.height, 1);
    tbb::parallel_for(0, depth.height, [&](int j) {
        for (int i = 0; i < depth.width; ++i) out.at(i, j) = float(solver.sampled(i, j, samplesPerCell));
    });
    return out;
}

Image computeConeMap(const Image& depth, const ConeMapOptions& o, Progress* progress) {
    checkInput(depth, o);
    step(progress, 0.0);
    ConeSolver solver(depth, o, progress);
    solver.buildTree(progress);
    Image out;
    out.width = depth.width, out.height = depth.height, out.channels = 1;
    out.pixels.reserve(std::size_t(depth.width) * depth.height);
    for (int j = 0; j < depth.height; j += 16) {  // touched in slices, polling between them
        if (progress && progress->cancelled()) throw Cancelled();
        out.pixels.resize(std::size_t(depth.width) * std::min(depth.height, j + 16));
    }
    std::atomic<bool> stop{false};
    std::atomic<int> rowsDone{0};
    std::mutex reportMutex;
    auto work = [&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, depth.height, 1), [&](const tbb::blocked_range<int>& rows) {
            for (int j = rows.begin(); j != rows.end(); ++j) {
                Hint hint;  // carried along the row
                for (int i = 0; i < depth.width; ++i) {
                    // Poll often: cancel must take effect within 100 ms even on slow rows.
                    if ((i & 63) == 0) {
                        if (stop.load(std::memory_order_relaxed)) return;
                        if (progress && progress->cancelled()) {
                            stop = true;
                            return;
                        }
                    }
                    out.at(i, j) = float(solver.fast(i, j, &hint));
                }
                const int done = ++rowsDone;
                if (progress) {
                    std::lock_guard<std::mutex> lock(reportMutex);
                    if (progress->cancelled()) stop = true;
                    else progress->report(double(done) / depth.height);
                }
            }
        });
    };
    if (o.threads > 0) {
        tbb::task_arena arena(o.threads);
        arena.execute(work);
    } else {
        work();
    }
    if (stop) throw Cancelled();
    step(progress, 1.0);
    return out;
}

}  // namespace relievo
