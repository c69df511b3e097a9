#include "core/lighting/MedianCut.hpp"

#include "core/image/ColorMap.hpp"
#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/lighting/Probe.hpp"

#include <algorithm>
#include <cmath>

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
    static constexpr bool scansEveryCut = true;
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

// A summed-area table (Crow 1984) of the energy Y·Ω in double precision: every region's energy
// is four look-ups, which is all the cuts need. The lights' colours and centroids are summed
// once per final region afterwards (each pixel exactly once), which keeps the table at 8 bytes
// per pixel instead of 48.
class TableSums {
public:
    static constexpr bool scansEveryCut = false;
    TableSums(const Image& p, Progress* progress) : W_(p.width), H_(p.height), t_(workspace()) {
        // The table's memory is kept between runs on this thread: first-touching hundreds of MB
        // (an 8192x4096 probe needs 268 MB) costs more than the cut itself on some machines.
        const std::size_t need = std::size_t(W_ + 1) * (H_ + 1);
        if (t_.capacity() > 4 * need) std::vector<double>().swap(t_);  // far too big: give it back
        t_.clear();
        t_.reserve(need);
        t_.resize(std::size_t(W_ + 1), 0.0);
        for (int y = 0; y < H_; ++y) {
            if (progress && (y & 63) == 0 && progress->cancelled()) throw Cancelled();
            const double w = pixelSolidAngle(y, W_, H_);
            const std::size_t above = t_.size() - std::size_t(W_ + 1);
            t_.push_back(0.0);
            double row = 0.0;
            const float* px = p.pixels.data() + std::size_t(y) * W_ * p.channels;
            for (int x = 0; x < W_; ++x, px += p.channels) {
                row += luminance(px[0], px[1], px[2]) * w;
                t_.push_back(t_[above + x + 1] + row);
            }
        }
    }
    Sums operator()(int x0, int y0, int x1, int y1) const {
        Sums s;
        s.e = at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
        return s;
    }
    int width() const { return W_; }
    int height() const { return H_; }
    double tolerance() const { return tieTolerance * at(W_, H_); }

private:
    double at(int x, int y) const { return t_[std::size_t(y) * (W_ + 1) + x]; }
    static std::vector<double>& workspace() {
        thread_local std::vector<double> storage;
        return storage;
    }
    int W_, H_;
    std::vector<double>& t_;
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
    if (S::scansEveryCut) {
        double m = INFINITY;
        for (int k = lo + 1; k < hi; ++k) m = std::min(m, diffAt(k));
        while (best < hi - 1 && diffAt(best) > m + tol) ++best;
    } else {
        // E_left(k) does not decrease with k, so |E_left − E_right| falls until E_left reaches half
        // and rises after: the minimum is at a-1 or a (a = the first k with 2·E_left ≥ total). The
        // lowest k within tol of it is the first k with 2·E_left(k) ≥ total − m − tol (a plateau of
        // zero-energy lines before a-1 holds equal cuts, and the lowest of them wins).
        auto firstAtLeast = [&](double target) {  // the first k in [lo+1, hi-1] with 2·E_left(k) ≥ target, else hi-1
            int a = lo + 1, b = hi - 1;
            while (a < b) {
                const int mid = (a + b) / 2;
                if (leftEnergy(mid) * 2.0 < target) a = mid + 1;
                else b = mid;
            }
            return a;
        };
        const int a = firstAtLeast(total);
        double m = diffAt(a);
        if (a > lo + 1) m = std::min(m, diffAt(a - 1));
        best = firstAtLeast(total - m - tol);
    }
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

template <class S> MedianCutResult cut(const Image& probe, int count, const S& sums, Progress* progress) {
    if (probe.width != 2 * probe.height || probe.height < 1) throw Error("median cut: the probe must be 2H x H");
    if (count < 1 || count > limits::maxMedianCutLights) throw Error("median cut: the light count must be between 1 and " + std::to_string(limits::maxMedianCutLights));
    if (std::size_t(count) > std::size_t(probe.width) * probe.height)
        throw Error("median cut: " + std::to_string(count) + " lights need a probe of at least as many pixels");
    std::vector<CutRegion> regions{{0, 0, probe.width, probe.height}};
    int rounds = 0;
    while ((2 << rounds) <= count) ++rounds;  // floor(log2 n)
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
    out.lights.sampler = "median-cut";
    const DirectSums direct(probe);  // every pixel once: the regions partition the map
    for (const CutRegion& r : regions) {
        const Sums s = direct(r.x0, r.y0, r.x1, r.y1);
        double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
        if (s.e > 0.0) cx = s.ex / s.e, cy = s.ey / s.e;
        out.lights.lights.push_back({probeDirection(cx, cy, probe.width, probe.height), {s.r, s.g, s.b}});
    }
    step(progress, 1.0);
    return out;
}

}  // namespace

MedianCutResult medianCut(const Image& probe, int count, Progress* progress) {
    if (probe.channels < 3) throw Error("median cut: the probe needs RGB");
    step(progress, 0.0);
    TableSums sums(probe, progress);
    return cut(probe, count, sums, progress);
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
