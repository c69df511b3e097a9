// Panoramic formats and transforms (docs/ALGORITHMS.md §6): direction ↔ coordinate consistency,
// known directions, round trips through every format, the synthetic mirrored ball, rotations,
// the automatic circle fit, and the errors for bad inputs. Every image is generated in memory.
#include "core/probe/Panorama.hpp"
#include "core/Error.hpp"
#include "core/lighting/Probe.hpp"

#include "ErrorMessages.hpp"

#include <QtTest>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr PanoramaFormat kAll[] = {PanoramaFormat::Ball, PanoramaFormat::Angular, PanoramaFormat::LatLong,
                                   PanoramaFormat::Cross, PanoramaFormat::Faces};

// A smooth RGB environment defined on directions (so it is continuous across the seam and poles).
glm::dvec3 envAt(const glm::dvec3& d) {
    // Low frequencies plus a wave of about 25 lat-long pixels (256×128) per period.
    const double wave = 0.08 * std::sin(10.0 * d.x + 7.0 * d.z) * std::cos(6.0 * d.y);
    return {0.5 + 0.3 * d.x + 0.15 * std::sin(2.0 * d.y + 1.0 * d.z) + wave,
            0.5 + 0.25 * d.z + 0.1 * d.x * d.y,
            0.45 + 0.2 * d.y - 0.15 * d.z * d.x + 0.1 * std::cos(3.0 * d.x) - wave};
}

Image envLatLong(int w, int h, const glm::dmat3& R = glm::dmat3(1.0)) {
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 v = envAt(R * probeDirection(x + 0.5, y + 0.5, w, h));
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(v[c]);
        }
    return img;
}

glm::dmat3 rotZ(double deg) { return glm::dmat3(glm::rotate(glm::dmat4(1.0), deg * kPi / 180.0, glm::dvec3(0, 0, 1))); }
glm::dmat3 rotAxis(double deg, glm::dvec3 axis) {
    return glm::dmat3(glm::rotate(glm::dmat4(1.0), deg * kPi / 180.0, glm::normalize(axis)));
}

struct Stats {
    double psnr = 0.0, maxErr = 0.0;
    std::size_t pixels = 0;
};

// PSNR (peak 1) and max error over the lat-long pixels whose direction passes `keep`.
Stats compare(const Image& a, const Image& b, const std::function<bool(const glm::dvec3&)>& keep) {
    Stats s;
    double se = 0.0;
    std::size_t n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!keep(probeDirection(x + 0.5, y + 0.5, a.width, a.height))) continue;
            for (int c = 0; c < a.channels; ++c) {
                const double e = double(a.at(x, y, c)) - double(b.at(x, y, c));
                se += e * e;
                s.maxErr = std::max(s.maxErr, std::abs(e));
                ++n;
            }
            ++s.pixels;
        }
    s.psnr = n ? 10.0 * std::log10(1.0 / (se / double(n))) : 0.0;
    return s;
}

bool everywhere(const glm::dvec3&) { return true; }
// Away from the ball's rim: more than 20° from the direction `rim` (−x_p for the standard camera).
std::function<bool(const glm::dvec3&)> awayFrom(glm::dvec3 rim, double deg = 20.0) {
    const double c = std::cos(deg * kPi / 180.0);
    return [rim, c](const glm::dvec3& d) { return glm::dot(d, rim) < c; };
}

void expectDir(PanoramaFormat f, double x, double y, int w, int h, glm::dvec3 want) {
    bool ok = false;
    const glm::dvec3 d = panoramaDirection(f, x, y, w, h, &ok);
    QVERIFY2(ok, panoramaFormatName(f).c_str());
    QVERIFY2(glm::length(d - want) < 1e-9,
             (panoramaFormatName(f) + " at " + std::to_string(x) + "," + std::to_string(y) + ": " + std::to_string(d.x) +
              " " + std::to_string(d.y) + " " + std::to_string(d.z))
                 .c_str());
}

}  // namespace

class TestPanorama : public QObject {
    Q_OBJECT
private slots:
    void names();
    void directionCoordinateConsistency();
    void knownDirections();
    void roundTrips();
    void mirrorBallReproducesEnvironment();
    void rotation();
    void circleFit();
    void ballWithCircle();
    void badInputs();
};

