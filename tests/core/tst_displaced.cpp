// The displaced-surface reference (core/geometry/DisplacedSurface.hpp): exact answers on a plane of
// constant depth, agreement with HeightField::firstHit on a wavy plane, the displaced radius of a
// cylinder built from a geometry image, misses and holes, bad inputs, and the cost of a trace.
#include "core/geometry/DisplacedSurface.hpp"
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/relief/HeightField.hpp"
#include "core/Error.hpp"

#include "ErrorMessages.hpp"

#include <QElapsedTimer>
#include <QtTest>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace relievo;
using relievo::testing::errorFrom;

namespace {

constexpr double kPi = 3.14159265358979323846;

double texelU(int i, int w) { return (i + 0.5) / w; }
double texelV(int j, int h) { return 1.0 - (j + 0.5) / h; }

template <class F>
Image depthImage(int w, int h, F f) {
    Image img(w, h, 1);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) img.at(i, j) = float(f(texelU(i, w), texelV(j, h)));
    return img;
}

Image wavyDepth(int w, int h) {
    return depthImage(w, h, [](double u, double v) {
        return 0.5 + 0.4 * std::sin(6 * kPi * u) * std::cos(4 * kPi * v);
    });
}

// A geometry image with positions f(u, v) at the texel centres, alpha 1 (4 channels).
template <class F>
Image positionsImage(int w, int h, F f) {
    Image img(w, h, 4, 1.0f);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const glm::dvec3 p = f(texelU(i, w), texelV(j, h));
            for (int c = 0; c < 3; ++c) img.at(i, j, c) = float(p[c]);
        }
    return img;
}

// Unit direction from azimuth φ and elevation below the horizon ε (pointing down: z < 0).
glm::dvec3 downward(double azimuth, double elevation) {
    return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), -std::sin(elevation)};
}

double percentile(std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

// The half cylinder of tst_geometry: θ = π u, x = R cos θ, y = height · v, z = −R sin θ, square texels.
struct Cylinder {
    int w = 256, h = 128;
    double radius = 2.0;
    double height() const { return radius * kPi * double(h) / w; }
    glm::dvec3 position(double u, double v) const {
        return {radius * std::cos(kPi * u), height() * v, -radius * std::sin(kPi * u)};
    }
    double sigma() const { return radius * kPi; }
};

}  // namespace

class TestDisplaced : public QObject {
    Q_OBJECT
private slots:
    void constantDepthPlaneIsExact();
    void wavyPlaneMatchesHeightField();
    void cylinderRadius();
    void tilingAtTheBorder();
    void missesAndHoles();
    void badInputs();
    void timing();
};

void TestDisplaced::constantDepthPlaneIsExact() {
    const double aspect = 0.75, s = 0.1, c = 0.25;
    const Mesh plane = planeMesh(aspect);
    const Image depth(64, 48, 1, float(c));
    for (int m : {1, 3}) {
        const DisplacedSurface surface(plane, depth, s, m);
        QVERIFY(surface.triangleCount() == std::size_t(2 * (64 * m + 1) * (48 * m + 1)));
        std::mt19937 rng(7 + m);
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        double maxZ = 0, maxUv = 0, maxDist = 0;
        for (int k = 0; k < 4000; ++k) {
            const double x = (uni(rng) - 0.5) * 0.9999, y = (uni(rng) - 0.5) * aspect * 0.9999;
            const glm::dvec3 target(x, y, -s * c);
            const glm::dvec3 dir = downward(2 * kPi * uni(rng), (5.0 + 85.0 * uni(rng)) * kPi / 180.0);
            const double scale = k % 2 ? 1.0 : 2.5;  // a non-unit direction on every other ray
            const auto hit = surface.trace(target - 3.0 * dir, scale * dir);
            QVERIFY(hit.hit);
            maxZ = std::max(maxZ, std::fabs(hit.point.z + s * c));
            maxUv = std::max(maxUv, glm::length(hit.uv - glm::dvec2(x + 0.5, y / aspect + 0.5)));
            maxDist = std::max(maxDist, std::fabs(hit.distance - 3.0));
            QVERIFY(hit.macroTriangle < 2);
        }
        qDebug("constant plane m=%d: max |z + s c| %.2e, max |uv - analytic| %.2e, max |distance - 3| %.2e", m,
               maxZ, maxUv, maxDist);
        QVERIFY(maxZ <= 1e-9);
        QVERIFY(maxUv <= 1e-9);
        QVERIFY(maxDist <= 1e-9);
    }
}

