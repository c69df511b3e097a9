// Horizon-map shadows on the GL path (ALGORITHMS.md §11): on the demo wall they agree with
// ray-marched relief shadows (mean |Δ radiance| ≤ 2% of the unshadowed radiance) for single
// lights at a few directions and for a sky of many lights; without a map the renderer marches;
// the power cutoff drops exactly the lights below its share and no more radiance than theirs.
#include "RenderFixture.hpp"
#include "core/cones/ConeMap.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/relief/HorizonMap.hpp"
#include "core/relief/Method.hpp"
#include "core/relief/RoughMaps.hpp"

#include <QtTest>

#include <cmath>
#include <numbers>

using namespace relievo;
using namespace relievo::testing;

namespace {

constexpr double depthScale = 0.075;

SampledLight lightToward(double azDeg, double elDeg, double power) {
    const double a = azDeg * std::numbers::pi / 180, e = elDeg * std::numbers::pi / 180;
    const glm::dvec3 world(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    return {worldToProbe(world, ProbePlacement::Floor, 0.0), glm::dvec3(power)};
}

// A sky of 64 lights around the hemisphere, a bright sun among them.
LightSet skyWithSun() {
    LightSet sky;
    for (int i = 0; i < 63; ++i) sky.lights.push_back(lightToward(i * 137.5, 8 + (i * 7) % 75, 0.05));
    sky.lights.push_back(lightToward(200, 30, 2.0));
    return sky;
}

struct Difference {
    double meanAbs = 0, meanLit = 0, shadowed = 0;  // shadowed: share of lit radiance the march removes
};

Difference compare(const Image& a, const Image& b, const Image& lit) {
    Difference d;
    double marchedSum = 0;
    std::size_t n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (a.at(x, y, 3) < 0.5f || b.at(x, y, 3) < 0.5f || lit.at(x, y, 3) < 0.5f) continue;
            d.meanAbs += std::fabs(double(a.at(x, y, 0)) - b.at(x, y, 0));
            d.meanLit += lit.at(x, y, 0);
            marchedSum += b.at(x, y, 0);
            ++n;
        }
    d.shadowed = 1.0 - marchedSum / d.meanLit;
    d.meanAbs /= double(n), d.meanLit /= double(n);
    return d;
}

}  // namespace

class HorizonRender : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;
    Image depth;

    render::RenderSettings settings(ShadowMethod m, Method method = Method::Relief) const {
        render::RenderSettings s;
        s.method = method;
        s.lighting = LightingMode::LightSet;
        s.shadowMethod = m;
        s.depthScale = depthScale;
        return s;
    }

    Difference measure(const LightSet& set, Method method = Method::Relief) {
        gl->renderer().setLightSet(set);
        const Frame marched = gl->render(settings(ShadowMethod::March, method), 160, 160);
        const Frame horizon = gl->render(settings(ShadowMethod::Horizon, method), 160, 160);
        render::RenderSettings s = settings(ShadowMethod::March, method);
        s.shadows = false;
        const Frame lit = gl->render(s, 160, 160);
        return compare(horizon.radiance, marched.radiance, lit.radiance);
    }