void TestPanorama::names() {
    for (PanoramaFormat f : kAll) QCOMPARE(panoramaFormatFromName(panoramaFormatName(f)), f);
    QCOMPARE(panoramaFormatName(PanoramaFormat::LatLong), std::string("latlong"));
    const auto e = errorFrom([] { panoramaFormatFromName("sphere"); });
    QVERIFY2(contains(e, "sphere") && contains(e, "latlong"), e ? e->c_str() : "no error");
}

void TestPanorama::directionCoordinateConsistency() {
    std::mt19937 rng(7);
    struct Size {
        PanoramaFormat f;
        int w, h;
    };
    const Size sizes[] = {{PanoramaFormat::Ball, 200, 200}, {PanoramaFormat::Angular, 200, 200},
                          {PanoramaFormat::LatLong, 256, 128}, {PanoramaFormat::Cross, 192, 256},
                          {PanoramaFormat::Faces, 384, 64}};
    for (const Size& s : sizes) {
        std::uniform_real_distribution<double> ux(0.0, s.w), uy(0.0, s.h);
        int tested = 0;
        double worst = 0.0;
        for (int k = 0; k < 20000 && tested < 2000; ++k) {
            const double x = ux(rng), y = uy(rng);
            if (s.f == PanoramaFormat::Ball && std::hypot(x - 100, y - 100) > 0.99 * 100) continue;  // rim: ill-conditioned
            bool ok = false;
            const glm::dvec3 d = panoramaDirection(s.f, x, y, s.w, s.h, &ok);
            if (!ok) continue;
            QVERIFY(std::abs(glm::length(d) - 1.0) < 1e-12);
            const auto p = panoramaCoordinate(s.f, d, s.w, s.h);
            QVERIFY(p.has_value());
            bool ok2 = false;
            const glm::dvec3 d2 = panoramaDirection(s.f, p->x, p->y, s.w, s.h, &ok2);
            QVERIFY(ok2);
            worst = std::max(worst, glm::length(d2 - d));
            ++tested;
        }
        std::printf("%-8s dir -> coord -> dir: %d points, worst %.3g\n", panoramaFormatName(s.f).c_str(), tested, worst);
        QVERIFY(tested == 2000);
        QVERIFY2(worst < 1e-9, panoramaFormatName(s.f).c_str());
    }
    // Invalid places.
    bool ok = true;
    panoramaDirection(PanoramaFormat::Ball, 1.0, 1.0, 100, 100, &ok);
    QVERIFY(!ok);
    ok = true;
    panoramaDirection(PanoramaFormat::Angular, 99.5, 0.5, 100, 100, &ok);
    QVERIFY(!ok);
    ok = true;
    panoramaDirection(PanoramaFormat::Cross, 10.0, 10.0, 192, 256, &ok);  // top-left cell: unused
    QVERIFY(!ok);
    QVERIFY(!panoramaCoordinate(PanoramaFormat::Ball, glm::dvec3(-1, 0, 0), 100, 100).has_value());
    QVERIFY(!panoramaCoordinate(PanoramaFormat::LatLong, glm::dvec3(0, 0, 0), 200, 100).has_value());
}

