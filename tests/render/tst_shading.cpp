// Self-shadows, acne, silhouettes and the ray/hit buffers on geometry with known answers.
#include "AnalyticFields.hpp"
#include "RenderFixture.hpp"
#include "core/relief/HitAccuracy.hpp"
#include "render/Camera.hpp"

#include <QtTest>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

using namespace relievo;
using namespace relievo::testing;

namespace {

render::RenderSettings unlit(Method m) {
    render::RenderSettings s;
    s.method = m;
    s.material.ambient = 0.0f;  // a shadowed point is then exactly black
    s.material.specular = 0.0f;
    return s;
}

}  // namespace

class Shading : public QObject {
    Q_OBJECT
    std::unique_ptr<RenderFixture> gl;

private slots:
    void initTestCase() { gl = std::make_unique<RenderFixture>(); }
    void cleanupTestCase() { gl.reset(); }

    // A block (depth 0) on a floor (depth 1) lit from +u at 30 degrees: the shadow falls on the
    // -u side and is s / tan(30) plane widths long; the +u side is lit.
    void blockCastsShadowOfExpectedLength_data() {
        QTest::addColumn<int>("method");
        for (Method m : {Method::Linear, Method::Relief, Method::Interval}) QTest::addRow("%s", methodName(m).data()) << int(m);
    }
    void blockCastsShadowOfExpectedLength() {
        QFETCH(int, method);
        const Image depth = blockField(512, 0.4, 0.6);
        render::RenderSettings s = unlit(Method(method));
        s.camera.elevation = 90.0;
        s.light.azimuth = 0.0;
        s.light.elevation = 30.0;
        gl->setDepth(depth, s.depthScale, false);
        Frame f = gl->render(s, 300, 300);
        const double expected = s.depthScale / std::tan(glm::radians(30.0));  // 0.1299
        double shadowStart = 1.0;
        int shadowed = 0, litFar = 0, litFarTotal = 0, litOpposite = 0, litOppositeTotal = 0;
        for (int y = 0; y < f.hits.height; ++y)
            for (int x = 0; x < f.hits.width; ++x) {
                const double u = f.hits.at(x, y, 0), v = f.hits.at(x, y, 1), t = f.hits.at(x, y, 2);
                if (f.hits.at(x, y, 3) < 0.5 || t < 0.99 || v < 0.43 || v > 0.57) continue;  // floor rows beside the block
                const float r = f.radiance.at(x, y, 0);
                if (u > 0.28 && u < 0.39) {  // inside the expected shadow, away from its ends
                    QVERIFY2(r == 0.0f, qPrintable(QString("floor at u=%1 must be in shadow").arg(u)));
                    ++shadowed;
                }
                if (r == 0.0f && u < 0.4) shadowStart = std::min(shadowStart, u);
                if (u > 0.10 && u < 0.26) litFar += r > 0.3f, ++litFarTotal;
                if (u > 0.61 && u < 0.95) litOpposite += r > 0.3f, ++litOppositeTotal;
            }
        QVERIFY(shadowed > 100);
        QCOMPARE(litFar, litFarTotal);
        QCOMPARE(litOpposite, litOppositeTotal);
        QVERIFY(litFarTotal > 100 && litOppositeTotal > 100);
        const double measured = 0.4 - shadowStart;
        qInfo("%s: shadow length %.4f, expected %.4f", methodName(Method(method)).data(), measured, expected);
        // Pixels are ~0.005 uv apart here and the block's top edge is the texel centre at 0.4014:
        // allow two pixels.
        QVERIFY(std::fabs(measured - expected) < 0.01);
    }

    // A flat relief under grazing light must be fully lit: the shadow epsilon absorbs the
    // search's own error (no acne), for distant and point lights.
    void noAcneOnFlatPlaneAtGrazingLight_data() {
        QTest::addColumn<int>("method");
        QTest::addColumn<bool>("pointLight");
        for (Method m : {Method::Linear, Method::Binary, Method::Relief, Method::Interval})
            for (bool point : {false, true}) QTest::addRow("%s %s", methodName(m).data(), point ? "point" : "distant") << int(m) << point;
    }
    void noAcneOnFlatPlaneAtGrazingLight() {
        QFETCH(int, method);
        QFETCH(bool, pointLight);
        const Image depth = flatField(256, 0.537);
        render::RenderSettings s = unlit(Method(method));
        s.camera.elevation = 40.0;
        s.light.azimuth = 70.0;
        s.light.elevation = 5.0;
        s.light.isPoint = pointLight;
        s.light.distance = 3.0;
        gl->setDepth(depth, s.depthScale, false);
        Frame f = gl->render(s, 200, 200);
        int covered = 0, dark = 0;
        for (int y = 0; y < f.hits.height; ++y)
            for (int x = 0; x < f.hits.width; ++x) {
                if (f.hits.at(x, y, 3) < 0.5) continue;
                ++covered;
                if (f.radiance.at(x, y, 0) <= 0.0f) ++dark;
            }
        QVERIFY(covered > 5000);
        QCOMPARE(dark, 0);
    }