void TestDisplaced::wavyPlaneMatchesHeightField() {
    const int W = 64, H = 64;
    const double s = 0.1;
    const Image depth = wavyDepth(W, H);
    const Mesh plane = planeMesh(depth.aspect());
    const double a = depth.aspect();
    const DisplacedSurface surface(plane, depth, s, 4);
    const HeightField field(depth, false);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<double> errors;
    int misses = 0;
    for (int k = 0; k < 20000; ++k) {
        const double u0 = 0.15 + 0.7 * uni(rng), v0 = 0.15 + 0.7 * uni(rng);
        const glm::dvec3 V = downward(2 * kPi * uni(rng), kPi / 4);
        const glm::dvec3 entry(u0 - 0.5, (v0 - 0.5) * a, 0.0);
        const auto hit = surface.trace(entry - 0.5 * V, V);
        if (!hit.hit) {
            ++misses;
            continue;
        }
        ReliefRay ray;
        ray.u0 = u0;
        ray.v0 = v0;
        ray.du = V.x * s / -V.z;
        ray.dv = V.y / a * s / -V.z;
        const RayHit ref = field.firstHit(ray);
        QVERIFY(ref.valid);
        errors.push_back(std::max(std::fabs(hit.uv.x - ref.u) * W, std::fabs(hit.uv.y - ref.v) * H));
    }
    QCOMPARE(misses, 0);
    const double within = double(std::count_if(errors.begin(), errors.end(), [](double e) { return e <= 0.25; })) /
                          double(errors.size());
    const double p99 = percentile(errors, 0.99), p50 = percentile(errors, 0.5);
    const double worst = *std::max_element(errors.begin(), errors.end());
    qDebug("wavy plane 64x64 m=4, elevation 45 deg, %zu rays: hit error in texels median %.4f, p99 %.4f, max %.4f; "
           "%.2f%% within 0.25 texel",
           errors.size(), p50, p99, worst, 100.0 * within);
    QVERIFY(within >= 0.99);
}

void TestDisplaced::cylinderRadius() {
    const Cylinder cyl;
    const GeometryImage g = geometryFromImage(positionsImage(cyl.w, cyl.h, [&](double u, double v) {
        return cyl.position(u, v);
    }), "cylinder");
    const int k = 4, m = 2;
    Mesh mesh = buildGridMesh(g, k);
    computeTangentFrames(mesh, g.aspect());
    const double s = 0.05, c = 0.5;
    const DisplacedSurface surface(mesh, Image(cyl.w, cyl.h, 1, float(c)), s, m);
    const double R = cyl.radius, target = R - s * cyl.sigma() * c;

    // The bound: the macro triangles are chords of the circle between vertices Δθ = π k / W apart, and
    // the interpolated position and normal are parallel there, so a macro point lies on the radial
    // line at radius between R cos(Δθ/2) and R; the micro triangles are chords again between
    // samples π / (m W) apart. computeTangentFrames' σ comes from the chord width, short of R π by
    // the factor sqrt(chord / arc) ≈ 1 − Δθ²/48. Float positions and normals add ~1e-6 R.
    const double dTheta = kPi * k / cyl.w, dThetaMicro = kPi / (m * cyl.w);
    const double bound = R * (1 - std::cos(dTheta / 2)) + R * (1 - std::cos(dThetaMicro / 2)) +
                         s * c * cyl.sigma() * dTheta * dTheta / 24 + 1e-5 * R;
    QVERIFY(bound <= 1e-3 * R);

    std::mt19937 rng(5);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    double maxRadius = 0, maxPoint = 0, maxUv = 0;
    for (int n = 0; n < 5000; ++n) {
        // Rays from outside towards a point near the axis.
        const double theta = kPi * (0.05 + 0.9 * uni(rng)), y = cyl.height() * (0.1 + 0.8 * uni(rng));
        const glm::dvec3 origin(3 * R * std::cos(theta), y, -3 * R * std::sin(theta));
        const glm::dvec3 aim(0.3 * R * (uni(rng) - 0.5), cyl.height() * uni(rng), 0.3 * R * (uni(rng) - 0.5));
        const auto hit = surface.trace(origin, aim - origin);
        QVERIFY(hit.hit);
        QVERIFY(hit.macroTriangle < mesh.triangleCount());
        maxRadius = std::max(maxRadius, std::fabs(std::hypot(hit.point.x, hit.point.z) - target));

        // Radial rays: the hit is the analytic point at the same angle and height.
        const double u = 0.05 + 0.9 * uni(rng), v = 0.05 + 0.9 * uni(rng);
        const glm::dvec3 radial(std::cos(kPi * u), 0.0, -std::sin(kPi * u));
        const glm::dvec3 expected = target * radial + glm::dvec3(0, cyl.height() * v, 0);
        const auto rh = surface.trace(expected + 2.0 * R * radial, -radial);
        QVERIFY(rh.hit);
        maxPoint = std::max(maxPoint, glm::length(rh.point - expected));
        maxUv = std::max(maxUv, std::max(std::fabs(rh.uv.x - u) * cyl.w, std::fabs(rh.uv.y - v) * cyl.h));
    }
    qDebug("cylinder R=%g, k=%d, m=%d: target radius %.6f; max radius error %.3e (bound %.3e = %.2e R), "
           "radial rays: max point error %.3e, max uv error %.4f texel",
           R, k, m, target, maxRadius, bound, bound / R, maxPoint, maxUv);
    QVERIFY(maxRadius <= bound);
    QVERIFY(maxPoint <= bound);
    QVERIFY(maxUv <= 0.05);
}

