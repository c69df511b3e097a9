// Filtered lookups at every scale (ALGORITHMS.md §3.10) and linear steps that grow toward grazing
// views (§3.7), through the real GL path (OSMesa):
// - a 4096² map of fine stones seen whole varies from pixel to pixel about as much as the same
//   map box-filtered to 512² and rendered identically (no salt-and-pepper sparkle);
// - a close-up where a texel covers a pixel or more is unchanged by filtering;
// - at a grazing view the adaptive search meets the exact first intersection on almost every
//   pixel, where the seed's fixed 10 steps skip it on many.
#include "RenderFixture.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/image/NormalMap.hpp"
#include "core/relief/HeightField.hpp"
#include "core/relief/HitAccuracy.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <cstdint>

using namespace relievo;
using namespace relievo::testing;

namespace {

std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t seed) {
    std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
    h ^= h >> 16;
    h *= 0x7feb352du;
    h ^= h >> 15;
    h *= 0x846ca68bu;
    h ^= h >> 16;
    return h;
}
double unit(std::uint32_t h) { return (h & 0xffffffu) / double(0x1000000); }

// Random round stones on a jittered grid of `cell` texels, sunk into deep mortar, with a grain
// of per-texel noise in depth and colour: detail finer than a pixel when the whole 4096² map is
// seen at 512². Depth (1 channel) and colour (RGBA, linear, alpha 1: every texel has data).
struct Stones {
    Image depth, color;
};

Stones stones(int n, double cell, double grainDepth) {
    Stones s{Image(n, n, 1), Image(n, n, 4)};
    const int cells = int(std::ceil(n / cell));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double x = (i + 0.5) / cell, y = (j + 0.5) / cell;
            const int cx = int(x), cy = int(y);
            double best = 1e9;
            int bx = 0, by = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int gx = ((cx + dx) % cells + cells) % cells, gy = ((cy + dy) % cells + cells) % cells;
                    const std::uint32_t h = hash(std::uint32_t(gx), std::uint32_t(gy), 1);
                    const double px = cx + dx + 0.2 + 0.6 * unit(h), py = cy + dy + 0.2 + 0.6 * unit(h >> 8 ^ h << 5);
                    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
                    if (d2 < best) best = d2, bx = gx, by = gy;
                }
            const std::uint32_t stone = hash(std::uint32_t(bx), std::uint32_t(by), 2);
            const double radius = 0.45 + 0.2 * unit(stone);
            const double r2 = best / (radius * radius);
            const double top = 0.1 + 0.3 * unit(stone >> 3);
            const double grain = grainDepth * (unit(hash(std::uint32_t(i), std::uint32_t(j), 3)) - 0.5);
            const double d = r2 < 1.0 ? 1.0 - (1.0 - top) * std::sqrt(1.0 - r2) : 1.0;
            s.depth.at(i, j) = float(std::clamp(d + grain, 0.0, 1.0));
            const double shade = r2 < 1.0 ? 0.25 + 0.6 * unit(stone >> 7) : 0.12;
            const double speck = 0.6 + 0.8 * unit(hash(std::uint32_t(i), std::uint32_t(j), 4));
            s.color.at(i, j, 0) = float(shade * speck);
            s.color.at(i, j, 1) = float(shade * speck * (0.8 + 0.2 * unit(stone >> 11)));
            s.color.at(i, j, 2) = float(shade * speck * 0.7);
            s.color.at(i, j, 3) = 1.0f;
        }
    return s;
}

// The mean of each f×f block (a box filter), channel by channel.
Image boxDown(const Image& img, int f) {
    Image out(img.width / f, img.height / f, img.channels);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < img.channels; ++c) {
                double sum = 0;
                for (int j = 0; j < f; ++j)
                    for (int i = 0; i < f; ++i) sum += img.at(x * f + i, y * f + j, c);
                out.at(x, y, c) = float(sum / (f * f));
            }
    return out;
}

struct Shot {
    Image display;   // sRGB display values in [0, 1], rows top first
    Image coverage;  // 1 where the relief covers the pixel
};

Shot shoot(render::Renderer& r, const render::RenderSettings& s, int w, int h) {
    render::OffscreenTarget target(r);
    target.resize(w, h);
    r.render(s, target.framebuffer(), w, h);
    const Image radiance = r.readRadiance();
    Shot shot{r.readDisplay(target.framebuffer()), Image(w, h, 1)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) shot.coverage.at(x, y) = radiance.at(x, y, 3) > 0.5f ? 1.0f : 0.0f;
    return shot;
}

