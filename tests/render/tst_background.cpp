// The probe drawn as background: no seam where φ wraps (±180°), and no aliasing when a large
// probe is seen small (mipmaps).
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/lighting/LightSet.hpp"
#include "render/Camera.hpp"

#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

namespace {

double srgb(double v) { return v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055; }

// A grey probe whose value varies smoothly, and differently on either side, through φ = ±180°.
double smoothAt(double phi) { return 0.5 + 0.3 * std::sin(phi) + 0.15 * std::cos(phi); }

Image smoothProbe(int h) {
    Image p(2 * h, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < 2 * h; ++x) {
            const double phi = 2.0 * M_PI * ((x + 0.5) / (2 * h) - 0.5);
            for (int c = 0; c < 3; ++c) p.at(x, y, c) = float(smoothAt(phi));
        }
    return p;
}

// Settings that show only the probe, looking horizontally at its direction φ (degrees) on the
// probe's horizon: the relief lies behind the camera.
render::RenderSettings lookingAtProbe(double phiDeg) {
    render::RenderSettings s;
    s.environmentBackground = true;
    s.probeOnFloor = true;
    const double phi = phiDeg * M_PI / 180.0;
    const glm::dvec3 w = probeToWorld({-std::cos(phi), std::sin(phi), 0.0}, ProbePlacement::Floor, 0.0);
    s.camera.elevation = 0.0;
    s.camera.azimuth = std::atan2(-w.y, -w.x) * 180.0 / M_PI;
    s.camera.panX = 100.0 * w.x;
    s.camera.panY = 100.0 * w.y;
    return s;
}

}  // namespace

class Background : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

    Image display(const render::RenderSettings& s, int w, int h) {
        render::OffscreenTarget target(gl->renderer());
        target.resize(w, h);
        gl->renderer().render(s, target.framebuffer(), w, h);
        return gl->renderer().readDisplay(target.framebuffer());
    }

private slots:
    void initTestCase() {
        gl = std::make_unique<RenderFixture>();
        gl->setDepth(flatField(16, 0.3), 0.075, false);
    }
    void cleanupTestCase() { gl.reset(); }

    // A coarse probe (16 x 8 texels) seen across φ = ±180°: every pair of neighbouring pixels
    // along a row differs by no more than the probe's own gradient and 8-bit rounding. A sampler
    // that clamps at the edge shows a step of ~0.1 there; mipmap levels picked from derivatives
    // taken across the wrap show a column of the probe's mean.
    void noSeamWherePhiWraps() {
        gl->renderer().setEnvironmentImage(smoothProbe(8));
        const int n = 98;  // the seam between columns 48 and 49 falls inside a 2 x 2 derivative quad
        const Image img = display(lookingAtProbe(180.0), n, n);
        QCOMPARE(img.width, n);
        double worst = 0.0;
        int worstX = -1;
        for (int y = n / 4; y < 3 * n / 4; ++y)
            for (int x = 0; x + 1 < n; ++x) {
                const double diff = std::fabs(img.at(x + 1, y, 1) - img.at(x, y, 1));
                if (diff > worst) worst = diff, worstX = x;
            }
        qInfo("largest step between neighbouring pixels %.4f (at column %d of %d)", worst, worstX, n);
        QVERIFY2(worst < 4.0 / 255.0, qPrintable(QString("a seam of %1 at column %2").arg(worst).arg(worstX)));
        // The centre column looks along φ = 180°: the probe interpolated between its two
        // neighbouring texels across the wrap.
        const double phiEdge = M_PI - M_PI / 16;
        const double expected = srgb(0.5 * (smoothAt(phiEdge) + smoothAt(-phiEdge)));
        const double centre = 0.5 * (img.at(n / 2 - 1, n / 2, 1) + img.at(n / 2, n / 2, 1));
        qInfo("at the seam %.4f, expected %.4f", centre, expected);
        QVERIFY(std::fabs(centre - expected) < 3.0 / 255.0);
        gl->renderer().setEnvironmentImage({});
    }

    // A 2048 x 1024 probe of one-texel stripes (0 and 1) seen at ~4 texels per pixel: every
    // pixel shows the stripes' mean, not whichever stripe its sample lands on.
    void largeProbeSeenSmallDoesNotAlias() {
        Image stripes(2048, 1024, 3, 0.0f);
        for (int y = 0; y < stripes.height; ++y)
            for (int x = 0; x < stripes.width; x += 2)
                for (int c = 0; c < 3; ++c) stripes.at(x, y, c) = 1.0f;
        gl->renderer().setEnvironmentImage(stripes);
        const int n = 64;
        const Image img = display(lookingAtProbe(30.0), n, n);
        const double expected = srgb(0.5);
        double sum = 0.0, worst = 0.0;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                sum += img.at(x, y, 0);
                worst = std::max(worst, std::fabs(img.at(x, y, 0) - expected));
            }
        qInfo("mean %.4f, largest deviation %.4f (expected %.4f everywhere)", sum / (n * n), worst, expected);
        QVERIFY(std::fabs(sum / (n * n) - expected) < 2.0 / 255.0);
        QVERIFY(worst < 6.0 / 255.0);
        gl->renderer().setEnvironmentImage({});
    }
};

QTEST_APPLESS_MAIN(Background)
#include "tst_background.moc"
