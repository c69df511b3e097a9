#include "core/lighting/MedianCut.hpp"

#include "core/image/ColorMap.hpp"
#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/lighting/Probe.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>

namespace relievo {

namespace {

double luminance(double r, double g, double b) { return 0.2125 * r + 0.7154 * g + 0.0721 * b; }

// Region sums: energy (Y·Ω), RGB·Ω, and Y·Ω·(x + 0.5), Y·Ω·(y + 0.5) for the centroid.
struct Sums {
    double e = 0, r = 0, g = 0, b = 0, ex = 0, ey = 0;
};

// Energies closer than this fraction of the whole map's energy are equal: the table's four-look-up
// differences and the reference's direct sums round differently (by ~1e-15 of the total), and
// without a tolerance exact ties (zero-energy lines, uniform regions) would be decided by rounding
// noise instead of by "ties take the lower index" / "ties: the first".
constexpr double tieTolerance = 1e-11;

// Direct sums over the pixels (the reference).
class DirectSums {
public:
    // `forCuts`: the reference's cuts need the tie tolerance (one more pass over the map).
    explicit DirectSums(const Image& p, bool forCuts = false) : p_(p) {
        if (forCuts) tolerance_ = tieTolerance * (*this)(0, 0, p.width, p.height).e;
    }
    Sums operator()(int x0, int y0, int x1, int y1) const {
        Sums s;
        for (int y = y0; y < y1; ++y) {
            const double w = pixelSolidAngle(y, p_.width, p_.height);
            for (int x = x0; x < x1; ++x) {
                const double r = p_.at(x, y, 0) * w, g = p_.at(x, y, 1) * w, b = p_.at(x, y, 2) * w;
                const double e = luminance(r, g, b);
                s.e += e, s.r += r, s.g += g, s.b += b, s.ex += e * (x + 0.5), s.ey += e * (y + 0.5);
            }
        }
        return s;
    }
    int width() const { return p_.width; }
    int height() const { return p_.height; }
    double tolerance() const { return tolerance_; }

private:
    const Image& p_;
    double tolerance_ = 0.0;
};

// Big probes are worth both cores; on a probe of a few million pixels the whole cut takes a few
// milliseconds and the hand-offs between threads (one per round and three more) would be a good
// part of it when the machine is busy.
constexpr std::size_t parallelPixels = std::size_t(1) << 22;

template <class Index, class F> void forRange(Index n, Index grain, bool parallel, const F& f) {
    if (!parallel) return f(Index(0), n);
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, grain), [&](const tbb::blocked_range<Index>& r) { f(r.begin(), r.end()); });
}

