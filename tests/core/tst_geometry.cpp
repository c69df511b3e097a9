// Geometry images and tangent frames (docs/ALGORITHMS.md §7): the grid rule, holes,
// winding, tangent frames against analytic surfaces, mirrored uv, and the errors for bad inputs.
// Every input is generated at run time (float EXR through writeImage) into a temporary folder.
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"

#include <QTemporaryDir>
#include "ErrorMessages.hpp"

#include <QtTest>

#include <glm/geometric.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string filePath(const QTemporaryDir& dir, const char* name) { return dir.filePath(name).toStdString(); }

double texelU(int i, int w) { return (i + 0.5) / w; }
double texelV(int j, int h) { return 1.0 - (j + 0.5) / h; }

// A geometry image with positions f(u, v) at the texel centres (channels 3, or 4 with alpha 1).
template <class F>
Image positionsImage(int w, int h, F f, int channels = 3) {
    Image img(w, h, channels, 1.0f);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const glm::dvec3 p = f(texelU(i, w), texelV(j, h));
            for (int c = 0; c < 3; ++c) img.at(i, j, c) = float(p[c]);
        }
    return img;
}

Image planeImage(int w, int h, int channels = 3) {
    const double aspect = double(h) / w;
    return positionsImage(w, h, [&](double u, double v) { return glm::dvec3(u - 0.5, (v - 0.5) * aspect, 0.0); },
                          channels);
}

// A half cylinder: θ = π u, x = R cos θ, y = height · v, z = −R sin θ (z negated so that
// cross(∂P/∂u, ∂P/∂v) is the outward radial direction). height = R π · aspect: square texels.
struct Cylinder {
    int w = 512, h = 256;
    double radius = 2.0, thetaMax = kPi;
    double aspect() const { return double(h) / w; }
    double height() const { return radius * thetaMax * aspect(); }
    glm::dvec3 position(double u, double v) const {
        const double t = thetaMax * u;
        return {radius * std::cos(t), height() * v, -radius * std::sin(t)};
    }
    glm::dvec3 normal(double u) const { return {std::cos(thetaMax * u), 0.0, -std::sin(thetaMax * u)}; }
    glm::dvec3 tangent(double u) const { return {-std::sin(thetaMax * u), 0.0, -std::cos(thetaMax * u)}; }
    double uvToWorld() const { return radius * thetaMax; }  // sqrt(|Pu| |Pv| / aspect)
};

double angleDeg(const glm::dvec3& a, const glm::dvec3& b) {
    const double c = glm::dot(glm::normalize(a), glm::normalize(b));
    return std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / kPi;
}

std::size_t expectedSide(int size, int k) { return std::size_t((size - 1) / k + 1 + ((size - 1) % k ? 1 : 0)); }

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Every attribute finite, one of each per vertex, indices in range, every vertex referenced.
void checkWellFormed(const Mesh& m) {
    const std::size_t n = m.vertexCount();
    QCOMPARE(m.uvs.size(), n);
    QCOMPARE(m.normals.size(), n);
    QCOMPARE(m.tangents.size(), n);
    QCOMPARE(m.uvToWorld.size(), n);
    std::vector<char> referenced(n, 0);
    for (std::uint32_t i : m.indices) {
        QVERIFY(i < n);
        referenced[i] = 1;
    }
    for (std::size_t v = 0; v < n; ++v) {
        QVERIFY2(referenced[v], "an unreferenced vertex was kept");
        QVERIFY(finite(m.positions[v]));
        QVERIFY(std::isfinite(m.uvs[v].x) && std::isfinite(m.uvs[v].y));
        QVERIFY(finite(m.normals[v]));
        QVERIFY(finite(glm::vec3(m.tangents[v])));
        QVERIFY(std::fabs(m.tangents[v].w) == 1.0f);
        QVERIFY(std::isfinite(m.uvToWorld[v]) && m.uvToWorld[v] > 0.0f);
        QVERIFY(std::fabs(glm::length(m.normals[v]) - 1.0f) < 1e-5f);
        QVERIFY(std::fabs(glm::length(glm::vec3(m.tangents[v])) - 1.0f) < 1e-5f);
        QVERIFY(std::fabs(glm::dot(m.normals[v], glm::vec3(m.tangents[v]))) < 1e-5f);
    }
}