void TestPanorama::knownDirections() {
    const double h2 = std::sqrt(0.5);
    // Ball: the centre shows the camera (+x_p); 45° normals (u = √½) show +y_p right, +z_p up.
    expectDir(PanoramaFormat::Ball, 100, 100, 200, 200, {1, 0, 0});
    expectDir(PanoramaFormat::Ball, 100 + 100 * h2, 100, 200, 200, {0, 1, 0});
    expectDir(PanoramaFormat::Ball, 100, 100 - 100 * h2, 200, 200, {0, 0, 1});
    expectDir(PanoramaFormat::Ball, 200, 100, 200, 200, {-1, 0, 0});  // the rim: behind the ball
    // Lat-long: centre = −x_p; quarter right = +y_p; top = +z_p.
    expectDir(PanoramaFormat::LatLong, 128, 64, 256, 128, {-1, 0, 0});
    expectDir(PanoramaFormat::LatLong, 192, 64, 256, 128, {0, 1, 0});
    expectDir(PanoramaFormat::LatLong, 0, 64, 256, 128, {1, 0, 0});
    // Angular: centre = −x_p, half radius right = +y_p, half radius up = +z_p, rim = +x_p.
    expectDir(PanoramaFormat::Angular, 100, 100, 200, 200, {-1, 0, 0});
    expectDir(PanoramaFormat::Angular, 150, 100, 200, 200, {0, 1, 0});
    expectDir(PanoramaFormat::Angular, 100, 50, 200, 200, {0, 0, 1});
    expectDir(PanoramaFormat::Angular, 200, 100, 200, 200, {1, 0, 0});
    // Faces: +X, −X, +Y, −Y, +Z, −Z centres; the +X face is upright (top edge towards +z).
    const glm::dvec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int i = 0; i < 6; ++i) expectDir(PanoramaFormat::Faces, 64 * i + 32, 32, 384, 64, axes[i]);
    expectDir(PanoramaFormat::Faces, 32, 0, 384, 64, glm::normalize(glm::dvec3(1, 0, 1)));
    expectDir(PanoramaFormat::Faces, 64 + 64, 32, 384, 64, glm::normalize(glm::dvec3(-1, 1, 0)));  // −X right edge: +y
    // Cross cells: up, left, front, right, down, back.
    expectDir(PanoramaFormat::Cross, 96, 32, 192, 256, {0, 0, 1});
    expectDir(PanoramaFormat::Cross, 32, 96, 192, 256, {0, -1, 0});
    expectDir(PanoramaFormat::Cross, 96, 96, 192, 256, {-1, 0, 0});
    expectDir(PanoramaFormat::Cross, 160, 96, 192, 256, {0, 1, 0});
    expectDir(PanoramaFormat::Cross, 96, 160, 192, 256, {0, 0, -1});
    expectDir(PanoramaFormat::Cross, 96, 224, 192, 256, {1, 0, 0});
    // Cross seams: front/up, down/back.
    expectDir(PanoramaFormat::Cross, 96, 64, 192, 256, glm::normalize(glm::dvec3(-1, 0, 1)));
    expectDir(PanoramaFormat::Cross, 96, 192, 192, 256, glm::normalize(glm::dvec3(1, 0, -1)));
    // Coordinates of known directions.
    auto p = panoramaCoordinate(PanoramaFormat::LatLong, {0, 0, 1}, 256, 128);
    QVERIFY(p && std::abs(p->y) < 1e-12);
    p = panoramaCoordinate(PanoramaFormat::Ball, {1, 0, 0}, 200, 200);
    QVERIFY(p && std::abs(p->x - 100) < 1e-9 && std::abs(p->y - 100) < 1e-9);
    p = panoramaCoordinate(PanoramaFormat::Angular, {1, 0, 0}, 200, 200);
    QVERIFY(p && std::abs(std::hypot(p->x - 100, p->y - 100) - 100) < 1e-9);
}