// Row bands (the fast path's table). The energy e = Y·Ω of every pixel is summed over bands of R
// whole rows, and those band sums form a summed-area table over (band, column): (H/R + 1) × (W + 1)
// doubles, 1/R of a per-pixel table. A rectangle whose rows are whole bands is then four
// look-ups; the rows of a region outside its whole bands (fewer than R above, fewer than R below)
// are summed directly from the probe. The probe's floats are already in memory; a fresh per-pixel
// table is not, and first-touching it (268 MB for an 8192 x 4096 probe) cost more than the cut.
class BandTable {
public:
    BandTable(const Image& p, Progress* progress)
        : p_(p), W_(p.width), H_(p.height), R_(16), bands_(p.height / R_), w_(std::size_t(H_)) {
        for (int y = 0; y < H_; ++y) w_[std::size_t(y)] = pixelSolidAngle(y, W_, H_);
        const std::size_t stride = std::size_t(W_) + 1, need = stride * std::size_t(bands_ + 1);
        // Kept between runs on this thread (a few MB at most); given back when far too big.
        Workspace& ws = workspace();
        if (ws.size < need || ws.size > 4 * need) ws.data.reset(new double[need]), ws.size = need;  // no zero fill
        t_ = ws.data.get();
        std::fill(t_, t_ + stride, 0.0);
        std::atomic<bool> stop{false};
        // Each band: its column sums, then their running sum along the row (in place).
        const bool parallel = std::size_t(W_) * std::size_t(H_) > parallelPixels;
        forRange(bands_, 1, parallel, [&](int begin, int end) {
            for (int b = begin; b != end; ++b) {
                if (progress && progress->cancelled()) stop = true;
                if (stop) return;
                double* c = t_ + std::size_t(b + 1) * stride;
                std::fill(c, c + stride, 0.0);
                for (int y = b * R_; y < (b + 1) * R_; ++y) addRow(y, 0, W_, c + 1);
                double run = 0.0;
                for (int x = 1; x <= W_; ++x) run += c[x], c[x] = run;
            }
        });
        if (stop) throw Cancelled();
        // Then down the bands, a strip of columns per task.
        forRange(stride, std::size_t(1024), parallel, [&](std::size_t begin, std::size_t end) {
            for (int b = 1; b <= bands_; ++b) {
                double* c = t_ + std::size_t(b) * stride;
                const double* above = c - stride;
                for (std::size_t x = begin; x != end; ++x) c[x] += above[x];
            }
        });
    }
    int width() const { return W_; }
    int height() const { return H_; }
    int bandRows() const { return R_; }
    // acc[i] += e(xa + i, y) for xa ≤ xa + i < xb.
    void addRow(int y, int xa, int xb, double* acc) const {
        const double w = w_[std::size_t(y)];
        const int c = p_.channels;
        const float* px = p_.pixels.data() + (std::size_t(y) * W_ + xa) * c;
        for (int i = 0; i < xb - xa; ++i, px += c) acc[i] += luminance(px[0], px[1], px[2]) * w;
    }
    double rowSum(int y, int xa, int xb) const {
        const double w = w_[std::size_t(y)];
        const int c = p_.channels;
        const float* px = p_.pixels.data() + (std::size_t(y) * W_ + xa) * c;
        double s = 0.0;
        for (int i = 0; i < xb - xa; ++i, px += c) s += luminance(px[0], px[1], px[2]) * w;
        return s;
    }
    // Energy of the columns [xa, xb) over the whole bands [ba, bb).
    double bands(int ba, int bb, int xa, int xb) const { return at(bb, xb) - at(ba, xb) - at(bb, xa) + at(ba, xa); }
    // The whole bands inside rows [y0, y1): [first, last), empty when first ≥ last.
    std::pair<int, int> wholeBands(int y0, int y1) const { return {(y0 + R_ - 1) / R_, y1 / R_}; }
    double at(int b, int x) const { return t_[std::size_t(b) * (std::size_t(W_) + 1) + std::size_t(x)]; }
    double total() const {
        double s = at(bands_, W_);
        for (int y = bands_ * R_; y < H_; ++y) s += rowSum(y, 0, W_);
        return s;
    }

private:
    struct Workspace {
        std::unique_ptr<double[]> data;
        std::size_t size = 0;
    };
    static Workspace& workspace() {
        thread_local Workspace storage;
        return storage;
    }
    const Image& p_;
    int W_, H_, R_, bands_;
    std::vector<double> w_;  // solid angle per row
    double* t_ = nullptr;
};

bool canSplit(const CutRegion& r) { return r.width() > 1 || r.height() > 1; }

template <class S> std::pair<CutRegion, CutRegion> split(const CutRegion& r, const S& sums) {
    const double latitudeCos = std::sin(M_PI * 0.5 * (r.y0 + r.y1) / sums.height());  // cos(latitude) = sin θ
    bool alongX = r.width() * latitudeCos >= r.height();
    if (r.width() < 2) alongX = false;
    if (r.height() < 2) alongX = true;
    const int lo = alongX ? r.x0 : r.y0, hi = alongX ? r.x1 : r.y1;
    const double total = sums(r.x0, r.y0, r.x1, r.y1).e;
    auto leftEnergy = [&](int k) { return alongX ? sums(r.x0, r.y0, k, r.y1).e : sums(r.x0, r.y0, r.x1, k).e; };
    auto diffAt = [&](int k) {
        const double left = leftEnergy(k);
        return std::fabs(left - (total - left));
    };
    const double tol = sums.tolerance();
    // The cut k lies between index k-1 and k. The chosen cut is the lowest k whose
    // |E_left − E_right| is within `tol` of the minimum (ties take the lower index).
    int best = lo + 1;
    double m = INFINITY;
    for (int k = lo + 1; k < hi; ++k) m = std::min(m, diffAt(k));
    while (best < hi - 1 && diffAt(best) > m + tol) ++best;
    CutRegion first = r, second = r;
    if (alongX) first.x1 = second.x0 = best;
    else first.y1 = second.y0 = best;
    return {first, second};
}

template <class S> double energy(const CutRegion& r, const S& sums) { return sums(r.x0, r.y0, r.x1, r.y1).e; }