// Winding: each triangle's geometric normal agrees with its vertices' normals.
void checkWinding(const Mesh& m) {
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const std::uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        const glm::vec3 face = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
        for (std::uint32_t v : {a, b, c}) QVERIFY2(glm::dot(face, m.normals[v]) > 0.0f, "triangle faces away from its normals");
    }
}

// The pixel a grid vertex came from, recovered from its uv (texel centre).
void pixelOf(const glm::vec2& uv, int w, int h, int& i, int& j) {
    i = int(std::lround(double(uv.x) * w - 0.5));
    j = int(std::lround((1.0 - double(uv.y)) * h - 0.5));
}

}  // namespace

class TestGeometry : public QObject {
    Q_OBJECT

private slots:
    void planarGrid_data();
    void planarGrid();
    void planeMeshMatchesPlanePath();
    void cylinderFrames_data();
    void cylinderFrames();
    void mirroredUv();
    void degenerateUvFallsBack();
    void holes_data();
    void holes();
    void badInputs();
    void triangleSizeRange();
    void sizeMismatch();
};

void TestGeometry::planarGrid_data() {
    QTest::addColumn<int>("k");
    QTest::newRow("k=1") << 1;
    QTest::newRow("k=8") << 8;
}

void TestGeometry::planarGrid() {
    QFETCH(int, k);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const int w = 130, h = 97;  // 129 % 8 != 0: the last column is an extra one; 96 % 8 == 0
    const std::string path = filePath(dir, "plane.exr");
    writeImage(path, planeImage(w, h));
    const GeometryImage g = loadGeometryImage(path);
    QCOMPARE(g.width, w);
    QCOMPARE(g.invalidPixels, std::size_t(0));
    MeshStats stats;
    Mesh m = buildGridMesh(g, k, &stats);
    computeTangentFrames(m, g.aspect());
    checkWellFormed(m);
    checkWinding(m);
    const std::size_t nx = expectedSide(w, k), ny = expectedSide(h, k);
    QCOMPARE(m.vertexCount(), nx * ny);
    QCOMPARE(m.triangleCount(), 2 * (nx - 1) * (ny - 1));
    QCOMPARE(stats.triangles, m.triangleCount());
    QCOMPARE(stats.gridTriangles, m.triangleCount());
    QCOMPARE(stats.droppedTriangles, std::size_t(0));
    // The vertex columns are 0, k, 2k, … and w − 1; the rows likewise.
    std::vector<char> seenCol(std::size_t(w), 0), seenRow(std::size_t(h), 0);
    const double aspect = double(h) / w;
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        int i = 0, j = 0;
        pixelOf(m.uvs[v], w, h, i, j);
        QVERIFY(i % k == 0 || i == w - 1);
        QVERIFY(j % k == 0 || j == h - 1);
        seenCol[std::size_t(i)] = seenRow[std::size_t(j)] = 1;
        QCOMPARE(m.uvs[v].x, float(texelU(i, w)));
        QCOMPARE(m.uvs[v].y, float(texelV(j, h)));
        const glm::dvec3 p(m.positions[v]);
        QVERIFY(std::fabs(p.x - (texelU(i, w) - 0.5)) < 1e-6);
        QVERIFY(std::fabs(p.y - (texelV(j, h) - 0.5) * aspect) < 1e-6);
        QCOMPARE(p.z, 0.0);
        QVERIFY(glm::length(m.normals[v] - glm::vec3(0, 0, 1)) < 1e-5f);
        QVERIFY(glm::length(m.tangents[v] - glm::vec4(1, 0, 0, 1)) < 1e-5f);
        QVERIFY(std::fabs(m.uvToWorld[v] - 1.0f) < 1e-5f);
    }
    QVERIFY(seenCol[0] && seenCol[std::size_t(w - 1)] && seenRow[0] && seenRow[std::size_t(h - 1)]);
    std::size_t cols = 0;
    for (char c : seenCol) cols += std::size_t(c);
    QCOMPARE(cols, nx);
}