// The mean absolute difference between horizontal and vertical neighbours that are both
// covered, over the three channels: how much the picture varies from pixel to pixel.
double variation(const Shot& s) {
    double sum = 0;
    long count = 0;
    const Image& d = s.display;
    for (int y = 0; y < d.height; ++y)
        for (int x = 0; x < d.width; ++x) {
            if (s.coverage.at(x, y) == 0.0f) continue;
            for (const auto& [nx, ny] : {std::pair{x + 1, y}, std::pair{x, y + 1}}) {
                if (nx >= d.width || ny >= d.height || s.coverage.at(nx, ny) == 0.0f) continue;
                for (int c = 0; c < 3; ++c) sum += std::fabs(d.at(x, y, c) - d.at(nx, ny, c));
                count += 3;
            }
        }
    return count ? sum / count : 0.0;
}

// The fraction of pixels whose display values differ by more than 1/255 in some channel, or whose
// coverage differs.
double differingFraction(const Shot& a, const Shot& b) {
    long differ = 0;
    const long n = long(a.display.width) * a.display.height;
    for (int y = 0; y < a.display.height; ++y)
        for (int x = 0; x < a.display.width; ++x) {
            bool same = a.coverage.at(x, y) == b.coverage.at(x, y);
            for (int c = 0; c < 3 && same; ++c) same = std::fabs(a.display.at(x, y, c) - b.display.at(x, y, c)) <= 1.01f / 255.0f;
            differ += same ? 0 : 1;
        }
    return double(differ) / double(n);
}

constexpr int kFull = 4096, kDown = 8, kView = 512;
constexpr double kDepthScale = 0.01;  // 41 texels of the 4096² map: stones a few pixels deep seen whole

render::RenderSettings wholeView(Method m, bool filtering) {
    render::RenderSettings s;
    s.method = m;
    s.depthScale = kDepthScale;
    s.filtering = filtering;
    s.camera.elevation = 60.0;
    s.camera.azimuth = 30.0;
    s.camera.distance = 1.3;
    s.light.elevation = 40.0;
    return s;
}

}  // namespace

class Filtering : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;
    Stones full, down;

    void useFull() { gl->renderer().setScene({full.depth, computeNormals(full.depth, kDepthScale, false), full.color}); }
    // The fraction of covered pixels whose relief hit lies farther from the exact first
    // intersection than the pixel's footprint (at least a texel): hits visibly off, the streaks.
    // `grazing` < 0: fixed steps; else adaptive with that many linear steps at grazing incidence.
    double grazingMismatch(const Image& depth, const HeightField& field, double depthScale, double elevation, int grazing,
                           double* fetchesOut) {
        render::RenderSettings s;
        s.method = Method::Relief;
        s.depthScale = depthScale;
        s.filtering = false;  // the exact intersection is level 0's
        s.shadows = false;
        s.adaptiveSteps = grazing > 0;
        if (grazing > 0) s.grazingLinearSteps = grazing;
        s.camera.elevation = elevation;
        s.camera.azimuth = 30.0;
        s.camera.distance = 1.2;
        const int size = 200;
        render::OffscreenTarget target(gl->renderer());
        target.resize(size, size);
        gl->renderer().render(s, target.framebuffer(), size, size, true);
        const Image rays = gl->renderer().readRays();
        const HitAccuracy acc = measureHits(rays, gl->renderer().readHits(), field);
        const Image fetches = gl->renderer().readFetches();
        double sum = 0;
        long off = 0, counted = 0;
        for (const PixelHit& p : acc.pixels) {
            if (p.x + 1 >= size || p.y + 1 >= size) continue;
            double footprint = 1.0;
            for (const auto& [nx, ny] : {std::pair{p.x + 1, p.y}, std::pair{p.x, p.y + 1}})
                footprint = std::max({footprint, double(std::fabs(rays.at(nx, ny, 0) - rays.at(p.x, p.y, 0))) * depth.width,
                                      double(std::fabs(rays.at(nx, ny, 1) - rays.at(p.x, p.y, 1))) * depth.height});
            off += p.errorTexels > footprint ? 1 : 0;
            ++counted;
            sum += fetches.at(p.x, p.y);
        }
        *fetchesOut = counted ? sum / double(counted) : 0.0;
        return counted > 1000 ? double(off) / double(counted) : 1.0;
    }

    void useDown() { gl->renderer().setScene({down.depth, computeNormals(down.depth, kDepthScale, false), down.color}); }

