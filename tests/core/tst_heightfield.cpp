// The height field surface (ALGORITHMS.md §1): bilinear interpolation of texel centres, clamped or
// wrapped, and its exact first ray intersection, which every approximate method is measured
// against, so it is itself checked against an independent brute-force search.
#include "core/relief/HeightField.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

using namespace relievo;

namespace {

Image randomDepth(int w, int h, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image d(w, h, 1);
    for (float& v : d.pixels) v = u(rng);
    return d;
}

// Bilinear interpolation written from the texel-centre convention directly, in image rows
// (from the top): texel (i, j) is centred at ((i+0.5)/W, 1-(j+0.5)/H), so the continuous
// column is u*W - 0.5 and the continuous row is (1-v)*H - 0.5.
double referenceSample(const Image& d, bool tiling, double u, double v) {
    const int W = d.width, H = d.height;
    const double x = u * W - 0.5, y = (1.0 - v) * H - 0.5;
    const int i0 = int(std::floor(x)), j0 = int(std::floor(y));
    const double fx = x - i0, fy = y - j0;
    auto at = [&](int i, int j) {
        if (tiling) {
            i = ((i % W) + W) % W;
            j = ((j % H) + H) % H;
        } else {
            i = std::clamp(i, 0, W - 1);
            j = std::clamp(j, 0, H - 1);
        }
        return double(d.at(i, j));
    };
    const double top = at(i0, j0) * (1 - fx) + at(i0 + 1, j0) * fx;
    const double below = at(i0, j0 + 1) * (1 - fx) + at(i0 + 1, j0 + 1) * fx;
    return top * (1 - fy) + below * fy;
}

struct Brute {
    double t;              // first crossing, located by bisection on the first sign change
    double firstInside;    // the first dense sample with f <= 0
};

// Dense sampling of f(t) = depth(p(t)) - t on [0, 1], then bisection on the first sample
// found inside. It cannot find a hit that is not there, but it can miss one that dips inside
// for less than the sample spacing.
Brute bruteFirstHit(const HeightField& hf, const ReliefRay& ray, int samples) {
    if (hf.f(ray, 0.0) <= 0.0) return {0.0, 0.0};
    double prev = 0.0;
    for (int s = 1; s <= samples; ++s) {
        const double t = double(s) / samples;
        if (hf.f(ray, t) <= 0.0) {
            double lo = prev, hi = t;
            for (int k = 0; k < 60; ++k) {
                const double mid = 0.5 * (lo + hi);
                (hf.f(ray, mid) <= 0.0 ? hi : lo) = mid;
            }
            return {hi, t};
        }
        prev = t;
    }
    return {1.0, 1.0};  // not reached: depth <= 1 makes f(1) <= 0
}

}  // namespace

class TestHeightField : public QObject {
    Q_OBJECT

private slots:
    void sampleIsBilinearOfTexelCentres();
    void sampleAtTexelCentresIsTheTexel();
    void bordersClampOrWrap();
    void flatDepthHitsAtThatDepth();
    void straightDownHitsAtEntryDepth();
    void hitValidity();
    void firstHitMatchesBruteForce();
};

void TestHeightField::sampleIsBilinearOfTexelCentres() {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> uv(-0.4, 1.4);  // past the borders too
    for (auto [w, h] : {std::pair{7, 7}, std::pair{16, 9}, std::pair{5, 12}, std::pair{1, 3}})
        for (bool tiling : {false, true}) {
            const Image d = randomDepth(w, h, rng);
            const HeightField hf(d, tiling);
            QCOMPARE(hf.width(), w);
            QCOMPARE(hf.height(), h);
            for (int n = 0; n < 2000; ++n) {
                const double u = uv(rng), v = uv(rng);
                const double got = hf.sample(u, v), want = referenceSample(d, tiling, u, v);
                QVERIFY2(std::fabs(got - want) <= 1e-12,
                         qPrintable(QStringLiteral("%1x%2 tiling=%3 at (%4, %5): %6 vs %7")
                                        .arg(w).arg(h).arg(tiling).arg(u).arg(v).arg(got).arg(want)));
            }
        }
}

