// The orbit camera (render/Camera, no GL): it passes the zenith continuously, and at EL 90 the
// azimuth still turns the picture; below the zenith the screen's up is the world's +z.
#include "render/Camera.hpp"

#include <QtTest>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

using namespace relievo;

namespace {

render::OrbitCamera orbit(double az, double el) {
    render::OrbitCamera c;
    c.azimuth = az, c.elevation = el, c.distance = 1.6, c.fovY = 45.0, c.panX = 0.03, c.panY = -0.02;
    return c;
}

// Normalised device coordinates (x right, y up) of a world point.
glm::dvec2 screenOf(const render::CameraMatrices& m, const glm::dvec3& p) {
    const glm::dvec4 clip = m.projection * m.view * glm::dvec4(p, 1.0);
    return glm::dvec2(clip.x, clip.y) / clip.w;
}

double maxDifference(const glm::dmat4& a, const glm::dmat4& b) {
    double d = 0.0;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) d = std::max(d, std::fabs(a[i][j] - b[i][j]));
    return d;
}

bool finite(const glm::dmat4& m) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(m[i][j])) return false;
    return true;
}

}  // namespace

class TestCamera : public QObject {
    Q_OBJECT

private slots:
    void viewIsContinuousThroughTheZenith() {
        for (double az : {0.0, 30.0, 135.0, -90.0, 270.0}) {
            const auto at = render::cameraMatrices(orbit(az, 90.0), 1.5);
            const auto near = render::cameraMatrices(orbit(az, 89.99), 1.5);
            const double d = maxDifference(at.view, near.view);
            QVERIFY2(d < 1e-3, qPrintable(QString("az %1: views at EL 89.99 and 90 differ by %2").arg(az).arg(d)));
            // Finer steps toward the zenith converge on it (no jump at the very end).
            double previous = 1e9;
            for (double step : {1.0, 0.1, 1e-3, 1e-6, 1e-9}) {
                const double e = maxDifference(render::cameraMatrices(orbit(az, 90.0 - step), 1.5).view, at.view);
                QVERIFY2(e <= previous, qPrintable(QString("az %1, EL 90 - %2: %3").arg(az).arg(step).arg(e)));
                previous = e;
            }
            QVERIFY(previous < 1e-8);
        }
    }

    // Straight down, a camera turned by +90° of azimuth sees the picture turned by −90°.
    void azimuthRotatesThePictureAtTheZenith() {
        const glm::dvec3 target(0.03, -0.02, 0.0);
        const glm::dvec3 points[] = {{0.3, 0.1, 0.0}, {-0.2, 0.25, 0.0}, {0.03, 0.4, 0.0}, {-0.4, -0.3, 0.0}};
        for (double az : {0.0, 30.0, 200.0}) {
            const auto a = render::cameraMatrices(orbit(az, 90.0), 1.0);
            const auto b = render::cameraMatrices(orbit(az + 90.0, 90.0), 1.0);
            for (const glm::dvec3& p : points) {
                const glm::dvec2 sa = screenOf(a, p) - screenOf(a, target), sb = screenOf(b, p) - screenOf(b, target);
                QVERIFY(glm::length(sa) > 0.05);
                const glm::dvec2 turned(sa.y, -sa.x);  // sa rotated by −90°
                QVERIFY2(glm::length(sb - turned) < 1e-9,
                         qPrintable(QString("az %1: (%2, %3) -> (%4, %5)").arg(az).arg(sa.x).arg(sa.y).arg(sb.x).arg(sb.y)));
            }
        }
        // At az 270 (eye on the −v side) +v is up and +u to the right, as at any lower elevation.
        const auto m = render::cameraMatrices(orbit(270.0, 90.0), 1.0);
        const glm::dvec2 c = screenOf(m, {0.03, -0.02, 0.0});
        const glm::dvec2 right = screenOf(m, {0.13, -0.02, 0.0}) - c, up = screenOf(m, {0.03, 0.08, 0.0}) - c;
        QVERIFY(right.x > 0.05 && std::fabs(right.y) < 1e-9);
        QVERIFY(up.y > 0.05 && std::fabs(up.x) < 1e-9);
    }

    // Below the zenith the view is glm::lookAt with +z up, as it always was.
    void belowTheZenithUpIsTheWorldNormal() {
        for (double el : {0.001, 10.0, 45.0, 60.0, 89.0})
            for (double az : {0.0, 30.0, -120.0}) {
                const render::OrbitCamera c = orbit(az, el);
                const auto m = render::cameraMatrices(c, 1.3);
                const glm::dvec3 target(c.panX, c.panY, 0.0);
                const glm::dmat4 expected = glm::lookAt(m.eye, target, glm::dvec3(0, 0, 1));
                QVERIFY2(maxDifference(m.view, expected) < 1e-12, qPrintable(QString("az %1 el %2").arg(az).arg(el)));
            }
    }

    void noNaNAnywhere() {
        for (double el : {0.001, 1.0, 45.0, 89.999999, 90.0})
            for (double az = -360.0; az <= 360.0; az += 22.5) {
                const auto m = render::cameraMatrices(orbit(az, el), 1.0);
                QVERIFY2(finite(m.view) && finite(m.projection), qPrintable(QString("az %1 el %2").arg(az).arg(el)));
            }
    }
};

QTEST_APPLESS_MAIN(TestCamera)
#include "tst_camera.moc"