void TestPanorama::roundTrips() {
    const Image env = envLatLong(256, 128);
    struct Case {
        PanoramaFormat f;
        double minPsnr, maxErr;
    };
    // Measured (2×2 supersampling both ways): ball 64.7 dB / 0.0056, angular 65.9 / 0.0020,
    // cross and faces 64.4 / 0.0029.
    const Case cases[] = {{PanoramaFormat::Ball, 58.0, 0.012},
                          {PanoramaFormat::Angular, 58.0, 0.006},
                          {PanoramaFormat::Cross, 58.0, 0.006},
                          {PanoramaFormat::Faces, 58.0, 0.006}};
    for (const Case& c : cases) {
        const Image mid = convertPanorama(env, PanoramaFormat::LatLong, c.f);
        const Image back = convertPanorama(mid, c.f, PanoramaFormat::LatLong);
        QCOMPARE(back.width, 256);
        QCOMPARE(back.height, 128);
        QCOMPARE(back.channels, 3);
        const Stats s = c.f == PanoramaFormat::Ball ? compare(back, env, awayFrom({-1, 0, 0})) : compare(back, env, everywhere);
        std::printf("latlong -> %-7s (%dx%d) -> latlong: PSNR %.2f dB, max error %.4f over %zu pixels%s\n",
                    panoramaFormatName(c.f).c_str(), mid.width, mid.height, s.psnr, s.maxErr, s.pixels,
                    c.f == PanoramaFormat::Ball ? " (beyond 20 deg of -x)" : "");
        QVERIFY2(s.psnr >= c.minPsnr, panoramaFormatName(c.f).c_str());
        QVERIFY2(s.maxErr <= c.maxErr, panoramaFormatName(c.f).c_str());
        if (c.f == PanoramaFormat::Ball) {
            const auto rim = awayFrom({-1, 0, 0});
            const Stats r = compare(back, env, [&](const glm::dvec3& d) { return !rim(d); });
            std::printf("  (ball, within 20 deg of -x, not asserted: PSNR %.2f dB, max error %.4f)\n", r.psnr, r.maxErr);
        }
    }
    // Default sizes.
    QCOMPARE(convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::Cross).width, 192);
    QCOMPARE(convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::Faces).height, 64);
    PanoramaOptions o;
    o.width = 64;
    const Image small = convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::LatLong, o);
    QCOMPARE(small.height, 32);
    // Channel count kept (grey).
    Image grey(64, 32, 1, 0.25f);
    const Image g2 = convertPanorama(grey, PanoramaFormat::LatLong, PanoramaFormat::Angular);
    QCOMPARE(g2.channels, 1);
    QCOMPARE(g2.at(32, 32), 0.25f);
    QCOMPARE(g2.at(0, 0), 0.0f);  // outside the disc: black
}

void TestPanorama::mirrorBallReproducesEnvironment() {
    const Image env = envLatLong(256, 128);
    // The standard camera.
    const Image ball = renderMirrorBall(env, 512);
    QCOMPARE(ball.width, 512);
    QCOMPARE(ball.at(0, 0, 0), 0.0f);
    PanoramaOptions o;
    o.width = 256;
    const Image back = convertPanorama(ball, PanoramaFormat::Ball, PanoramaFormat::LatLong, o);
    const Stats s = compare(back, env, awayFrom({-1, 0, 0}));
    std::printf("renderMirrorBall 512 -> latlong 256x128: PSNR %.2f dB, max error %.4f (beyond 20 deg of -x)\n", s.psnr, s.maxErr);
    QVERIFY(s.psnr >= 60.0);  // measured 69.1 dB; the acceptance bound is 35 dB
    // A second view 90° away about z: unwrapped, then turned by the same R onto the first.
    const glm::dmat3 R = rotZ(90.0);
    const Image ball2 = renderMirrorBall(env, 512, R);
    o.rotation = R;
    const Image back2 = convertPanorama(ball2, PanoramaFormat::Ball, PanoramaFormat::LatLong, o);
    const Stats s2 = compare(back2, env, awayFrom(R * glm::dvec3(-1, 0, 0)));
    std::printf("second view (90 deg about z), rotated back: PSNR %.2f dB, max error %.4f\n", s2.psnr, s2.maxErr);
    QVERIFY(s2.psnr >= 60.0);
    // Without the rotation it is the environment turned by Rᵀ (not the environment itself).
    o.rotation = glm::dmat3(1.0);
    const Image unturned = convertPanorama(ball2, PanoramaFormat::Ball, PanoramaFormat::LatLong, o);
    QVERIFY(compare(unturned, env, awayFrom(R * glm::dvec3(-1, 0, 0))).psnr < 25.0);
    QVERIFY(compare(unturned, envLatLong(256, 128, R), awayFrom({-1, 0, 0})).psnr >= 35.0);
}