// Between u = 0 and the first texel centre the surface is linear in u between the border sample
// and the centre sample, which is also what the bilinear depth is there: clamped, the first
// column's value; wrapped, the mean of the first and last columns at u = 0.
void TestDisplaced::tilingAtTheBorder() {
    const int W = 40, H = 30;
    const double s = 0.1;
    Image depth(W, H, 1, 0.2f);
    for (int j = 0; j < H; ++j) depth.at(W - 1, j) = 0.6f;
    for (bool tiling : {false, true}) {
        const DisplacedSurface surface(planeMesh(depth.aspect()), depth, s, 1, tiling);
        const HeightField field(depth, tiling);
        for (double f : {0.0, 0.1, 0.25, 0.4}) {
            const double u = f / W, v = 0.5;
            const auto hit = surface.trace({u - 0.5, (v - 0.5) * depth.aspect(), 1.0}, {0, 0, -1});
            QVERIFY(hit.hit);
            QVERIFY(std::fabs(hit.point.z + s * field.sample(u, v)) <= 1e-9);
        }
    }
    const HeightField wrapped(depth, true);
    QVERIFY(std::fabs(wrapped.sample(0.0, 0.5) - 0.4) <= 1e-6);
}

void TestDisplaced::missesAndHoles() {
    const Image depth(32, 32, 1, 0.5f);
    const DisplacedSurface plane(planeMesh(1.0), depth, 0.1, 1);
    QVERIFY(!plane.trace({0, 0, 1}, {0, 0, 1}).hit);            // pointing away
    QVERIFY(!plane.trace({2, 0, 1}, {0, 0, -1}).hit);           // beside the plane
    QVERIFY(!plane.trace({0, 0, 1}, {1, 0, 0}).hit);            // parallel, above
    QVERIFY(!plane.trace({0, 0, -1}, {0, 0, -1}).hit);          // below, pointing away
    QVERIFY(!plane.trace({0, 0, 1}, {0, 0, 0}).hit);            // no direction
    QVERIFY(plane.trace({0, 0, 1}, {0, 0, -1}).hit);

    // A flat geometry image covers uv between the outer texel centres; samples on that border
    // (m odd puts samples on texel centres) count as inside despite the float uv of the vertices.
    const int W = 64, H = 64;
    Image img = positionsImage(W, H, [](double u, double v) { return glm::dvec3(u - 0.5, v - 0.5, 0.0); });
    {
        const int w = 90, h = 70;  // texel centres that are not exact floats
        const GeometryImage full = geometryFromImage(
            positionsImage(w, h, [](double u, double v) { return glm::dvec3(u - 0.5, v - 0.5, 0.0); }), "plane");
        Mesh mesh = buildGridMesh(full, 1);
        computeTangentFrames(mesh, full.aspect());
        const Image flat(w, h, 1, 0.0f);
        QCOMPARE(DisplacedSurface(mesh, flat, 0.1, 1).triangleCount(), std::size_t(2 * (w - 1) * (h - 1)));
        QCOMPARE(DisplacedSurface(mesh, flat, 0.1, 3).triangleCount(), std::size_t(2 * (3 * w - 3) * (3 * h - 3)));
    }
    // The same with a 16 x 16 block of hole pixels, columns and rows 24 … 39.
    for (int j = 24; j < 40; ++j)
        for (int i = 24; i < 40; ++i) img.at(i, j, 3) = 0.0f;
    const GeometryImage g = geometryFromImage(img, "holed plane");
    Mesh mesh = buildGridMesh(g, 1);
    computeTangentFrames(mesh, g.aspect());
    const double s = 0.05;
    const DisplacedSurface surface(mesh, Image(W, H, 1, 0.3f), s, 2);
    const auto worldOf = [&](double i, double j) {
        return glm::dvec3(texelU(0, W) + i / W - 0.5, texelV(0, H) - j / H - 0.5, 0.0);
    };
    int inside = 0, outside = 0;
    for (double j = 25.0; j <= 38.0; j += 0.25)
        for (double i = 25.0; i <= 38.0; i += 0.25) {
            const glm::dvec3 p = worldOf(i, j);
            for (const glm::dvec3& d : {glm::dvec3(0, 0, -1), downward(0.3, kPi / 4), downward(2.5, kPi / 4)}) {
                const auto hit = surface.trace(p - d, d);
                if (hit.hit) ++inside;
            }
            // The same offsets shifted by 20 texels lie on the surface.
            if (surface.trace(worldOf(i - 20.0, j) + glm::dvec3(0, 0, 1), {0, 0, -1}).hit) ++outside;
        }
    QCOMPARE(inside, 0);
    QCOMPARE(outside, 53 * 53);
}