void TestHeightField::sampleAtTexelCentresIsTheTexel() {
    std::mt19937 rng(2);
    for (auto [w, h] : {std::pair{8, 4}, std::pair{16, 9}, std::pair{7, 13}}) {
        const Image d = randomDepth(w, h, rng);
        for (bool tiling : {false, true}) {
            const HeightField hf(d, tiling);
            // Powers of two make the centre coordinates exact binary fractions: then the
            // interpolation weights are exactly 0 and 1 and the texel comes back bit for bit.
            const bool exact = (w & (w - 1)) == 0 && (h & (h - 1)) == 0;
            for (int j = 0; j < h; ++j)
                for (int i = 0; i < w; ++i) {
                    const double got = hf.sample((i + 0.5) / w, 1.0 - (j + 0.5) / h);
                    const double want = d.at(i, j);
                    if (exact) QCOMPARE(got, want);
                    else QVERIFY(std::fabs(got - want) <= 1e-12);
                    // texel(i, k) counts k from the bottom row.
                    QCOMPARE(hf.texel(i, h - 1 - j), want);
                }
        }
    }
}

void TestHeightField::bordersClampOrWrap() {
    std::mt19937 rng(3);
    const int W = 6, H = 4;
    const Image d = randomDepth(W, H, rng);
    const HeightField clamp(d, false), wrap(d, true);
    for (int j = 0; j < H; ++j) {
        const double v = 1.0 - (j + 0.5) / H;  // on a row of centres: only u interpolates
        // On the border itself (u = 0), half a texel outside the first centre: clamping
        // holds the edge texel, wrapping averages the two edge columns.
        QVERIFY(std::fabs(clamp.sample(0.0, v) - d.at(0, j)) <= 1e-12);
        QVERIFY(std::fabs(wrap.sample(0.0, v) - 0.5 * (double(d.at(0, j)) + d.at(W - 1, j))) <= 1e-12);
        QVERIFY(std::fabs(wrap.sample(1.0, v) - 0.5 * (double(d.at(0, j)) + d.at(W - 1, j))) <= 1e-12);
        // Far outside: clamping extends the edge, wrapping repeats the tile.
        QVERIFY(std::fabs(clamp.sample(-3.2, v) - d.at(0, j)) <= 1e-12);
        QVERIFY(std::fabs(clamp.sample(4.7, v) - d.at(W - 1, j)) <= 1e-12);
    }
    for (int i = 0; i < W; ++i) {
        const double u = (i + 0.5) / W;
        QVERIFY(std::fabs(clamp.sample(u, 1.0) - d.at(i, 0)) <= 1e-12);       // top edge
        QVERIFY(std::fabs(clamp.sample(u, 0.0) - d.at(i, H - 1)) <= 1e-12);   // bottom edge
        QVERIFY(std::fabs(wrap.sample(u, 0.0) - 0.5 * (double(d.at(i, 0)) + d.at(i, H - 1))) <= 1e-12);
    }
    std::uniform_real_distribution<double> uv(0.0, 1.0);
    for (int n = 0; n < 500; ++n) {
        const double u = uv(rng), v = uv(rng);
        QVERIFY(std::fabs(wrap.sample(u + 1.0, v) - wrap.sample(u, v)) <= 1e-12);
        QVERIFY(std::fabs(wrap.sample(u - 2.0, v + 3.0) - wrap.sample(u, v)) <= 1e-12);
    }
}

void TestHeightField::flatDepthHitsAtThatDepth() {
    // On a flat surface at depth d every ray meets it at t = d, wherever it goes (leaving the
    // map too: clamping and wrapping both keep the surface flat).
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> uv(0.0, 1.0), dir(-2.0, 2.0);
    for (float d : {0.0f, 0.25f, 0.6f, 1.0f})
        for (bool tiling : {false, true}) {
            const HeightField hf(Image(7, 5, 1, d), tiling);
            for (int n = 0; n < 200; ++n) {
                const ReliefRay ray{uv(rng), uv(rng), dir(rng), dir(rng)};
                const RayHit hit = hf.firstHit(ray);
                QVERIFY2(std::fabs(hit.t - d) <= 1e-12, qPrintable(QStringLiteral("d=%1: t=%2").arg(d).arg(hit.t)));
                QVERIFY(std::fabs(hit.u - (ray.u0 + hit.t * ray.du)) <= 1e-12);
                QVERIFY(std::fabs(hit.v - (ray.v0 + hit.t * ray.dv)) <= 1e-12);
            }
        }
}

void TestHeightField::straightDownHitsAtEntryDepth() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uv(0.0, 1.0);
    for (bool tiling : {false, true}) {
        const HeightField hf(randomDepth(16, 9, rng), tiling);
        for (int n = 0; n < 500; ++n) {
            const ReliefRay ray{uv(rng), uv(rng), 0.0, 0.0};
            const RayHit hit = hf.firstHit(ray);
            QVERIFY(std::fabs(hit.t - hf.sample(ray.u0, ray.v0)) <= 1e-12);
            QCOMPARE(hit.u, ray.u0);
            QCOMPARE(hit.v, ray.v0);
            QVERIFY(hit.valid);
        }
    }
}

