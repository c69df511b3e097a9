// Method maxmip (ALGORITHMS.md §3.11): the minimum-depth pyramid against a brute-force minimum
// over each node's cells, and its trace against HeightField::firstHit, the exact first hit, on
// random rays over random, spiky, tiling, non-tiling and non-square maps.
#include "core/Error.hpp"
#include "core/relief/MaxMip.hpp"
#include "core/relief/ReliefSearch.hpp"
#include "core/relief/RoughMaps.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

using namespace relievo;

namespace {

enum class Kind { Uniform, Spikes, Pits, Smooth };

Image makeMap(int w, int h, Kind kind, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image d(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float v = u(rng);
            switch (kind) {
            case Kind::Uniform: break;
            case Kind::Spikes: v = v < 0.05f ? 0.3f * u(rng) : 1.0f; break;  // rare tall thin peaks
            case Kind::Pits: v = v < 0.05f ? 1.0f : 0.2f * u(rng); break;    // rare deep narrow pits
            case Kind::Smooth:
                v = float(0.5 + 0.45 * std::sin(6.0 * x / w + 1.0) * std::cos(5.0 * y / h));
                break;
            }
            d.at(x, y, 0) = v;
        }
    return d;
}

// Level-0 cell (a, b) from its definition: the smallest of texels {a, (a+1) mod W} × {b, (b+1) mod H},
// b from the bottom.
float cellMin(const Image& d, int a, int b) {
    const int W = d.width, H = d.height;
    float m = MaxMipPyramid::noDepth;
    for (int i : {a, (a + 1) % W})
        for (int k : {b, (b + 1) % H}) m = std::min(m, d.at(i, H - 1 - k, 0));
    return m;
}

// A view ray at elevation `el` degrees and azimuth `az` radians over a map of aspect H/W, as
// relief.frag builds it: uv advance per unit depth = (Vx, Vy / aspect) * scale / cos θ.
ReliefRay makeRay(double u0, double v0, double el, double az, double scale, double aspect) {
    const double tanTheta = el >= 90.0 ? 0.0 : 1.0 / std::tan(el * std::numbers::pi / 180.0);
    ReliefRay r;
    r.u0 = u0;
    r.v0 = v0;
    r.du = std::cos(az) * scale * tanTheta;
    r.dv = std::sin(az) * scale * tanTheta / aspect;
    return r;
}

}  // namespace

class TestMaxMip : public QObject {
    Q_OBJECT
private slots:
    void pyramidIsTheMinimumOverEachNode() {
        std::mt19937 rng(7);
        const int sizes[][2] = {{1, 1}, {1, 5}, {7, 3}, {16, 16}, {33, 17}, {64, 9}};
        for (const auto& s : sizes) {
            const Image d = makeMap(s[0], s[1], Kind::Uniform, rng);
            const MaxMipPyramid p(d);
            int pw = 1, ph = 1;
            while (pw < s[0]) pw *= 2;
            while (ph < s[1]) ph *= 2;
            QCOMPARE(p.levelWidth(0), pw);
            QCOMPARE(p.levelHeight(0), ph);
            QCOMPARE(p.levels(), 1 + int(std::log2(std::max(pw, ph))));
            QCOMPARE(p.levelWidth(p.levels() - 1), 1);
            QCOMPARE(p.levelHeight(p.levels() - 1), 1);
            for (int l = 0; l < p.levels(); ++l) {
                QCOMPARE(p.levelWidth(l), std::max(1, pw >> l));
                QCOMPARE(p.levelHeight(l), std::max(1, ph >> l));
                for (int b = 0; b < p.levelHeight(l); ++b)
                    for (int a = 0; a < p.levelWidth(l); ++a) {
                        float m = MaxMipPyramid::noDepth;
                        for (int k = b << l; k < std::min((b + 1) << l, s[1]); ++k)
                            for (int i = a << l; i < std::min((a + 1) << l, s[0]); ++i) m = std::min(m, cellMin(d, i, k));
                        if (p.at(l, a, b) != m)
                            QFAIL(qPrintable(QString("%1x%2 level %3 node (%4,%5): %6, brute force %7")
                                                 .arg(s[0]).arg(s[1]).arg(l).arg(a).arg(b).arg(p.at(l, a, b)).arg(m)));
                    }
            }
        }
    }