    // Hits leaving uv [0,1]^2 are discarded (the outline of the relief shows), exactly where the
    // exact intersection leaves the square; with tiling nothing is discarded.
    void silhouettesWhereExactHitLeavesTheSquare() {
        const Image depth = pyramidField(256);
        render::RenderSettings s = unlit(Method::Relief);
        s.camera.elevation = 30.0;
        s.shadows = false;
        gl->setDepth(depth, s.depthScale, false);
        Frame f = gl->render(s, 200, 200);
        HeightField field(depth, false);
        int onPlane = 0, silhouette = 0, agree = 0;
        for (int y = 0; y < f.rays.height; ++y)
            for (int x = 0; x < f.rays.width; ++x) {
                ReliefRay r{f.rays.at(x, y, 0), f.rays.at(x, y, 1), f.rays.at(x, y, 2), f.rays.at(x, y, 3)};
                if (r.u0 == 0 && r.v0 == 0 && r.du == 0 && r.dv == 0) continue;
                ++onPlane;
                const bool shown = f.hits.at(x, y, 3) > 0.5f;
                silhouette += !shown;
                agree += shown == field.firstHit(r).valid;
                // Discarded pixels leave the background (coverage 0); shown ones are covered.
                QCOMPARE(f.radiance.at(x, y, 3), shown ? 1.0f : 0.0f);
            }
        qInfo("%d plane pixels, %d discarded as silhouette, %.2f%% agree with the exact hit", onPlane, silhouette,
              100.0 * agree / onPlane);
        QVERIFY(silhouette > 300);
        QVERIFY(double(agree) / onPlane >= 0.995);

        s.tiling = true;
        gl->setDepth(depth, s.depthScale, true);
        Frame tiled = gl->render(s, 200, 200);
        for (int y = 0; y < tiled.rays.height; ++y)
            for (int x = 0; x < tiled.rays.width; ++x)
                if (tiled.rays.at(x, y, 2) != 0.0f) QCOMPARE(tiled.hits.at(x, y, 3), 1.0f);
    }

    // The ray buffers against the analytic camera ray, and the hit on a flat relief at depth d.
    void hitBuffersOnFlatRelief_data() {
        QTest::addColumn<int>("method");
        for (Method m : {Method::Texture, Method::Parallax, Method::Linear, Method::Relief, Method::Interval})
            QTest::addRow("%s", methodName(m).data()) << int(m);
    }
    void hitBuffersOnFlatRelief() {
        QFETCH(int, method);
        const Method m = Method(method);
        const double d = 0.37;
        const int W = 101, H = 81;
        const Image depth = fieldFrom(128, 64, [&](double, double) { return d; });  // aspect 0.5
        render::RenderSettings s = unlit(m);
        s.camera = {20.0, 70.0, 1.4, 45.0, 0.0, 0.0};
        gl->setDepth(depth, s.depthScale, false);
        Frame f = gl->render(s, W, H);
        const auto cam = render::cameraMatrices(s.camera, double(W) / H);
        const double aspect = 0.5;
        int covered = 0;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                // Pixel centre (row 0 = top) back to a world ray, then onto the plane z = 0.
                const glm::dvec4 viewport(0, 0, W, H);
                const glm::dvec3 far = glm::unProject(glm::dvec3(x + 0.5, H - 1 - y + 0.5, 1.0), cam.view, cam.projection, viewport);
                const glm::dvec3 dir = glm::normalize(far - cam.eye);
                const double lambda = -cam.eye.z / dir.z;
                const glm::dvec3 p = cam.eye + lambda * dir;
                const double u = p.x + 0.5, v = p.y / aspect + 0.5;
                const bool onPlane = u > 0.002 && u < 0.998 && v > 0.004 && v < 0.996;
                const bool offPlane = u < -0.002 || u > 1.002 || v < -0.004 || v > 1.004;
                if (offPlane) {
                    for (int c = 0; c < 4; ++c) QCOMPARE(f.rays.at(x, y, c), 0.0f);
                    for (int c = 0; c < 4; ++c) QCOMPARE(f.hits.at(x, y, c), 0.0f);
                }
                if (!onPlane) continue;
                ++covered;
                const double du = dir.x * s.depthScale / -dir.z, dv = dir.y / aspect * s.depthScale / -dir.z;
                QVERIFY(std::fabs(f.rays.at(x, y, 0) - u) < 2e-4 && std::fabs(f.rays.at(x, y, 1) - v) < 4e-4);
                QVERIFY(std::fabs(f.rays.at(x, y, 2) - du) < 1e-4 * (1 + std::fabs(du)));
                QVERIFY(std::fabs(f.rays.at(x, y, 3) - dv) < 1e-4 * (1 + std::fabs(dv)));
                const double t = f.hits.at(x, y, 2);
                const double expectT = m == Method::Texture ? 0.0 : d;
                const double tol = m == Method::Linear ? 1.0 / s.steps.linear : 2e-3;
                QVERIFY2(t >= expectT - 1e-3 && t <= expectT + tol, qPrintable(QString("t = %1").arg(t)));
                QVERIFY(std::fabs(f.hits.at(x, y, 0) - (f.rays.at(x, y, 0) + t * f.rays.at(x, y, 2))) < 1e-5);
                QVERIFY(std::fabs(f.hits.at(x, y, 1) - (f.rays.at(x, y, 1) + t * f.rays.at(x, y, 3))) < 1e-5);
            }
        QVERIFY(covered > 1000);
    }
};

QTEST_APPLESS_MAIN(Shading)
#include "tst_shading.moc"