// Index of the most energetic region that can split (ties: the first), or -1.
template <class S> int mostEnergetic(const std::vector<CutRegion>& regions, const S& sums) {
    double bestE = -INFINITY;
    for (const CutRegion& r : regions)
        if (canSplit(r)) bestE = std::max(bestE, energy(r, sums));
    if (bestE == -INFINITY) return -1;
    // Ties (within the tolerance of the energies' rounding) take the first.
    for (int i = 0; i < int(regions.size()); ++i)
        if (canSplit(regions[i]) && energy(regions[i], sums) >= bestE - sums.tolerance()) return i;
    return -1;
}

template <class S> void splitAt(std::vector<CutRegion>& regions, int i, const S& sums) {
    auto [a, b] = split(regions[i], sums);
    regions[i] = a;
    regions.insert(regions.begin() + i + 1, b);
}

void checkArguments(const Image& probe, int count) {
    if (probe.channels < 3) throw Error("median cut: the probe needs RGB");
    if (probe.width != 2 * probe.height || probe.height < 1) throw Error("median cut: the probe must be 2H x H");
    if (count < 1 || count > limits::maxMedianCutLights) throw Error("median cut: the light count must be between 1 and " + std::to_string(limits::maxMedianCutLights));
    if (std::size_t(count) > std::size_t(probe.width) * probe.height)
        throw Error("median cut: " + std::to_string(count) + " lights need a probe of at least as many pixels");
}

int roundsFor(int count) {
    int rounds = 0;
    while ((2 << rounds) <= count) ++rounds;  // floor(log2 n)
    return rounds;
}

// One light per final region: its sums taken directly over its pixels (each pixel once).
LightSet lightsOf(const Image& probe, const std::vector<CutRegion>& regions, bool parallel) {
    LightSet lights;
    lights.sampler = "median-cut";
    lights.lights.resize(regions.size());
    const DirectSums direct(probe);
    auto one = [&](std::size_t i) {
        const CutRegion& r = regions[i];
        const Sums s = direct(r.x0, r.y0, r.x1, r.y1);
        double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
        if (s.e > 0.0) cx = s.ex / s.e, cy = s.ey / s.e;
        lights.lights[i] = {probeDirection(cx, cy, probe.width, probe.height), {s.r, s.g, s.b}};
    };
    forRange(regions.size(), std::size_t(1), parallel, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i != end; ++i) one(i);
    });
    return lights;
}

template <class S> MedianCutResult cut(const Image& probe, int count, const S& sums, Progress* progress) {
    checkArguments(probe, count);
    std::vector<CutRegion> regions{{0, 0, probe.width, probe.height}};
    const int rounds = roundsFor(count);
    for (int round = 0; round < rounds; ++round) {
        step(progress, 0.2 + 0.6 * round / std::max(1, rounds));
        std::vector<CutRegion> next;
        next.reserve(regions.size() * 2);
        int blocked = 0;
        for (const CutRegion& r : regions) {
            if (canSplit(r)) {
                auto [a, b] = split(r, sums);
                next.push_back(a);
                next.push_back(b);
            } else {
                next.push_back(r);
                ++blocked;
            }
        }
        // A one-pixel region could not split: the most energetic region that can, splits instead.
        for (int i = 0; i < blocked; ++i) {
            const int j = mostEnergetic(next, sums);
            if (j < 0) break;
            splitAt(next, j, sums);
        }
        regions = std::move(next);
    }
    while (int(regions.size()) < count) {
        const int j = mostEnergetic(regions, sums);
        if (j < 0) break;
        splitAt(regions, j, sums);
    }
    MedianCutResult out;
    out.regions = regions;
    out.lights = lightsOf(probe, regions, false);
    step(progress, 1.0);
    return out;
}

// ---- The fast path: the same rules over the band table, each region carrying its energy. ----

struct Halves {
    CutRegion first, second;
    double firstEnergy = 0.0, secondEnergy = 0.0;
};

// Scratch rows of one thread (a region's marginal: at most W + 1 values).
std::vector<double>& scratch(int n) {
    thread_local std::vector<double> s;
    if (s.size() < std::size_t(n)) s.resize(std::size_t(n));
    return s;
}

bool splitsAlongX(const CutRegion& r, int height) {
    const double latitudeCos = std::sin(M_PI * 0.5 * (r.y0 + r.y1) / height);  // cos(latitude) = sin θ
    bool alongX = r.width() * latitudeCos >= r.height();
    if (r.width() < 2) alongX = false;
    if (r.height() < 2) alongX = true;
    return alongX;
}