void TestGeometry::planeMeshMatchesPlanePath() {
    const double aspect = 0.75;
    const Mesh plane = planeMesh(aspect);
    QCOMPARE(plane.vertexCount(), std::size_t(4));
    QCOMPARE(plane.triangleCount(), std::size_t(2));
    for (std::size_t v = 0; v < 4; ++v) {
        const glm::vec2 uv = plane.uvs[v];
        QVERIFY(glm::length(plane.positions[v] - glm::vec3(uv.x - 0.5f, (uv.y - 0.5f) * float(aspect), 0.0f)) < 1e-7f);
    }
    // computeTangentFrames from scratch agrees with the frame planeMesh states.
    Mesh again = plane;
    again.normals.clear();
    again.tangents.clear();
    again.uvToWorld.clear();
    computeTangentFrames(again, aspect);
    checkWellFormed(again);
    checkWinding(again);
    for (std::size_t v = 0; v < 4; ++v) {
        QVERIFY(glm::length(again.normals[v] - plane.normals[v]) < 1e-6f);
        QVERIFY(glm::length(again.tangents[v] - plane.tangents[v]) < 1e-6f);
        QVERIFY(std::fabs(again.uvToWorld[v] - plane.uvToWorld[v]) < 1e-6f);
    }
}

void TestGeometry::cylinderFrames_data() {
    QTest::addColumn<int>("k");
    QTest::newRow("k=1") << 1;
    QTest::newRow("k=8") << 8;
    QTest::newRow("k=20") << 20;
}

void TestGeometry::cylinderFrames() {
    QFETCH(int, k);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Cylinder cyl;
    const std::string path = filePath(dir, "cylinder.exr");
    writeImage(path, positionsImage(cyl.w, cyl.h, [&](double u, double v) { return cyl.position(u, v); }));
    const GeometryImage g = loadGeometryImage(path);
    Mesh m = buildGridMesh(g, k);
    computeTangentFrames(m, g.aspect());
    checkWellFormed(m);
    checkWinding(m);
    QCOMPARE(m.vertexCount(), expectedSide(cyl.w, k) * expectedSide(cyl.h, k));
    double worstN = 0.0, worstT = 0.0, worstB = 0.0, worstScale = 0.0, worstCurvature = 0.0;
    QCOMPARE(m.curvatures.size(), m.vertexCount());
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        const double u = m.uvs[v].x;
        const glm::dvec3 n(m.normals[v]), t(m.tangents[v]);
        worstN = std::max(worstN, angleDeg(n, cyl.normal(u)));
        worstT = std::max(worstT, angleDeg(t, cyl.tangent(u)));
        QCOMPARE(m.tangents[v].w, 1.0f);
        const glm::dvec3 b = double(m.tangents[v].w) * glm::cross(n, t);
        worstB = std::max(worstB, angleDeg(b, glm::dvec3(0, 1, 0)));
        worstScale = std::max(worstScale, std::fabs(m.uvToWorld[v] / cyl.uvToWorld() - 1.0));
        // The shape operator: 1/R along the arc (the outward normal turns with the tangent), 0 along the axis.
        const glm::dvec3 k3(m.curvatures[v]);
        worstCurvature = std::max({worstCurvature, std::fabs(k3.x * cyl.radius - 1.0), std::fabs(k3.y * cyl.radius),
                                   std::fabs(k3.z * cyl.radius)});
    }
    qInfo("k=%d: worst normal %.4f°, tangent %.4f°, bitangent %.4f°, uvToWorld rel. error %.2e, curvature error %.2e / R", k,
          worstN, worstT, worstB, worstScale, worstCurvature);
    QVERIFY(worstCurvature < 1e-2);
    QVERIFY(worstN < 0.5);
    QVERIFY(worstT < 0.5);
    QVERIFY(worstB < 0.5);
    QVERIFY(worstScale < 2e-3);
}

