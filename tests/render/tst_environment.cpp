// Environment lighting through the GL path: the Lambertian normalisation against the analytic
// answer, SH9, and soft shadows of a block under a sun-like region.
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/lighting/Probe.hpp"

#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

namespace {

// A probe dark everywhere except a bright cap of `radiusDeg` around the direction (az, el).
Image capProbe(int h, double azDeg, double elDeg, double radiusDeg) {
    Image p(2 * h, h, 3, 0.0f);
    const glm::dvec3 c = probeDirection(2 * h * (azDeg / 360.0 + 0.5), h * (0.5 - elDeg / 180.0), 2 * h, h);
    const double cosR = std::cos(radiusDeg * M_PI / 180.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < 2 * h; ++x) {
            const glm::dvec3 d = probeDirection(x + 0.5, y + 0.5, 2 * h, h);
            if (d.x * c.x + d.y * c.y + d.z * c.z >= cosR)
                for (int k = 0; k < 3; ++k) p.at(x, y, k) = 50.0f;
        }
    return p;
}

}  // namespace

class Environment : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

private slots:
    void initTestCase() { gl = std::make_unique<RenderFixture>(); }
    void cleanupTestCase() { gl.reset(); }

    // Uniform white probe (L = 1) over a flat Lambertian relief (albedo 0.8, no colour map):
    // radiance ρ·L = 0.8 with 128 lights (±2%) and with SH9 (±1%).
    void lambertianPlaneUnderUniformProbe() {
        const Image white(512, 256, 3, 1.0f);
        gl->setDepth(flatField(64, 0.3), 0.075, false);
        gl->renderer().setLightSet(medianCut(white, 128).lights);
        gl->renderer().setSH9(projectSH9(white));
        for (LightingMode mode : {LightingMode::LightSet, LightingMode::SH9}) {
            render::RenderSettings s;
            s.method = Method::Relief;
            s.lighting = mode;
            s.camera.elevation = 70.0;
            Frame f = gl->render(s, 80, 80);
            double sum = 0;
            int n = 0;
            for (int y = 0; y < 80; ++y)
                for (int x = 0; x < 80; ++x)
                    if (f.radiance.at(x, y, 3) > 0.5f) {
                        const double r = f.radiance.at(x, y, 0);
                        QVERIFY2(std::fabs(r / 0.8 - 1.0) < (mode == LightingMode::SH9 ? 0.01 : 0.02),
                                 qPrintable(QString("pixel radiance %1").arg(r)));
                        sum += r, ++n;
                    }
            QVERIFY(n > 1000);
            qInfo("%s: mean radiance %.4f (expected 0.8)", mode == LightingMode::SH9 ? "SH9" : "128 lights", sum / n);
        }
    }

    // A block on a floor under one bright sky region (towards +u from the relief): the floor on
    // the side away from the region is darker than on the side facing it, and the shadow's edge
    // widens (softens) as the region grows.
    void blockShadowFallsAwayAndSoftens() {
        const Image depth = blockField(256, 0.42, 0.58);
        gl->setDepth(depth, 0.15, false);
        double previousWidth = -1;
        for (double radius : {2.0, 12.0, 30.0}) {
            // Floor placement: world +u is the probe's +y, i.e. azimuth +90° on the probe.
            const Image probe = capProbe(128, 90.0, 35.0, radius);
            gl->renderer().setLightSet(medianCut(probe, 128).lights);
            render::RenderSettings s;
            s.method = Method::Relief;
            s.lighting = LightingMode::LightSet;
            s.camera.elevation = 90.0;
            Frame f = gl->render(s, 256, 256);
            // Mean floor radiance per column band along u through the block's rows.
            std::vector<double> band(100, 0.0);
            std::vector<int> count(100, 0);
            for (int y = 0; y < 256; ++y)
                for (int x = 0; x < 256; ++x) {
                    const double u = f.hits.at(x, y, 0), v = f.hits.at(x, y, 1), t = f.hits.at(x, y, 2);
                    if (f.hits.at(x, y, 3) < 0.5f || t < 0.99 || v < 0.45 || v > 0.55) continue;
                    const int b = std::clamp(int(u * 100), 0, 99);
                    band[b] += f.radiance.at(x, y, 0);
                    ++count[b];
                }
            auto mean = [&](int a, int b) {
                double s2 = 0;
                int n = 0;
                for (int i = a; i < b; ++i) s2 += band[i], n += count[i];
                return s2 / std::max(n, 1);
            };
            const double facing = mean(62, 70), away = mean(30, 38);
            qInfo("cap %.0f deg: floor facing the region %.4f, away from it %.4f", radius, facing, away);
            QVERIFY2(away < 0.7 * facing, "the shadow falls away from the bright region");
            // Softness: how many bands the floor takes to climb from 10% to 90% of the way from
            // the shadow's darkest to the lit level, going away from the block.
            std::vector<double> profile;
            for (int i = 41; i >= 5; --i) profile.push_back(count[i] ? band[i] / count[i] : 0.0);
            const double lo = *std::min_element(profile.begin(), profile.end()), hi = profile.back();
            int first = -1, last = -1;
            for (int i = 0; i < int(profile.size()); ++i) {
                const double k = (profile[i] - lo) / std::max(hi - lo, 1e-9);
                if (first < 0 && k > 0.1) first = i;
                if (last < 0 && k > 0.9) last = i;
            }
            const double width = last - first;
            qInfo("cap %.0f deg: penumbra %.0f bands", radius, width);
            QVERIFY(width >= previousWidth);
            previousWidth = width;
        }
    }
};

QTEST_APPLESS_MAIN(Environment)
#include "tst_environment.moc"