void TestPanorama::rotation() {
    const Image env = envLatLong(256, 128);
    const glm::dmat3 R = rotAxis(37.0, {0.3, -0.5, 0.8});
    PanoramaOptions o;
    o.rotation = R;
    const Image turned = convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::LatLong, o);
    // The output shows the input turned by R: out(ω) = in(Rᵀ ω).
    const Image expected = envLatLong(256, 128, glm::transpose(R));
    const Stats s = compare(turned, expected, everywhere);
    std::printf("latlong rotation (37 deg): PSNR %.2f dB, max error %.4f\n", s.psnr, s.maxErr);
    QVERIFY(s.psnr >= 62.0);  // measured 72.6 dB, max 0.0019
    QVERIFY(s.maxErr <= 0.006);
    // The other way round is clearly wrong.
    QVERIFY(compare(turned, envLatLong(256, 128, R), everywhere).psnr < 35.0);
    // Rotating about z by 90° (counter-clockwise seen from above: −x_p goes to −y_p) shifts the
    // lat-long by a quarter turn to the left: a feature at φ moves to φ − 90°.
    // One sample per pixel: the samples land on input pixel centres, so the shift is exact.
    o.rotation = rotZ(90.0);
    o.supersample = 1;
    const Image shifted = convertPanorama(env, PanoramaFormat::LatLong, PanoramaFormat::LatLong, o);
    double worst = 0.0;
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 256; ++x)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, double(std::abs(shifted.at((x + 192) % 256, y, c) - env.at(x, y, c))));
    std::printf("90 deg about z = quarter shift: max error %.2g\n", worst);
    QVERIFY(worst < 1e-4);
}

void TestPanorama::circleFit() {
    const Image smooth = envLatLong(256, 128);
    // An HDR sky with a sun of radiance 2·10⁴ (strong edges inside the ball), dimmed overall so that
    // its ground is darker than the background in places.
    Image sky = makeSkyProbe(256, 128);
    for (float& v : sky.pixels) v *= 0.3f;
    const Image white(64, 32, 1, 1.0f);
    struct Case {
        int W, H, size, ox, oy;
        const Image* env;
    };
    const Case cases[] = {{320, 240, 161, 71, 37, &smooth}, {300, 300, 200, 40, 60, &smooth},
                          {256, 200, 120, 100, 20, &smooth}, {320, 260, 180, 90, 50, &sky}};
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.03);
    for (const Case& k : cases) {
        const Image ball = renderMirrorBall(*k.env, k.size, rotZ(20.0));
        const Image cover = renderMirrorBall(white, k.size);
        Image photo(k.W, k.H, 3);
        for (int y = 0; y < k.H; ++y)
            for (int x = 0; x < k.W; ++x)
                for (int c = 0; c < 3; ++c) {
                    double v = 0.12 + 0.05 * std::sin(0.05 * x + 0.03 * y + c) + noise(rng);
                    const int bx = x - k.ox, by = y - k.oy;
                    if (bx >= 0 && by >= 0 && bx < k.size && by < k.size)
                        v = ball.at(bx, by, c) + (1.0 - cover.at(bx, by)) * v;
                    photo.at(x, y, c) = float(std::max(0.0, v));
                }
        const BallCircle fit = fitBallCircle(photo);
        const double cx = k.ox + 0.5 * k.size, cy = k.oy + 0.5 * k.size, r = 0.5 * k.size;
        std::printf("circle fit: true (%.2f, %.2f, r %.2f), fit (%.2f, %.2f, r %.2f), errors %.3f %.3f %.3f px\n", cx, cy, r,
                    fit.cx, fit.cy, fit.radius, fit.cx - cx, fit.cy - cy, fit.radius - r);
        QVERIFY(std::abs(fit.cx - cx) < 1.0);
        QVERIFY(std::abs(fit.cy - cy) < 1.0);
        QVERIFY(std::abs(fit.radius - r) < 1.0);
    }
    // A flat photo has no ball.
    const auto e = errorFrom([] { fitBallCircle(Image(64, 64, 3, 0.5f)); });
    QVERIFY2(contains(e, "ball circle fit"), e ? e->c_str() : "no error");
}