// Across the columns: E_left(k) for every k of the region, from the whole bands' look-ups plus
// the rows outside them summed per column; then the lowest k within tol of the most even cut.
Halves splitX(const CutRegion& r, const BandTable& t, double tol) {
    const int w = r.width();
    std::vector<double>& s = scratch(w + 1);
    double* left = s.data();  // left[i] = E of the columns [x0, x0 + i)
    std::fill(left, left + w + 1, 0.0);
    const auto [ba, bb] = t.wholeBands(r.y0, r.y1);
    const bool whole = ba < bb;
    const int above = whole ? ba * t.bandRows() : r.y1, below = whole ? bb * t.bandRows() : r.y1;
    for (int y = r.y0; y < above; ++y) t.addRow(y, r.x0, r.x1, left + 1);
    for (int y = below; y < r.y1; ++y) t.addRow(y, r.x0, r.x1, left + 1);
    double run = 0.0;
    const double base = whole ? t.at(bb, r.x0) - t.at(ba, r.x0) : 0.0;
    for (int i = 1; i <= w; ++i) {
        run += left[i];
        left[i] = whole ? run + ((t.at(bb, r.x0 + i) - t.at(ba, r.x0 + i)) - base) : run;
    }
    const double total = left[w];
    auto diffAt = [&](int i) { return std::fabs(left[i] - (total - left[i])); };
    double m = INFINITY;
    for (int i = 1; i < w; ++i) m = std::min(m, diffAt(i));
    int best = 1;
    while (best < w - 1 && diffAt(best) > m + tol) ++best;
    Halves h{r, r, left[best], total - left[best]};
    h.first.x1 = h.second.x0 = r.x0 + best;
    return h;
}

// Across the rows: E_top at the region's row boundaries outside whole bands and at the band
// boundaries (look-ups); a band's rows are summed only where the cut can lie in it. E_top(k) does
// not decrease with k, so |E_top − E_bottom| falls until E_top reaches half and rises after.
Halves splitY(const CutRegion& r, const BandTable& t, double tol) {
    const int R = t.bandRows();
    const auto [ba, bb] = t.wholeBands(r.y0, r.y1);
    const bool whole = ba < bb;
    // Boundaries pos[j] with E_top(pos[j]) = cum[j]; consecutive ones are one row apart or one band.
    thread_local std::vector<int> pos;
    thread_local std::vector<double> cum;
    pos.assign(1, r.y0);
    cum.assign(1, 0.0);
    auto row = [&](int y) { pos.push_back(y + 1), cum.push_back(cum.back() + t.rowSum(y, r.x0, r.x1)); };
    if (!whole) {
        for (int y = r.y0; y < r.y1; ++y) row(y);
    } else {
        for (int y = r.y0; y < ba * R; ++y) row(y);
        for (int b = ba; b < bb; ++b) pos.push_back((b + 1) * R), cum.push_back(cum.back() + t.bands(b, b + 1, r.x0, r.x1));
        for (int y = bb * R; y < r.y1; ++y) row(y);
    }
    const double total = cum.back();
    const int lo = r.y0, hi = r.y1;
    // The rows of the band that ends at pos[j], summed directly once: rows[i] = E_top(pos[j-1] + i).
    thread_local std::vector<double> rows;
    std::size_t expanded = 0;
    auto expand = [&](std::size_t j) {
        if (expanded == j) return;
        rows.assign(1, cum[j - 1]);
        for (int y = pos[j - 1]; y < pos[j] - 1; ++y) rows.push_back(rows.back() + t.rowSum(y, r.x0, r.x1));
        expanded = j;
    };
    auto energyAt = [&](int k) {
        const std::size_t j = std::size_t(std::upper_bound(pos.begin(), pos.end(), k) - pos.begin());  // pos[j-1] ≤ k < pos[j]
        if (pos[j - 1] == k) return cum[j - 1];
        expand(j);
        return rows[std::size_t(k - pos[j - 1])];
    };
    // The first k in [lo+1, hi-1] with 2·E_top(k) ≥ target, else hi-1.
    auto firstAtLeast = [&](double target) {
        std::size_t j = 1;
        while (j < pos.size() && cum[j] * 2.0 < target) ++j;
        if (j == pos.size()) return hi - 1;
        int k = pos[j];
        if (pos[j] - pos[j - 1] > 1) {
            expand(j);
            for (std::size_t i = 1; i < rows.size(); ++i)
                if (rows[i] * 2.0 >= target) {
                    k = pos[j - 1] + int(i);
                    break;
                }
        }
        return std::clamp(k, lo + 1, hi - 1);
    };
    auto diffAt = [&](int k) {
        const double e = energyAt(k);
        return std::fabs(e - (total - e));
    };
    const int a = firstAtLeast(total);
    double m = diffAt(a);
    if (a > lo + 1) m = std::min(m, diffAt(a - 1));
    const int best = firstAtLeast(total - m - tol);
    const double e = energyAt(best);
    Halves h{r, r, e, total - e};
    h.first.y1 = h.second.y0 = best;
    return h;
}