    void traceIsFirstHit() {
        std::mt19937 rng(2026);
        std::uniform_real_distribution<double> U(0.0, 1.0);
        struct Case {
            int w, h;
            Kind kind;
            bool tiling;
        };
        const Case cases[] = {{32, 32, Kind::Uniform, false}, {32, 32, Kind::Uniform, true},  {40, 40, Kind::Spikes, false},
                              {40, 40, Kind::Spikes, true},   {48, 24, Kind::Pits, false},    {37, 53, Kind::Pits, true},
                              {64, 40, Kind::Smooth, false},  {1, 7, Kind::Uniform, false},   {3, 2, Kind::Uniform, true},
                              {64, 64, Kind::Smooth, true}};
        const int raysPerCase = 10500;
        int total = 0, invalid = 0, vertical = 0;
        long long iterations = 0;
        double worst = 0;
        for (const Case& c : cases) {
            const Image d = makeMap(c.w, c.h, c.kind, rng);
            const HeightField field(d, c.tiling);
            const MaxMipPyramid p(d);
            for (int n = 0; n < raysPerCase; ++n) {
                // Entries on the plane; a tenth a little outside it, where shadow rays start.
                const bool outside = n % 10 == 0;
                const double u0 = outside ? -0.3 + 1.6 * U(rng) : U(rng), v0 = outside ? -0.3 + 1.6 * U(rng) : U(rng);
                const double el = n % 50 == 0 ? 90.0 : 5.0 + 85.0 * U(rng);
                const double scale = 0.02 + 0.28 * U(rng);
                const ReliefRay ray = makeRay(u0, v0, el, 2.0 * std::numbers::pi * U(rng), scale, field.aspect());
                const RayHit exact = field.firstHit(ray);
                const MaxMipTrace tr = traceMaxMip(field, p, ray);
                ++total;
                invalid += !exact.valid;
                vertical += el == 90.0;
                iterations += tr.iterations;
                QVERIFY2(!tr.limited, "a ray ran past the iteration bound");
                const double dt = std::fabs(tr.hit.t - exact.t);
                worst = std::max(worst, dt);
                if (dt > 1e-9 || tr.hit.valid != exact.valid)
                    QFAIL(qPrintable(QString("%1x%2 kind %3 tiling %4: ray (%5, %6) + t (%7, %8): maxmip t %9 (valid %10), "
                                             "exact %11 (valid %12)")
                                         .arg(c.w).arg(c.h).arg(int(c.kind)).arg(c.tiling).arg(u0, 0, 'g', 17).arg(v0, 0, 'g', 17)
                                         .arg(ray.du, 0, 'g', 17).arg(ray.dv, 0, 'g', 17).arg(tr.hit.t, 0, 'g', 17)
                                         .arg(tr.hit.valid).arg(exact.t, 0, 'g', 17).arg(exact.valid)));
            }
        }
        QVERIFY(total >= 100000);
        QVERIFY(invalid > 0);  // rays that leave the map were among them
        QVERIFY(vertical > 0);
        qInfo("%d rays (%d leaving the map, %d vertical): worst |dt| %.3g, %.1f node visits a ray", total, invalid,
              vertical, worst, double(iterations) / total);
    }

    void roughMapIsExactInFewVisits() {
        // A 256² rough map: the trace stays exact, and a ray visits O(log N) nodes, far fewer than
        // the cells firstHit walks (a property of the pyramid, not a timing).
        const Image d = makeRoughMap(RoughMap::Rock, 256, 3);
        const HeightField field(d, true);
        const MaxMipPyramid p(d);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> U(0.0, 1.0);
        long long visits = 0, cells = 0;
        for (int n = 0; n < 3000; ++n) {
            const ReliefRay ray = makeRay(U(rng), U(rng), 45.0, 2.0 * std::numbers::pi * U(rng), 0.2, 1.0);
            const MaxMipTrace tr = traceMaxMip(field, p, ray);
            const RayHit exact = field.firstHit(ray);
            QVERIFY(std::fabs(tr.hit.t - exact.t) <= 1e-9);
            visits += tr.iterations;
            // The cells firstHit crosses down to the hit.
            cells += 1 + static_cast<long long>(std::floor(std::fabs(ray.du * 256 * exact.t)) + std::floor(std::fabs(ray.dv * 256 * exact.t)));
        }
        qInfo("rock 256²: %.1f node visits a ray, %.1f cells crossed", double(visits) / 3000, double(cells) / 3000);
        QVERIFY(visits < cells);
    }

    void searchRunsTheTrace() {
        std::mt19937 rng(11);
        const Image d = makeMap(24, 24, Kind::Spikes, rng);
        const HeightField field(d, false);
        const MaxMipPyramid p(d);
        ReliefSearch search(field);
        search.setMaxMip(&p);
        std::uniform_real_distribution<double> U(0.0, 1.0);
        for (int n = 0; n < 500; ++n) {
            ViewRay v;
            v.ray = makeRay(U(rng), U(rng), 10.0 + 80.0 * U(rng), 6.28 * U(rng), 0.1, 1.0);
            const SearchResult r = search.run(Method::MaxMip, v, StepCounts{});
            QVERIFY(std::fabs(r.t - field.firstHit(v.ray).t) <= 1e-9);
        }
        QCOMPARE(parseMethod("maxmip"), std::optional<Method>(Method::MaxMip));
        QCOMPARE(methodName(Method::MaxMip), std::string_view("maxmip"));
        QVERIFY(methodSearches(Method::MaxMip));
        QVERIFY(!methodUsesConeMap(Method::MaxMip));
    }

    void badInputIsRefused() {
        try {
            MaxMipPyramid p(Image{}, "rock.exr");
            QFAIL("an empty map was accepted");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("rock.exr") && QString(e.what()).contains("empty"), e.what());
        }
        try {
            MaxMipPyramid p(Image(4, 4, 3), "rgb.png");
            QFAIL("a 3-channel map was accepted");
        } catch (const Error& e) {
            QVERIFY2(QString(e.what()).contains("rgb.png") && QString(e.what()).contains("3 channels"), e.what());
        }
    }
};

QTEST_APPLESS_MAIN(TestMaxMip)
#include "tst_maxmip.moc"