void TestPanorama::ballWithCircle() {
    // A ball inside a larger, non-square photo, unwrapped through the circle option.
    const Image env = envLatLong(256, 128);
    const Image ball = renderMirrorBall(env, 400);
    Image photo(520, 440, 3, 0.3f);
    for (int y = 0; y < 400; ++y)
        for (int x = 0; x < 400; ++x)
            for (int c = 0; c < 3; ++c)
                if (std::hypot(x + 0.5 - 200, y + 0.5 - 200) < 199) photo.at(x + 70, y + 25, c) = ball.at(x, y, c);
    PanoramaOptions o;
    o.circle = BallCircle{270.0, 225.0, 200.0};
    o.width = 256;
    const Image back = convertPanorama(photo, PanoramaFormat::Ball, PanoramaFormat::LatLong, o);
    const Stats s = compare(back, env, awayFrom({-1, 0, 0}));
    std::printf("ball in a 520x440 photo with a circle -> latlong: PSNR %.2f dB\n", s.psnr);
    QVERIFY(s.psnr >= 60.0);  // measured 68.2 dB
}

void TestPanorama::badInputs() {
    const Image ll(256, 128, 3, 0.5f);
    auto check = [](const std::optional<std::string>& e, std::initializer_list<const char*> parts) {
        QVERIFY2(e.has_value(), "no error");
        for (const char* p : parts) QVERIFY2(contains(e, p), e->c_str());
    };
    check(errorFrom([] { convertPanorama(Image(100, 40, 3), PanoramaFormat::LatLong, PanoramaFormat::Ball); }), {"latlong", "2:1", "100×40"});
    check(errorFrom([] { convertPanorama(Image(100, 100, 3), PanoramaFormat::Cross, PanoramaFormat::LatLong); }), {"cross", "3:4"});
    check(errorFrom([] { convertPanorama(Image(100, 20, 3), PanoramaFormat::Faces, PanoramaFormat::LatLong); }), {"faces", "6:1"});
    check(errorFrom([] { convertPanorama(Image(100, 90, 3), PanoramaFormat::Angular, PanoramaFormat::LatLong); }), {"angular", "square"});
    check(errorFrom([] { convertPanorama(Image(100, 90, 3), PanoramaFormat::Ball, PanoramaFormat::LatLong); }), {"ball", "square", "circle"});
    check(errorFrom([] { convertPanorama(Image(), PanoramaFormat::LatLong, PanoramaFormat::Ball); }), {"empty"});
    PanoramaOptions o;
    o.circle = BallCircle{80.0, 50.0, 40.0};
    check(errorFrom([&] { convertPanorama(Image(100, 90, 3), PanoramaFormat::Ball, PanoramaFormat::LatLong, o); }), {"outside", "100×90"});
    o.circle = BallCircle{50.0, 45.0, 0.0};
    check(errorFrom([&] { convertPanorama(Image(100, 90, 3), PanoramaFormat::Ball, PanoramaFormat::LatLong, o); }), {"radius"});
    o = {};
    o.supersample = 0;
    check(errorFrom([&] { convertPanorama(ll, PanoramaFormat::LatLong, PanoramaFormat::Ball, o); }), {"supersample"});
    o = {};
    o.width = 100;
    o.height = 60;
    check(errorFrom([&] { convertPanorama(ll, PanoramaFormat::LatLong, PanoramaFormat::LatLong, o); }), {"latlong output", "100×60", "2:1"});
    o.width = 100;
    o.height = 0;
    check(errorFrom([&] { convertPanorama(ll, PanoramaFormat::LatLong, PanoramaFormat::Cross, o); }), {"cross output", "multiple of 3"});
    o.width = -4;
    check(errorFrom([&] { convertPanorama(ll, PanoramaFormat::LatLong, PanoramaFormat::Ball, o); }), {"negative"});
    check(errorFrom([&] { renderMirrorBall(ll, 0); }), {"size"});
    check(errorFrom([&] { renderMirrorBall(Image(10, 10, 3), 64); }), {"2:1"});
    check(errorFrom([&] { renderMirrorBall(ll, 64, glm::dmat3(1.0), 0); }), {"supersample"});
    // Cancellation.
    struct Cancel : Progress {
        void report(double) override {}
        bool cancelled() const override { return true; }
    } cancel;
    bool threw = false;
    try {
        convertPanorama(ll, PanoramaFormat::LatLong, PanoramaFormat::Ball, {}, &cancel);
    } catch (const Cancelled&) {
        threw = true;
    }
    QVERIFY(threw);
}

QTEST_APPLESS_MAIN(TestPanorama)
#include "tst_panorama.moc"