void TestHeightField::hitValidity() {
    // A hit outside uv [0,1]^2 is off the texture (a silhouette) unless the texture tiles.
    const Image flat(8, 8, 1, 0.8f);
    const ReliefRay leaving{0.95, 0.5, 0.5, 0.0};  // meets the surface at u = 1.35
    QVERIFY(!HeightField(flat, false).firstHit(leaving).valid);
    QVERIFY(HeightField(flat, true).firstHit(leaving).valid);
    const ReliefRay staying{0.5, 0.5, 0.5, -0.5};  // meets it at (0.9, 0.1)
    QVERIFY(HeightField(flat, false).firstHit(staying).valid);
}

void TestHeightField::firstHitMatchesBruteForce() {
    struct Config {
        int width, height;
        bool tiling;
        double reach;  // largest horizontal advance over the whole ray, in uv
    };
    // Small maps of random depths: many cells per ray, steep bilinear patches; grazing rays
    // (large reach) cross several tiles when wrapping.
    const Config configs[] = {{7, 7, false, 1.5}, {7, 7, true, 3.0},  {16, 9, false, 1.5},
                              {16, 9, true, 4.0}, {9, 16, false, 0.8}, {3, 2, true, 2.0}};
    std::mt19937 rng(20240611u);
    std::uniform_real_distribution<double> uv(0.0, 1.0), angle(0.0, 2.0 * std::numbers::pi), len(0.0, 1.0);
    const int maps = 8, raysPerMap = 24, samples = 200000;
    int rays = 0, agree = 0;
    double worst = 0.0;
    for (const Config& c : configs)
        for (int m = 0; m < maps; ++m) {
            Image d = randomDepth(c.width, c.height, rng);
            if (m == 0)  // extremes too: walls from the top surface to the floor
                for (float& v : d.pixels) v = v < 0.5f ? 0.0f : 1.0f;
            const HeightField hf(d, c.tiling);
            for (int r = 0; r < raysPerMap; ++r) {
                const double a = angle(rng), l = c.reach * len(rng);
                const ReliefRay ray{uv(rng), uv(rng), l * std::cos(a), l * std::sin(a)};
                const RayHit hit = hf.firstHit(ray);
                const Brute brute = bruteFirstHit(hf, ray, samples);
                const QString where = QStringLiteral("%1x%2 tiling=%3 map %4 ray {%5, %6, %7, %8}")
                                          .arg(c.width).arg(c.height).arg(c.tiling).arg(m)
                                          .arg(ray.u0, 0, 'g', 17).arg(ray.v0, 0, 'g', 17)
                                          .arg(ray.du, 0, 'g', 17).arg(ray.dv, 0, 'g', 17);
                QVERIFY2(hit.t >= 0.0 && hit.t <= 1.0, qPrintable(where));
                // The exact hit is a point on the surface (a root of f), unless the ray starts
                // inside (t = 0, f <= 0).
                const double fHit = hf.f(ray, hit.t);
                QVERIFY2(fHit <= 1e-9, qPrintable(where + QStringLiteral(": f(t)=%1 > 0").arg(fHit)));
                if (hit.t > 0.0)
                    QVERIFY2(std::fabs(fHit) <= 1e-9, qPrintable(where + QStringLiteral(": f(t)=%1").arg(fHit)));
                // No earlier hit: every dense sample before the exact t is outside the solid, so
                // the first sample found inside cannot come before it. The exact search may find
                // touches the sampling misses, never the other way round.
                QVERIFY2(brute.firstInside >= hit.t - 1e-6,
                         qPrintable(where + QStringLiteral(": a sample at t=%1 is inside, exact hit at %2")
                                                .arg(brute.firstInside, 0, 'g', 12).arg(hit.t, 0, 'g', 12)));
                QVERIFY2(hit.t <= brute.t + 1e-4,
                         qPrintable(where + QStringLiteral(": exact %1, brute force %2")
                                                .arg(hit.t, 0, 'g', 12).arg(brute.t, 0, 'g', 12)));
                ++rays;
                const double diff = std::fabs(hit.t - brute.t);
                if (diff < 1e-4) ++agree;
                else worst = std::max(worst, diff);
            }
        }
    // Disagreement is allowed only where the sampling misses a grazing touch (checked above to
    // be the exact search finding the earlier hit).
    QVERIFY2(agree >= 0.995 * rays,
             qPrintable(QStringLiteral("%1 of %2 rays agree (worst %3)").arg(agree).arg(rays).arg(worst)));
    qInfo("%d of %d rays agree with the brute force within 1e-4", agree, rays);
}

QTEST_APPLESS_MAIN(TestHeightField)
#include "tst_heightfield.moc"
