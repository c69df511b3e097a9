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
        gradMax_.reserve(std::size_t(cw_) * ch_);
        std::vector<int> colIndex(std::size_t(cw_) + 1), rowIndex(std::size_t(ch_) + 1);
        auto wrapOrClamp = [&](int v, int n) { return tiling ? ((v % n) + n) % n : std::clamp(v, 0, n - 1); };
        for (int a = 0; a <= cw_; ++a) colIndex[a] = wrapOrClamp(a - off_, W_);
        for (int b = 0; b <= ch_; ++b) rowIndex[b] = wrapOrClamp(b - off_, H_);
        for (int b = 0; b < ch_; ++b) {
            if (progress && (b & 3) == 0 && progress->cancelled()) throw Cancelled();
            const float* r0 = depth.pixels.data() + std::size_t(rowIndex[b]) * W_;
            const float* r1 = depth.pixels.data() + std::size_t(rowIndex[b + 1]) * W_;
            for (int a = 0; a < cw_; ++a) {
                const int x0 = colIndex[a], x1 = colIndex[a + 1];
                const double v00 = r0[x0], v10 = r0[x1], v01 = r1[x0], v11 = r1[x1];
                const double B = v10 - v00, C = v01 - v00, D = v00 - v10 - v01 + v11;
                Bounds& c = cells_.emplace_back();
                c.dmin = std::min(std::min(v00, v10), std::min(v01, v11));
                c.gxlo = std::min(B, B + D), c.gxhi = std::max(B, B + D);
                c.gylo = std::min(C, C + D), c.gyhi = std::max(C, C + D);
                double g2 = 0;
                for (int fx = 0; fx <= 1; ++fx)
                    for (int fy = 0; fy <= 1; ++fy) {
                        const double gx = B + D * fy, gy = C + D * fx;
                        g2 = std::max(g2, gx * gx + gy * gy);
                    }
                gradMax_.push_back(std::sqrt(g2));
            }
        }
    }
    double texel(int x, int y) const {
        if (tiling_) {
            x = ((x % W_) + W_) % W_;
            y = ((y % H_) + H_) % H_;
        } else {
            x = std::clamp(x, 0, W_ - 1);
            y = std::clamp(y, 0, H_ - 1);
        }
        return img_.at(x, y, 0);
    }
    int W_, H_, off_, cw_, ch_;
    const Image& img_;
    bool tiling_;
    std::vector<Bounds> cells_;
    std::vector<double> gradMax_;
};

// Everything about one texel's footprint the constraints need.
struct Footprint {
    double fx0, fx1, fy0, fy1;  // grid units
    double dF;                  // largest depth over the footprint
    int i, j;
};

class ConeSolver {
public:
    ConeSolver(const Image& depth, const ConeMapOptions& o, Progress* progress = nullptr)
        : cells_(depth, o.tiling, progress), o_(o) {
        invW_ = 1.0 / depth.width;
        // Periodic images to visit when tiling: enough to cover the largest possible cone radius
        // (maxRatio plane widths per unit depth, depth differences at most 1) plus the block.
        if (o.tiling) {
            const double reach = o.maxRatio * depth.width + 4.0;
            imagesX_ = int(std::ceil(reach / depth.width));
            imagesY_ = int(std::ceil(reach / depth.height));
        }
    }

    // The texel's square, widened by 1/64 texel so that a point a rounding error outside it
    // (the GPU picks the nearest texel with limited precision) is still covered.
    static constexpr double halfWidth = 0.5 + 1.0 / 64.0;

    Footprint footprint(int i, int j) const {
        Footprint f{i - halfWidth, i + halfWidth, j - halfWidth, j + halfWidth, -1e300, i, j};
        // The bilinear surface's largest depth over the square: the square meets four cells
        // along x = i and y = j, and a bilinear patch takes its extremes at its corners.
        auto bilinear = [&](double x, double y) {
            const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
            const double fx = x - x0, fy = y - y0;
            return (cells_.texel(x0, y0) * (1 - fx) + cells_.texel(x0 + 1, y0) * fx) * (1 - fy) +
                   (cells_.texel(x0, y0 + 1) * (1 - fx) + cells_.texel(x0 + 1, y0 + 1) * fx) * fy;
        };
        for (double dy : {-halfWidth, 0.0, halfWidth})
            for (double dx : {-halfWidth, 0.0, halfWidth}) f.dF = std::max(f.dF, bilinear(i + dx, j + dy));
        return f;
    }

