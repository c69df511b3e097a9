// No-data texels (pure yellow in the colour map, alpha 0) never reach valid pixels: the GPU's
// bilinear filter next to a hole mixes only valid colours, since the loader fills each hole's RGB
// from its nearest valid texel. The valid colour is a blue grey (R, G < B), the hatch grey
// (R = G = B): any yellow in the mix would push R and G above B.
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/image/ColorMap.hpp"

#include <QtTest>

#include <cmath>
#include <vector>

using namespace relievo;
using namespace relievo::testing;

namespace {

constexpr int kTexels = 32;

bool holeAt(int x, int y) {
    if (x == 5 && y == 5) return true;                             // one texel
    if (x >= 12 && x <= 14 && y >= 20 && y <= 22) return true;     // 3 x 3
    if (y == 9 && x >= 18 && x <= 29) return true;                 // a one-texel line
    if (x <= 1 && y >= 27) return true;                            // on the border
    if ((x - 24) * (x - 24) + (y - 24) * (y - 24) <= 5) return true;  // a small disc
    return false;
}

// An 8-bit sRGB colour map as the group's pipeline writes it: blue grey, yellow holes.
Image pipelineColorMap() {
    Image srgb(kTexels, kTexels, 3);
    for (int y = 0; y < kTexels; ++y)
        for (int x = 0; x < kTexels; ++x) {
            const bool hole = holeAt(x, y);
            const float shade = float((x * 3 + y * 5) % 7) / 255.0f;  // a little texture
            srgb.at(x, y, 0) = hole ? 1.0f : 90.0f / 255.0f + shade;
            srgb.at(x, y, 1) = hole ? 1.0f : 110.0f / 255.0f + shade;
            srgb.at(x, y, 2) = hole ? 0.0f : 200.0f / 255.0f - shade;
        }
    return srgb;
}

// Is texel-space point (tx, ty) (texel units, centres at integers) within one texel of a hole?
bool nearHole(double tx, double ty) {
    for (int y = int(std::floor(ty)) - 1; y <= int(std::floor(ty)) + 2; ++y)
        for (int x = int(std::floor(tx)) - 1; x <= int(std::floor(tx)) + 2; ++x)
            if (x >= 0 && y >= 0 && x < kTexels && y < kTexels && holeAt(x, y) && std::fabs(tx - x) <= 1.0 &&
                std::fabs(ty - y) <= 1.0)
                return true;
    return false;
}

}  // namespace

class NoData : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

private slots:
    void initTestCase() { gl = std::make_unique<RenderFixture>(); }
    void cleanupTestCase() { gl.reset(); }

    void holesNeverTintValidPixels_data() {
        QTest::addColumn<int>("display");
        QTest::addColumn<double>("elevation");
        QTest::newRow("albedo, straight down") << int(DisplayMode::Albedo) << 90.0;
        QTest::newRow("albedo, oblique") << int(DisplayMode::Albedo) << 55.0;
        QTest::newRow("shaded, straight down") << int(DisplayMode::Shaded) << 90.0;
    }
    void holesNeverTintValidPixels() {
        QFETCH(int, display);
        QFETCH(double, elevation);
        const ColorMap cm = colorFromImage(pipelineColorMap(), true, "pipeline");
        QVERIFY(cm.noDataPixels > 20);
        render::RenderSettings s;
        s.method = Method::Relief;
        s.display = DisplayMode(display);
        s.camera.elevation = elevation;
        s.camera.azimuth = 30.0;
        s.camera.distance = 1.5;
        s.material.specular = 0.0f;  // white highlights would make R = G = B, but keep it plain
        s.light.azimuth = 0.0;
        s.light.elevation = 90.0;
        gl->setDepth(flatField(64, 0.3), s.depthScale, false, cm.rgba);
        const int size = 256;
        const Frame f = gl->render(s, size, size);
        int covered = 0, near = 0, nearColoured = 0, tinted = 0;
        double worst = 0.0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                if (f.hits.at(x, y, 3) < 0.5f) continue;
                ++covered;
                const double r = f.radiance.at(x, y, 0), g = f.radiance.at(x, y, 1), b = f.radiance.at(x, y, 2);
                const double excess = std::max(r, g) - b;  // > 0: yellow got in
                const double tx = f.hits.at(x, y, 0) * kTexels - 0.5, ty = (1.0 - f.hits.at(x, y, 1)) * kTexels - 0.5;
                const bool close = nearHole(tx, ty);
                near += close;
                nearColoured += close && b - r > 0.05 * b;  // a valid colour shown, not the hatch
                if (excess > 1e-3 * b + 1e-4) {
                    ++tinted;
                    worst = std::max(worst, excess);
                }
            }
        qInfo("%d covered pixels, %d within one texel of a hole (%d showing colour), %d tinted (worst R,G - B = %.4f)",
              covered, near, nearColoured, tinted, worst);
        QVERIFY(covered > 20000);
        QVERIFY(nearColoured > 500);  // the test looks where the fringe would be
        QCOMPARE(tinted, 0);
    }
};

QTEST_APPLESS_MAIN(NoData)
#include "tst_nodata.moc"