private slots:
    void initTestCase() {
        gl = std::make_unique<RenderFixture>();
        depth = makeDemoScene(128).depth;
        gl->setDepth(depth, depthScale, false);
    }
    void cleanupTestCase() { gl.reset(); }

    // Without a horizon map the horizon option marches: the same picture, bit for bit.
    void withoutMapMarches() {
        QVERIFY(!gl->renderer().hasHorizonMap());
        LightSet set;
        set.lights = {lightToward(20, 25, 1.0)};
        gl->renderer().setLightSet(set);
        const Frame a = gl->render(settings(ShadowMethod::March), 64, 64);
        const Frame b = gl->render(settings(ShadowMethod::Horizon), 64, 64);
        QVERIFY(a.radiance.pixels == b.radiance.pixels);
    }

    void agreesWithMarchedShadows() {
        gl->renderer().setHorizonMap(computeHorizonMap(depth, {}));
        QVERIFY(gl->renderer().hasHorizonMap());
        // Single low lights at a few azimuths: hard shadows of the bricks on the mortar.
        for (const auto& [az, el] : {std::pair{30.0, 20.0}, {135.0, 35.0}, {250.0, 15.0}, {300.0, 50.0}}) {
            LightSet set;
            set.lights = {lightToward(az, el, 1.0)};
            const Difference d = measure(set);
            qInfo("light az %.0f el %.0f: marched shadows remove %.1f%% of the radiance; horizon-map |Δ| %.2f%%", az, el,
                  100 * d.shadowed, 100 * d.meanAbs / d.meanLit);
            QVERIFY2(d.shadowed > 0.01, "the light casts shadows");  // the comparison means something
            QVERIFY2(d.meanAbs <= 0.02 * d.meanLit, qPrintable(QString::number(100 * d.meanAbs / d.meanLit)));
        }
        const LightSet sky = skyWithSun();
        const Difference d = measure(sky);
        qInfo("64-light sky: marched shadows remove %.1f%%; horizon-map |Δ| %.2f%%", 100 * d.shadowed, 100 * d.meanAbs / d.meanLit);
        QVERIFY(d.shadowed > 0.01);
        QVERIFY2(d.meanAbs <= 0.02 * d.meanLit, qPrintable(QString::number(100 * d.meanAbs / d.meanLit)));
    }

    // Against exact marched shadows (maxmip: the exact first hit along the view ray and along
    // every light ray), so that only the horizon map's own error counts: a 64-light sky with a
    // sun on the demo wall and on the two rough maps, within 2% of the lit radiance.
    void agreesWithExactMarchedShadows() {
        const LightSet sky = skyWithSun();
        const std::pair<const char*, Image> maps[] = {{"demo wall", depth},
                                                      {"rock", makeRoughMap(RoughMap::Rock, 128)},
                                                      {"cracks", makeRoughMap(RoughMap::Cracks, 128)}};
        for (const auto& [name, map] : maps) {
            gl->setDepth(map, depthScale, false);
            gl->renderer().setHorizonMap(computeHorizonMap(map, {}));
            const Difference d = measure(sky, Method::MaxMip);
            qInfo("%s, 64-light sky, exact march: shadows remove %.1f%%; horizon-map |Δ| %.2f%%", name, 100 * d.shadowed,
                  100 * d.meanAbs / d.meanLit);
            QVERIFY(d.shadowed > 0.01);
            QVERIFY2(d.meanAbs <= 0.02 * d.meanLit, qPrintable(QString("%1: %2%").arg(name).arg(100 * d.meanAbs / d.meanLit)));
        }
        gl->setDepth(depth, depthScale, false);
        gl->renderer().setHorizonMap(computeHorizonMap(depth, {}));
    }

    // The cone methods answer light rays with their own exact walks (ALGORITHMS.md §4.7, §4.8):
    // conservative cones up from the shaded point, relaxed cones down to it, both exact up to
    // their step budget. Against exact marched shadows (maxmip), under the 64-light sky with a sun,
    // on the three maps with and without tiling. The methods' view rays land within a texel of the
    // exact hit, not on it, so the pictures still differ a little where the hits do; the shadows
    // agree within 0.1% of the lit radiance (the horizon map: 2%). cone-secant walks its light
    // rays as cone does; its secant-refined view hits lie farther from the exact ones (0.04-0.5%
    // of the lit radiance here), so it is not in this comparison.
    void coneWalksShadowLikeTheExactMarch_data() {
        QTest::addColumn<int>("method");
        QTest::addColumn<double>("tolerance");
        QTest::newRow("cone-conservative") << int(Method::ConeConservative) << 0.001;
        QTest::newRow("cone") << int(Method::Cone) << 0.001;
    }
    void coneWalksShadowLikeTheExactMarch() {
        QFETCH(int, method);
        QFETCH(double, tolerance);
        const Method m = Method(method);
        const ConeKind kind = m == Method::ConeConservative ? ConeKind::Conservative : ConeKind::Relaxed;
        const LightSet sky = skyWithSun();
        gl->renderer().setLightSet(sky);
        const std::pair<const char*, Image> maps[] = {{"demo wall", depth},
                                                      {"rock", makeRoughMap(RoughMap::Rock, 128)},
                                                      {"cracks", makeRoughMap(RoughMap::Cracks, 128)}};
        for (const auto& [name, map] : maps)
            for (bool tiling : {false, true}) {
                ConeMapOptions o;
                o.kind = kind;
                o.tiling = tiling;
                gl->setDepth(map, depthScale, tiling, {}, computeConeMap(map, o), kind);
                render::RenderSettings s = settings(ShadowMethod::March, m);
                s.tiling = tiling;
                const Frame cones = gl->render(s, 160, 160);
                s.method = Method::MaxMip;
                const Frame exact = gl->render(s, 160, 160);
                s.shadows = false;
                const Frame lit = gl->render(s, 160, 160);
                const Difference d = compare(cones.radiance, exact.radiance, lit.radiance);
                qInfo("%s%s, 64-light sky: exact shadows remove %.1f%%; %s |Δ| %.3f%%", name, tiling ? " (tiling)" : "",
                      100 * d.shadowed, std::string(methodName(m)).c_str(), 100 * d.meanAbs / d.meanLit);
                QVERIFY(d.shadowed > 0.01);
                QVERIFY2(d.meanAbs <= tolerance * d.meanLit,
                         qPrintable(QString("%1: %2%").arg(name).arg(100 * d.meanAbs / d.meanLit)));
            }
        gl->setDepth(depth, depthScale, false);
    }

    // Gray lights of power 1, 0.3 and 0.05 (two each): a cutoff of 0.1 drops the two faint
    // ones. Per pixel, the unshadowed radiance loses at most ρ/π times their power, and never gains.
    void powerCutoffDropsFaintLights() {
        LightSet set;
        set.lights = {lightToward(10, 40, 1.0), lightToward(190, 60, 1.0), lightToward(100, 30, 0.3),
                      lightToward(280, 50, 0.3), lightToward(45, 70, 0.05), lightToward(225, 25, 0.05)};
        gl->renderer().setLightSet(set);
        render::RenderSettings s = settings(ShadowMethod::March);
        s.shadows = false;
        const Frame full = gl->render(s, 96, 96);
        s.lightCutoff = 0.1;
        const Frame cut = gl->render(s, 96, 96);
        s.lightCutoff = 0.01;  // below every light: all kept
        const Frame kept = gl->render(s, 96, 96);
        QVERIFY(kept.radiance.pixels == full.radiance.pixels);
        const double albedo = 0.8;  // no colour map
        const double bound = albedo / std::numbers::pi * (2 * 0.05);
        double lost = 0;
        int n = 0;
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) {
                if (full.radiance.at(x, y, 3) < 0.5f) continue;
                const double diff = full.radiance.at(x, y, 0) - cut.radiance.at(x, y, 0);
                QVERIFY2(diff >= -1e-5, qPrintable(QString::number(diff)));
                QVERIFY2(diff <= bound + 1e-4, qPrintable(QString::number(diff)));
                lost += diff, ++n;
            }
        QVERIFY(n > 1000);
        QVERIFY2(lost / n > 0.2 * bound, "the faint lights were dropped");
    }
};

QTEST_APPLESS_MAIN(HorizonRender)
#include "tst_horizon_render.moc"