void TestDisplaced::badInputs() {
    const Mesh plane = planeMesh(1.0);
    const Image depth(8, 8, 1, 0.5f);
    QVERIFY(errorFrom([&] { DisplacedSurface(Mesh{}, depth, 0.1); }));
    QVERIFY(errorFrom([&] { DisplacedSurface(plane, Image(8, 8, 3, 0.5f), 0.1); }));
    QVERIFY(errorFrom([&] { DisplacedSurface(plane, Image{}, 0.1); }));
    QVERIFY(errorFrom([&] { DisplacedSurface(plane, depth, 0.1, 0); }));
    QVERIFY(errorFrom([&] { DisplacedSurface(plane, depth, std::nan("")); }));
    Mesh noNormals = plane;
    noNormals.normals.clear();
    QVERIFY(errorFrom([&] { DisplacedSurface(noNormals, depth, 0.1); }));
    Mesh noScale = plane;
    noScale.uvToWorld.pop_back();
    QVERIFY(errorFrom([&] { DisplacedSurface(noScale, depth, 0.1); }));
    Mesh badIndex = plane;
    badIndex.indices[0] = 99;
    QVERIFY(errorFrom([&] { DisplacedSurface(badIndex, depth, 0.1); }));
    const DisplacedSurface ok(plane, depth, 0.1);
    QVERIFY(errorFrom([&] { ok.traceAll({glm::dvec3(0)}, {}); }));
}

void TestDisplaced::timing() {
    const Image depth = wavyDepth(256, 256);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const std::size_t n = 100000;
    std::vector<glm::dvec3> origins(n), dirs(n);
    // Entries within 0.3 of the centre, elevations 30° … 90°: the hit (depth ≤ 0.9, s = 0.1) stays
    // within 0.16 of the entry, on the plane.
    for (std::size_t k = 0; k < n; ++k) {
        dirs[k] = downward(2 * kPi * uni(rng), (30.0 + 60.0 * uni(rng)) * kPi / 180.0);
        origins[k] = glm::dvec3(0.6 * (uni(rng) - 0.5), 0.6 * (uni(rng) - 0.5), 0.0) - 0.5 * dirs[k];
    }
    for (int m : {1, 2}) {
        QElapsedTimer timer;
        timer.start();
        const DisplacedSurface surface(planeMesh(1.0), depth, 0.1, m);
        const double build = double(timer.nsecsElapsed()) * 1e-9;
        timer.restart();
        const auto hits = surface.traceAll(origins, dirs);
        const double trace = double(timer.nsecsElapsed()) * 1e-9;
        const auto hitCount =
            std::count_if(hits.begin(), hits.end(), [](const DisplacedSurface::Hit& h) { return h.hit; });
        qDebug("256x256 depth, m=%d: %zu micro triangles, build %.3f s; %zu rays traceAll %.3f s (%.2f Mrays/s)", m,
               surface.triangleCount(), build, n, trace, double(n) / trace * 1e-6);
        QCOMPARE(std::size_t(hitCount), n);
        for (std::size_t k = 0; k < n; k += 997) {
            const auto h = surface.trace(origins[k], dirs[k]);
            QCOMPARE(h.distance, hits[k].distance);
        }
        QVERIFY(build + trace < 30.0);
    }
}

QTEST_APPLESS_MAIN(TestDisplaced)
#include "tst_displaced.moc"