    // Cell (a, b) in storage indices, shifted by (sx, sy) grid units (a periodic image).
    bool inNearBlock(int a, int b, int sx, int sy, const Footprint& f) const {
        const int x = a - cells_.off_ + sx, y = b - cells_.off_ + sy;
        return x >= f.i - 2 && x <= f.i + 1 && y >= f.j - 2 && y <= f.j + 1;
    }

    bool mayFallAway(const Bounds& c, double x0, double x1, double y0, double y1, const Footprint& f) const {
        const double rx0 = x0 - f.fx1, rx1 = x1 - f.fx0, ry0 = y0 - f.fy1, ry1 = y1 - f.fy0;
        return maxProduct(c.gxlo, c.gxhi, rx0, rx1) + maxProduct(c.gylo, c.gyhi, ry0, ry1) > 0.0;
    }

    // Lower bound of the ratio any point of the box (grid units) allows, or +inf when the box
    // cannot constrain (not above the footprint, or, relaxed, never falling away from it).
    double boxRatio(const Bounds& c, double x0, double x1, double y0, double y1, const Footprint& f) const {
        if (!(c.dmin < f.dF)) return INFINITY;
        if (o_.kind == ConeKind::Relaxed && !mayFallAway(c, x0, x1, y0, y1, f)) return INFINITY;
        const double dx = std::max({0.0, x0 - f.fx1, f.fx0 - x1});
        const double dy = std::max({0.0, y0 - f.fy1, f.fy0 - y1});
        return std::sqrt(dx * dx + dy * dy) * invW_ / (f.dF - c.dmin);
    }

    // The near block: 4x4 cells around the texel. A near cell C that constrains allows the
    // larger of its distance bound and 1/L, with L the largest gradient norm over the cells of
    // the bounding box of F and C (the segment from any q in F to any x in C stays in it).
    double nearRatio(const Footprint& f) const {
        auto index = [&](int x, int y, std::size_t& idx) {
            int a = x + cells_.off_, b = y + cells_.off_;
            if (cells_.tiling_) {
                a = ((a % cells_.cw_) + cells_.cw_) % cells_.cw_;
                b = ((b % cells_.ch_) + cells_.ch_) % cells_.ch_;
            } else if (a < 0 || b < 0 || a >= cells_.cw_ || b >= cells_.ch_) {
                return false;  // beyond the clamped border: dominated by the border cells
            }
            idx = std::size_t(b) * cells_.cw_ + a;
            return true;
        };
        double ratio = INFINITY;
        for (int y = f.j - 2; y <= f.j + 1; ++y)
            for (int x = f.i - 2; x <= f.i + 1; ++x) {
                std::size_t idx;
                if (!index(x, y, idx)) continue;
                const Bounds& c = cells_.cells_[idx];
                const double b = boxRatio(c, double(x), double(x + 1), double(y), double(y + 1), f);
                if (!std::isfinite(b)) continue;  // does not constrain
                // F spans cells i-1..i (x) and j-1..j (y); the box of F and C:
                const int x0 = std::min(x, f.i - 1), x1 = std::max(x, f.i), y0 = std::min(y, f.j - 1), y1 = std::max(y, f.j);
                double L = 0.0;
                Bounds box;
                for (int yy = y0; yy <= y1; ++yy)
                    for (int xx = x0; xx <= x1; ++xx) {
                        std::size_t k;
                        if (!index(xx, yy, k)) continue;
                        L = std::max(L, cells_.gradMax_[k]);
                        box.merge(cells_.cells_[k]);
                    }
                double bound = std::max(b, L > 0.0 ? invW_ / L : INFINITY);
                if (o_.kind == ConeKind::Relaxed) {
                    // A point x that falls away from q (∇d(x)·(x−q) > 0) and lies above it:
                    // d(q) − d(x) = −∫ ∇d·(x−q) < ∫ (∇d(x) − ∇d)·(x−q) ≤ G·|x−q|, G the spread
                    // of the gradient over the box. So it allows c ≥ 1/G: planes constrain nothing.
                    const double G = std::hypot(box.gxhi - box.gxlo, box.gyhi - box.gylo);
                    bound = std::max(bound, G > 0.0 ? invW_ / G : INFINITY);
                }
                ratio = std::min(ratio, bound);
            }
        return ratio;
    }