Halves splitFast(const CutRegion& r, const BandTable& t, double tol) {
    return splitsAlongX(r, t.height()) ? splitX(r, t, tol) : splitY(r, t, tol);
}

// Index of the most energetic region that can split (ties within tol: the first), or -1.
int mostEnergetic(const std::vector<CutRegion>& regions, const std::vector<double>& energies, double tol) {
    double bestE = -INFINITY;
    for (std::size_t i = 0; i < regions.size(); ++i)
        if (canSplit(regions[i])) bestE = std::max(bestE, energies[i]);
    if (bestE == -INFINITY) return -1;
    for (std::size_t i = 0; i < regions.size(); ++i)
        if (canSplit(regions[i]) && energies[i] >= bestE - tol) return int(i);
    return -1;
}

void splitAt(std::vector<CutRegion>& regions, std::vector<double>& energies, int i, const BandTable& t, double tol) {
    const Halves h = splitFast(regions[std::size_t(i)], t, tol);
    regions[std::size_t(i)] = h.first, energies[std::size_t(i)] = h.firstEnergy;
    regions.insert(regions.begin() + i + 1, h.second);
    energies.insert(energies.begin() + i + 1, h.secondEnergy);
}

MedianCutResult cutFast(const Image& probe, int count, Progress* progress) {
    const BandTable t(probe, progress);
    const double whole = t.total(), tol = tieTolerance * whole;
    const bool parallel = std::size_t(probe.width) * std::size_t(probe.height) > parallelPixels;
    std::vector<CutRegion> regions{{0, 0, probe.width, probe.height}};
    std::vector<double> energies{whole};
    const int rounds = roundsFor(count);
    for (int round = 0; round < rounds; ++round) {
        step(progress, 0.2 + 0.6 * round / std::max(1, rounds));
        // Every region that can split does, in parallel: its halves go where the serial order puts them.
        std::vector<std::size_t> at(regions.size() + 1, 0);
        for (std::size_t i = 0; i < regions.size(); ++i) at[i + 1] = at[i] + (canSplit(regions[i]) ? 2 : 1);
        std::vector<CutRegion> next(at.back());
        std::vector<double> nextEnergies(at.back());
        forRange(regions.size(), std::size_t(1), parallel, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i != end; ++i) {
                if (!canSplit(regions[i])) {
                    next[at[i]] = regions[i], nextEnergies[at[i]] = energies[i];
                    continue;
                }
                const Halves h = splitFast(regions[i], t, tol);
                next[at[i]] = h.first, nextEnergies[at[i]] = h.firstEnergy;
                next[at[i] + 1] = h.second, nextEnergies[at[i] + 1] = h.secondEnergy;
            }
        });
        // A one-pixel region could not split: the most energetic region that can, splits instead.
        const std::size_t blocked = 2 * regions.size() - next.size();
        for (std::size_t i = 0; i < blocked; ++i) {
            const int j = mostEnergetic(next, nextEnergies, tol);
            if (j < 0) break;
            splitAt(next, nextEnergies, j, t, tol);
        }
        regions = std::move(next);
        energies = std::move(nextEnergies);
    }
    while (int(regions.size()) < count) {
        const int j = mostEnergetic(regions, energies, tol);
        if (j < 0) break;
        splitAt(regions, energies, j, t, tol);
    }
    if (progress && progress->cancelled()) throw Cancelled();
    MedianCutResult out;
    out.regions = std::move(regions);
    out.lights = lightsOf(probe, out.regions, parallel);
    step(progress, 1.0);
    return out;
}

}  // namespace

MedianCutResult medianCut(const Image& probe, int count, Progress* progress) {
    checkArguments(probe, count);
    step(progress, 0.0);
    return cutFast(probe, count, progress);
}

MedianCutResult medianCutReference(const Image& probe, int count) {
    if (probe.channels < 3) throw Error("median cut: the probe needs RGB");
    DirectSums sums(probe, true);
    return cut(probe, count, sums, nullptr);
}