// u runs right-to-left on the left half (x < 0) and left-to-right on the right half: a mirror
// seam along x = 0 with shared vertices.
void TestGeometry::mirroredUv() {
    const int cols = 9, rows = 5;
    Mesh m;
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const float x = -1.0f + 2.0f * float(c) / float(cols - 1), y = float(r) / float(rows - 1);
            m.positions.emplace_back(x, y, 0.0f);
            m.uvs.emplace_back(std::fabs(x), y);
        }
    for (int r = 0; r + 1 < rows; ++r)
        for (int c = 0; c + 1 < cols; ++c) {
            const std::uint32_t bl = std::uint32_t(r * cols + c), br = bl + 1, tl = bl + std::uint32_t(cols), tr = tl + 1;
            m.indices.insert(m.indices.end(), {bl, br, tr, bl, tr, tl});  // counter-clockwise seen from +z
        }
    computeTangentFrames(m);
    checkWellFormed(m);
    checkWinding(m);
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        const float x = m.positions[v].x;
        const glm::vec3 n = m.normals[v], t(m.tangents[v]);
        const float w = m.tangents[v].w;
        QVERIFY(glm::length(n - glm::vec3(0, 0, 1)) < 1e-6f);
        if (x < -1e-6f) {
            QCOMPARE(w, -1.0f);
            QVERIFY(glm::length(t - glm::vec3(-1, 0, 0)) < 1e-6f);
        } else if (x > 1e-6f) {
            QCOMPARE(w, 1.0f);
            QVERIFY(glm::length(t - glm::vec3(1, 0, 0)) < 1e-6f);
        } else {
            // The seam: equal area on both sides; either frame is consistent, never a zero average.
            QVERIFY(std::fabs(std::fabs(t.x) - 1.0f) < 1e-6f);
            QCOMPARE(w, t.x > 0.0f ? 1.0f : -1.0f);
        }
        // The bitangent points along +v (world +y) on both halves: the relief keeps its orientation.
        QVERIFY(glm::length(w * glm::cross(n, t) - glm::vec3(0, 1, 0)) < 1e-6f);
        QVERIFY(std::fabs(m.uvToWorld[v] - 1.0f) < 1e-5f);
    }
}

void TestGeometry::degenerateUvFallsBack() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.uvs = {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}};  // all uv equal
    m.indices = {0, 1, 2};
    computeTangentFrames(m);
    checkWellFormed(m);
    QCOMPARE(m.tangents[0].w, 1.0f);
}

void TestGeometry::holes_data() {
    QTest::addColumn<int>("k");
    QTest::newRow("k=1") << 1;
    QTest::newRow("k=4") << 4;
    QTest::newRow("k=7") << 7;
}

void TestGeometry::holes() {
    QFETCH(int, k);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const int w = 64, h = 48;
    Image img = positionsImage(
        w, h, [](double u, double v) { return glm::dvec3(u, v, 0.1 * std::sin(6.0 * u) * std::cos(5.0 * v)); }, 4);
    img.at(10, 10, 0) = std::numeric_limits<float>::quiet_NaN();
    img.at(30, 20, 1) = std::numeric_limits<float>::infinity();
    img.at(50, 40, 3) = 0.0f;                                  // alpha 0
    img.at(0, 0, 2) = -std::numeric_limits<float>::infinity();  // a corner of the grid
    const std::string path = filePath(dir, "holes.exr");
    writeImage(path, img);
    const GeometryImage g = loadGeometryImage(path);
    QCOMPARE(g.invalidPixels, std::size_t(4));
    MeshStats stats;
    Mesh m = buildGridMesh(g, k, &stats);
    computeTangentFrames(m, g.aspect());
    QCOMPARE(stats.holePixels, std::size_t(4));
    QCOMPARE(stats.triangles, m.triangleCount());
    QCOMPARE(stats.droppedTriangles, stats.gridTriangles - stats.triangles);
    QVERIFY(stats.droppedTriangles > 0);
    if (k == 1) QCOMPARE(stats.droppedTriangles, std::size_t(3 * 8 + 2));  // 4 cells round each inner hole, 1 at the corner
    checkWellFormed(m);
    checkWinding(m);
    // No triangle uses an invalid pixel: neither as a vertex nor inside its cell.
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        int i0 = w, j0 = h, i1 = -1, j1 = -1;
        for (int c = 0; c < 3; ++c) {
            int i = 0, j = 0;
            pixelOf(m.uvs[m.indices[3 * t + std::size_t(c)]], w, h, i, j);
            QVERIFY(g.isValid(i, j));
            i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
        }
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) QVERIFY2(g.isValid(i, j), "a triangle spans a hole");
    }
}