private slots:
    void initTestCase() {
        gl = std::make_unique<RenderFixture>();
        full = stones(kFull, 64.0, 0.1);
        down = {boxDown(full.depth, kDown), boxDown(full.color, kDown)};
    }
    void cleanupTestCase() { gl.reset(); }

    // Seen whole, the 4096² map varies from pixel to pixel at most 1.5× (normal mapping) or 2×
    // (relief mapping, whose hits add their own detail) as much as the 512² box-filtered map.
    void wholeMapDoesNotSparkle_data() {
        QTest::addColumn<int>("method");
        QTest::addColumn<double>("bound");
        QTest::newRow("normal") << int(Method::Normal) << 1.5;
        QTest::newRow("relief") << int(Method::Relief) << 2.0;
    }
    void wholeMapDoesNotSparkle() {
        QFETCH(int, method);
        QFETCH(double, bound);
        const Method m = Method(method);
        useDown();
        const double reference = variation(shoot(gl->renderer(), wholeView(m, true), kView, kView));
        const double referenceUnfiltered = variation(shoot(gl->renderer(), wholeView(m, false), kView, kView));
        useFull();
        const double unfiltered = variation(shoot(gl->renderer(), wholeView(m, false), kView, kView));
        const double filtered = variation(shoot(gl->renderer(), wholeView(m, true), kView, kView));
        qInfo("%s: pixel-to-pixel variation 4096² / 512²: unfiltered %.4f / %.4f = %.2fx, filtered %.4f / %.4f = %.2fx",
              qPrintable(QTest::currentDataTag()), unfiltered, referenceUnfiltered, unfiltered / referenceUnfiltered,
              filtered, reference, filtered / reference);
        QVERIFY(reference > 0.0);
        QVERIFY2(filtered <= bound * reference, qPrintable(QString("ratio %1").arg(filtered / reference)));
        QVERIFY(filtered < unfiltered);  // the sparkle the filtering removes
    }

    // Where a texel covers a pixel or more (level of detail 0), filtering changes nothing.
    void closeUpIsUnchanged_data() {
        QTest::addColumn<int>("method");
        QTest::newRow("normal") << int(Method::Normal);
        QTest::newRow("relief") << int(Method::Relief);
        QTest::newRow("parallax-slope") << int(Method::ParallaxSlope);
    }
    void closeUpIsUnchanged() {
        QFETCH(int, method);
        useFull();
        render::RenderSettings s = wholeView(Method(method), true);
        s.camera.elevation = 90.0;
        s.camera.distance = 0.1;  // a pixel spans 0.66 texel at the centre, 0.7 at the corners
        const Shot filtered = shoot(gl->renderer(), s, kView, kView);
        s.filtering = false;
        const Shot unfiltered = shoot(gl->renderer(), s, kView, kView);
        const double differ = differingFraction(filtered, unfiltered);
        qInfo("%s close-up: %.4f%% of pixels differ by more than 1/255", qPrintable(QTest::currentDataTag()), 100 * differ);
        QVERIFY2(differ < 0.001, qPrintable(QString("%1% differ").arg(100 * differ)));
    }

    // Grazing views of the demo wall at 1024², 0.15 deep: the seed's fixed 10 linear steps skip
    // the first intersection on many pixels (thin streaks of hits farther than the pixel's
    // footprint); the adaptive count, which grows toward grazing incidence, leaves well under half
    // of them. A brute-force count (1024 steps at grazing) shows the measure converges.
    void grazingHitsAgreeWithTheExactIntersection() {
        const Image depth = makeDemoScene(1024).depth;
        const double depthScale = 0.15;
        gl->renderer().setScene({depth, computeNormals(depth, depthScale, false)});
        const HeightField field(depth, false);
        const int grazing = render::RenderSettings{}.grazingLinearSteps;
        for (double elevation : {15.0, 30.0}) {
            double fixedFetches = 0, adaptiveFetches = 0, bruteFetches = 0;
            const double fixed = grazingMismatch(depth, field, depthScale, elevation, -1, &fixedFetches);
            const double adaptive = grazingMismatch(depth, field, depthScale, elevation, grazing, &adaptiveFetches);
            const double brute = grazingMismatch(depth, field, depthScale, elevation, 1024, &bruteFetches);
            qInfo("EL %.0f: hits off by more than the pixel's footprint: fixed 10 steps %.2f%% (%.1f fetches), "
                  "adaptive 10..%d %.2f%% (%.1f), brute force 10..1024 %.2f%% (%.1f)",
                  elevation, 100 * fixed, fixedFetches, grazing, 100 * adaptive, adaptiveFetches, 100 * brute, bruteFetches);
            QVERIFY2(adaptive <= 0.5 * fixed, qPrintable(QString("adaptive %1%, fixed %2%").arg(100 * adaptive).arg(100 * fixed)));
            QVERIFY2(brute < 0.01, qPrintable(QString("brute force %1%").arg(100 * brute)));
            QVERIFY(adaptiveFetches > fixedFetches);  // the price: more steps where the rays are long
        }
    }
};

QTEST_APPLESS_MAIN(Filtering)
#include "tst_filtering.moc"