glm::dvec3 probeIntegral(const Image& probe) {
    glm::dvec3 t(0.0);
    for (int y = 0; y < probe.height; ++y) {
        const double w = pixelSolidAngle(y, probe.width, probe.height);
        for (int x = 0; x < probe.width; ++x)
            for (int c = 0; c < 3; ++c) t[c] += probe.at(x, y, c) * w;
    }
    return t;
}

Image medianCutOverlay(const Image& probe, const MedianCutResult& cutResult, double exposure) {
    Image out(probe.width, probe.height, 3);
    const double scale = std::exp2(exposure);
    for (int y = 0; y < probe.height; ++y)
        for (int x = 0; x < probe.width; ++x)
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = linearToSrgb(float(probe.at(x, y, c) * scale));
    auto mark = [&](int x, int y, float r, float g, float b) {
        if (x < 0 || y < 0 || x >= out.width || y >= out.height) return;
        out.at(x, y, 0) = r, out.at(x, y, 1) = g, out.at(x, y, 2) = b;
    };
    for (const CutRegion& r : cutResult.regions) {
        for (int x = r.x0; x < r.x1; ++x) mark(x, r.y0, 0.1f, 1.0f, 0.2f), mark(x, r.y1 - 1, 0.1f, 1.0f, 0.2f);
        for (int y = r.y0; y < r.y1; ++y) mark(r.x0, y, 0.1f, 1.0f, 0.2f), mark(r.x1 - 1, y, 0.1f, 1.0f, 0.2f);
    }
    for (const SampledLight& l : cutResult.lights.lights) {
        // Back from direction to pixel coordinates: θ from z, φ from (−x, y).
        const double theta = std::acos(std::clamp(l.direction.z, -1.0, 1.0));
        const double phi = std::atan2(l.direction.y, -l.direction.x);
        const int px = int(std::floor((phi / (2 * M_PI) + 0.5) * probe.width)), py = int(std::floor(theta / M_PI * probe.height));
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) mark(px + dx, py + dy, 1.0f, 0.15f, 0.1f);
    }
    return out;
}

// The nine real spherical harmonics up to order 2 at a unit direction.
void shBasis(const glm::dvec3& d, double out[9]) {
    out[0] = 0.282095;
    out[1] = 0.488603 * d.y;
    out[2] = 0.488603 * d.z;
    out[3] = 0.488603 * d.x;
    out[4] = 1.092548 * d.x * d.y;
    out[5] = 1.092548 * d.y * d.z;
    out[6] = 0.315392 * (3 * d.z * d.z - 1);
    out[7] = 1.092548 * d.x * d.z;
    out[8] = 0.546274 * (d.x * d.x - d.y * d.y);
}

SH9 projectSH9(const Image& probe) {
    SH9 sh;
    for (int y = 0; y < probe.height; ++y) {
        const double w = pixelSolidAngle(y, probe.width, probe.height);
        for (int x = 0; x < probe.width; ++x) {
            double basis[9];
            shBasis(probeDirection(x + 0.5, y + 0.5, probe.width, probe.height), basis);
            const glm::dvec3 L(probe.at(x, y, 0), probe.at(x, y, 1), probe.at(x, y, 2));
            for (int i = 0; i < 9; ++i) sh.coefficients[i] += L * (basis[i] * w);
        }
    }
    return sh;
}

SH9 projectSH9(const LightSet& lights) {
    SH9 sh;
    for (const SampledLight& l : lights.lights) {
        double basis[9];
        shBasis(l.direction, basis);
        for (int i = 0; i < 9; ++i) sh.coefficients[i] += l.power * basis[i];
    }
    return sh;
}

glm::dvec3 SH9::irradiance(const glm::dvec3& n) const {
    // E(n) = Σ Â_l L_lm Y_lm(n), Â0 = π, Â1 = 2π/3, Â2 = π/4 (Ramamoorthi & Hanrahan 2001).
    const double a0 = M_PI, a1 = 2.0 * M_PI / 3.0, a2 = M_PI / 4.0;
    double basis[9];
    shBasis(n, basis);
    const double band[9] = {a0, a1, a1, a1, a2, a2, a2, a2, a2};
    glm::dvec3 e(0.0);
    for (int i = 0; i < 9; ++i) e += coefficients[i] * (basis[i] * band[i]);
    return {std::max(e.x, 0.0), std::max(e.y, 0.0), std::max(e.z, 0.0)};
}

}  // namespace relievo