void TestGeometry::badInputs() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    // An integer geometry image.
    const std::string png = filePath(dir, "positions.png");
    writeImage(png, planeImage(16, 16), WriteOptions(PixelFormat::UInt8));
    auto e = errorFrom([&] { loadGeometryImage(png); });
    QVERIFY2(contains(e, png), e ? e->c_str() : "no error");
    QVERIFY2(contains(e, "float positions") && contains(e, "8-bit PNG"), e ? e->c_str() : "no error");
    qInfo("%s", e->c_str());
    // One and two channels.
    for (int channels : {1, 2}) {
        const std::string exr = filePath(dir, channels == 1 ? "one.exr" : "two.exr");
        writeImage(exr, Image(16, 16, channels, 0.5f));
        e = errorFrom([&] { loadGeometryImage(exr); });
        QVERIFY2(contains(e, exr), e ? e->c_str() : "no error");
        QVERIFY2(contains(e, channels == 1 ? "has 1 channel" : "has 2 channels"), e ? e->c_str() : "no error");
    }
    // All NaN.
    const std::string nan = filePath(dir, "nan.exr");
    writeImage(nan, Image(16, 8, 3, std::numeric_limits<float>::quiet_NaN()));
    e = errorFrom([&] { loadGeometryImage(nan); });
    QVERIFY2(contains(e, nan) && contains(e, "no valid pixel"), e ? e->c_str() : "no error");
    // All alpha 0.
    const std::string clear = filePath(dir, "clear.exr");
    writeImage(clear, Image(16, 8, 4, 0.0f));
    e = errorFrom([&] { loadGeometryImage(clear); });
    QVERIFY2(contains(e, clear) && contains(e, "no valid pixel"), e ? e->c_str() : "no error");
    // Half-float EXR is float storage: accepted.
    const std::string half = filePath(dir, "half.exr");
    writeImage(half, planeImage(16, 16), WriteOptions(PixelFormat::Half));
    QCOMPARE(loadGeometryImage(half).invalidPixels, std::size_t(0));
    // A missing file is the image loader's error, naming it.
    const std::string missing = filePath(dir, "missing.exr");
    e = errorFrom([&] { loadGeometryImage(missing); });
    QVERIFY2(contains(e, missing), e ? e->c_str() : "no error");
}

void TestGeometry::triangleSizeRange() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string path = filePath(dir, "small.exr");
    writeImage(path, planeImage(40, 25));
    const GeometryImage g = loadGeometryImage(path);
    QCOMPARE(maxTriangleSize(g), 24);
    for (int k : {0, -3, 25, 1000}) {
        const auto e = errorFrom([&] { buildGridMesh(g, k); });
        QVERIFY2(contains(e, path), e ? e->c_str() : "no error");
        QVERIFY2(contains(e, "triangle size " + std::to_string(k)) && contains(e, "1 to 24"), e ? e->c_str() : "no error");
    }
    // The largest size is one cell tall: 2 rows, 3 columns (0, 24, 39).
    Mesh m = buildGridMesh(g, 24);
    QCOMPARE(m.vertexCount(), std::size_t(6));
    QCOMPARE(m.triangleCount(), std::size_t(4));
}

void TestGeometry::sizeMismatch() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string gi = filePath(dir, "gi.exr"), colour = filePath(dir, "colour.png"), depth = filePath(dir, "depth.exr");
    writeImage(gi, planeImage(64, 48));
    writeImage(colour, Image(32, 32, 3, 0.5f), WriteOptions(PixelFormat::UInt8));
    writeImage(depth, Image(64, 48, 1, 0.5f));
    const GeometryImage g = loadGeometryImage(gi);
    const auto e = errorFrom([&] { checkSameSize(g, probeImage(colour), "colour map"); });
    QVERIFY2(contains(e, gi) && contains(e, colour), e ? e->c_str() : "no error");
    QVERIFY2(contains(e, "32×32") && contains(e, "64×48") && contains(e, "colour map"), e ? e->c_str() : "no error");
    QVERIFY(!errorFrom([&] { checkSameSize(g, probeImage(depth), "depth map"); }));
}

QTEST_APPLESS_MAIN(TestGeometry)
#include "tst_geometry.moc"
