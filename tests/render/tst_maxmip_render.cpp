// Method maxmip through the real GL path (OSMesa): its hits against the exact first intersection
// and against its CPU twin (traceMaxMip), on the demo wall and a rough map at EL 15, 45 and 90,
// non-tiling and tiling; and with self-shadows on, a picture without NaN that shadows do darken.
#include "RenderFixture.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/relief/HitAccuracy.hpp"
#include "core/relief/MaxMip.hpp"
#include "core/relief/ReliefSearch.hpp"
#include "core/relief/RoughMaps.hpp"

#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

namespace {

constexpr int kView = 200;

render::RenderSettings settingsAt(double elevation, bool tiling) {
    render::RenderSettings s;
    s.method = Method::MaxMip;
    s.camera.elevation = elevation;
    s.camera.azimuth = 30.0;
    s.camera.distance = 1.6;
    s.shadows = false;
    s.filtering = false;  // the exact intersection is level 0's (maxmip reads level 0 regardless)
    s.depthScale = 0.1;
    s.tiling = tiling;
    return s;
}

Image mapByName(const QString& name) {
    if (name == "demo") return makeDemoScene(384).depth;
    return makeRoughMap(name == "rock" ? RoughMap::Rock : RoughMap::Cracks, 512, 1);
}

}  // namespace

class MaxMipRender : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

private slots:
    void initTestCase() { gl = std::make_unique<RenderFixture>(); }
    void cleanupTestCase() { gl.reset(); }

    // Acceptance: >= 99.9% of covered pixels within one texel of exact, and of the CPU twin.
    void hitsAreExact_data() {
        QTest::addColumn<QString>("map");
        QTest::addColumn<double>("elevation");
        QTest::addColumn<bool>("tiling");
        for (const QString m : {"demo", "rock"})
            for (double el : {15.0, 45.0, 90.0})
                QTest::newRow(qPrintable(QString("%1 EL%2").arg(m).arg(el))) << m << el << false;
        QTest::newRow("cracks EL30 tiling") << QString("cracks") << 30.0 << true;
    }
    void hitsAreExact() {
        QFETCH(QString, map);
        QFETCH(double, elevation);
        QFETCH(bool, tiling);
        const Image depth = mapByName(map);
        const render::RenderSettings s = settingsAt(elevation, tiling);
        gl->setDepth(depth, s.depthScale, tiling);
        const Frame f = gl->render(s, kView, kView);
        const HeightField field(depth, tiling);
        const HitAccuracy acc = measureHits(f.rays, f.hits, field);
        // The plane seen at EL 15 covers a strip of the view only.
        QVERIFY2(acc.pixels.size() > (elevation < 30 ? 2000u : 10000u), "the plane must cover much of the view");
        const Image fetches = gl->renderer().readFetches();
        const MaxMipPyramid pyramid(depth);
        std::size_t agree = 0, sameValidity = 0;
        double meanDt = 0, meanFetches = 0;
        for (const PixelHit& p : acc.pixels) {
            meanFetches += fetches.at(p.x, p.y);
            const MaxMipTrace cpu = traceMaxMip(field, pyramid, p.ray);
            const double e = std::max(std::fabs(cpu.hit.u - p.u) * field.width(), std::fabs(cpu.hit.v - p.v) * field.height());
            agree += e <= 1.0;
            sameValidity += cpu.hit.valid == p.valid;
            meanDt += std::fabs(cpu.hit.t - p.t);
        }
        const double n = double(acc.pixels.size());
        qInfo("maxmip %s EL%g%s: %.3f%% within one texel of exact (mean %.4f, max %.2f texels), %.3f%% of the CPU twin, "
              "mean |dt| %.2g; %zu pixels, %.1f fetches a pixel",
              qPrintable(map), elevation, tiling ? " tiling" : "", 100 * acc.fractionWithinOneTexel, acc.meanErrorTexels,
              acc.maxErrorTexels, 100 * agree / n, meanDt / n, acc.pixels.size(), meanFetches / n);
        QVERIFY2(acc.fractionWithinOneTexel >= 0.999,
                 qPrintable(QString("%1% within one texel of exact").arg(100 * acc.fractionWithinOneTexel)));
        QVERIFY2(agree >= 0.999 * n, qPrintable(QString("%1% within one texel of the CPU twin").arg(100 * agree / n)));
        QVERIFY(sameValidity >= 0.999 * n);
    }

    void shadowsRenderWithoutNaN() {
        const Image depth = mapByName("demo");
        render::RenderSettings s = settingsAt(40.0, false);
        s.light.elevation = 20.0;  // low light: long shadows from the bricks into the joints
        gl->setDepth(depth, s.depthScale, false);
        const Frame lit = gl->render(s, kView, kView);
        s.shadows = true;
        const Frame shadowed = gl->render(s, kView, kView);
        int covered = 0, darker = 0;
        for (int y = 0; y < kView; ++y)
            for (int x = 0; x < kView; ++x) {
                for (int c = 0; c < 4; ++c) QVERIFY2(std::isfinite(shadowed.radiance.at(x, y, c)), "NaN or inf in the picture");
                if (shadowed.radiance.at(x, y, 3) < 0.5f) continue;
                ++covered;
                const float a = lit.radiance.at(x, y, 0) + lit.radiance.at(x, y, 1) + lit.radiance.at(x, y, 2);
                const float b = shadowed.radiance.at(x, y, 0) + shadowed.radiance.at(x, y, 1) + shadowed.radiance.at(x, y, 2);
                QVERIFY2(b <= a + 1e-4f, "a shadow brightened a pixel");
                darker += b < 0.9f * a;
            }
        qInfo("maxmip shadows: %d of %d covered pixels in shadow", darker, covered);
        QVERIFY(covered > 10000);
        QVERIFY(darker > covered / 100);  // the joints and the bricks' lee sides
    }
};

QTEST_APPLESS_MAIN(MaxMipRender)
#include "tst_maxmip_render.moc"