    // Reference: every cell, every needed periodic image.
    double bruteForce(int i, int j) const {
        const Footprint f = footprint(i, j);
        double c = std::min(o_.maxRatio, nearRatio(f));
        for (int ny = -imagesY_; ny <= imagesY_; ++ny)
            for (int nx = -imagesX_; nx <= imagesX_; ++nx) {
                const int sx = nx * cells_.W_, sy = ny * cells_.H_;
                for (int b = 0; b < cells_.ch_; ++b)
                    for (int a = 0; a < cells_.cw_; ++a) {
                        if (inNearBlock(a, b, sx, sy, f)) continue;
                        const double x0 = a - cells_.off_ + sx, y0 = b - cells_.off_ + sy;
                        c = std::min(c, boxRatio(cells_.cells_[std::size_t(b) * cells_.cw_ + a], x0, x0 + 1, y0, y0 + 1, f));
                    }
            }
        return c;
    }

    // Fast: the same constraints through a quadtree of cell bounds, nearest nodes first.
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

    double fast(int i, int j) const {
        const Footprint f = footprint(i, j);
        double c = std::min(o_.maxRatio, nearRatio(f));
        struct Node {
            int level, x, y;
            double bound;
        };
        std::vector<Node> stack;
        stack.reserve(256);
        const int top = int(dims_.size()) - 1;
        for (int ny = -imagesY_; ny <= imagesY_; ++ny)
            for (int nx = -imagesX_; nx <= imagesX_; ++nx) {
                const int sx = nx * cells_.W_, sy = ny * cells_.H_;
                stack.push_back({top, 0, 0, 0.0});
                while (!stack.empty()) {
                    const Node n = stack.back();
                    stack.pop_back();
                    if (n.bound >= c) continue;
                    const int size = 1 << n.level;
                    if (n.level == 0) {
                        if (inNearBlock(n.x, n.y, sx, sy, f)) continue;
                        const double x0 = n.x - cells_.off_ + sx, y0 = n.y - cells_.off_ + sy;
                        c = std::min(c, boxRatio(cells_.cells_[std::size_t(n.y) * dims_[0].first + n.x], x0, x0 + 1, y0, y0 + 1, f));
                        continue;
                    }
                    // Children, pushed farthest first so the nearest is explored first.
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
                            const double b = boxRatio(level(cl)[std::size_t(ky) * cw + kx], x0, x1, y0, y1, f);
                            if (b < c) kids[count++] = {cl, kx, ky, b};
                        }
                    for (int a = 1; a < count; ++a)  // at most four: insertion sort, largest bound first
                        for (int b = a; b > 0 && kids[b - 1].bound < kids[b].bound; --b) std::swap(kids[b - 1], kids[b]);
                    for (int k = 0; k < count; ++k) stack.push_back(kids[k]);
                }
            }
        return c;
    }

private:
    Cells cells_;
    ConeMapOptions o_;
    double invW_;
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
                for (int i = 0; i < depth.width; ++i) {
                    // Poll often: cancel must take effect within 100 ms even on slow rows.
                    if ((i & 63) == 0) {
                        if (stop.load(std::memory_order_relaxed)) return;
                        if (progress && progress->cancelled()) {
                            stop = true;
                            return;
                        }
                    }
                    out.at(i, j) = float(solver.fast(i, j));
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
