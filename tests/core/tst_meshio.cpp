// Imported textured meshes (core/geometry/MeshImport), mesh export (MeshExport) and adaptive
// sampling (Simplify), issue 11. Every input is written as text (OBJ, PLY, glTF JSON) or bytes
// (the glTF .bin) into a temporary folder.
#include "core/Error.hpp"
#include "core/geometry/Mesh.hpp"
#include "core/geometry/MeshExport.hpp"
#include "core/geometry/MeshImport.hpp"
#include "core/geometry/Simplify.hpp"
#include "ErrorMessages.hpp"

#include <QtTest>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <utility>

using namespace relievo;

namespace {

// The message a call throws, empty when it throws none (tests/ErrorMessages.hpp).
std::string errorFrom(const std::function<void()>& f) { return testing::errorFrom(f).value_or(std::string()); }
using testing::contains;

void writeBytes(const std::string& path, const QByteArray& bytes) {
    QFile f(QString::fromStdString(path));
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    QCOMPARE(f.write(bytes), qint64(bytes.size()));
}
void writeText(const std::string& path, const std::string& text) { writeBytes(path, QByteArray::fromStdString(text)); }

// The unit square in z = 0, uv = xy, two counter-clockwise triangles.
const glm::vec3 kPlaneP[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
const glm::vec2 kPlaneUv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
const std::uint32_t kPlaneI[6] = {0, 1, 2, 0, 2, 3};

const char* kPlaneObj =
    "mtllib plane.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl wall\n"
    "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

const char* kPlanePly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "property float s\nproperty float t\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0 0 0\n1 0 0 1 0\n1 1 0 1 1\n0 1 0 0 1\n3 0 1 2\n3 0 2 3\n";

// The plane's glTF buffer: positions, texcoords (glTF's v runs downwards: 1 − v), uint16 indices.
QByteArray planeBin() {
    QByteArray bin;
    auto put = [&](const void* data, int size) { bin.append(static_cast<const char*>(data), size); };
    for (const glm::vec3& p : kPlaneP) put(&p, 12);
    for (const glm::vec2& t : kPlaneUv) {
        const float uv[2] = {t.x, 1.0f - t.y};
        put(uv, 8);
    }
    for (std::uint32_t i : kPlaneI) {
        const std::uint16_t s = std::uint16_t(i);
        put(&s, 2);
    }
    return bin;  // 48 + 32 + 12 = 92 bytes
}

std::string planeGltf(const std::string& binName) {
    return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"material":0}]}],
"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
"textures":[{"source":0}],"images":[{"uri":"albedo.png"}],
"buffers":[{"uri":")" + binName + R"(","byteLength":92}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
{"buffer":0,"byteOffset":80,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}]})";
}

// Corner by corner (vertex numbering may differ): positions, uv and, when both have them, normals.
bool sameCorners(const Mesh& a, const Mesh& b, float tolerance, QString* why) {
    if (a.indices.size() != b.indices.size()) {
        *why = QString("%1 vs %2 indices").arg(a.indices.size()).arg(b.indices.size());
        return false;
    }
    const bool normals = a.normals.size() == a.vertexCount() && b.normals.size() == b.vertexCount();
    for (std::size_t k = 0; k < a.indices.size(); ++k) {
        const std::uint32_t i = a.indices[k], j = b.indices[k];
        const float dp = glm::length(a.positions[i] - b.positions[j]);
        const float dt = glm::length(a.uvs[i] - b.uvs[j]);
        const float dn = normals ? glm::length(a.normals[i] - b.normals[j]) : 0.0f;
        if (!(dp <= tolerance && dt <= tolerance && dn <= tolerance)) {
            *why = QString("corner %1: position %2, uv %3, normal %4 apart").arg(k).arg(dp).arg(dt).arg(dn);
            return false;
        }
    }
    return true;
}

Mesh planeMesh() {
    Mesh m;
    m.positions.assign(std::begin(kPlaneP), std::end(kPlaneP));
    m.uvs.assign(std::begin(kPlaneUv), std::end(kPlaneUv));
    m.indices.assign(std::begin(kPlaneI), std::end(kPlaneI));
    return m;
}

// A 129×129 grid over [-1,1]² of the shallow paraboloid z = 0.05·(x² + y²), with a uv seam at
// x = 0: the left half maps to u in [0, 0.5], the right half, mirrored, to u in [0.55, 1]; the
// seam column is split (same positions, different uv). Normals and tangents filled analytically.
Mesh seamedSheet() {
    const int n = 129, half = 64;
    Mesh m;
    auto z = [](float x, float y) { return 0.05f * (x * x + y * y); };
    std::map<std::pair<int, int>, std::uint32_t> left, right;
    auto add = [&](int col, int row, bool rightIsland) {
        const float x = -1.0f + 2.0f * float(col) / float(n - 1), y = -1.0f + 2.0f * float(row) / float(n - 1);
        m.positions.push_back({x, y, z(x, y)});
        const float v = float(row) / float(n - 1);
        const float u = rightIsland ? 1.0f - 0.45f * float(col - half) / float(half) : 0.5f * float(col) / float(half);
        m.uvs.push_back({u, v});
        m.normals.push_back(glm::normalize(glm::vec3(-0.1f * x, -0.1f * y, 1.0f)));
        m.tangents.push_back(glm::vec4(rightIsland ? -1.0f : 1.0f, 0, 0, rightIsland ? -1.0f : 1.0f));
        return std::uint32_t(m.positions.size() - 1);
    };
    for (int row = 0; row < n; ++row)
        for (int col = 0; col < n; ++col) {
            if (col <= half) left[{col, row}] = add(col, row, false);
            if (col >= half) right[{col, row}] = add(col, row, true);
        }
    for (int row = 0; row + 1 < n; ++row)
        for (int col = 0; col + 1 < n; ++col) {
            auto& island = col < half ? left : right;
            const std::uint32_t a = island[{col, row}], b = island[{col + 1, row}], c = island[{col + 1, row + 1}],
                                d = island[{col, row + 1}];
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
    return m;
}

}  // namespace

class TestMeshIo : public QObject {
    Q_OBJECT

private slots:
    void objPlaneWithTexture() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        writeText(folder + "/plane.obj", kPlaneObj);
        writeText(folder + "/plane.mtl", "newmtl wall\nKd 1 1 1\nmap_Kd maps/albedo.png\n");
        const ImportedMesh imported = importMesh(folder + "/plane.obj");
        const Mesh& m = imported.mesh;
        QCOMPARE(m.vertexCount(), std::size_t(4));
        QCOMPARE(m.triangleCount(), std::size_t(2));
        for (int i = 0; i < 4; ++i) {
            QCOMPARE(m.positions[i], kPlaneP[i]);
            QCOMPARE(m.uvs[i], kPlaneUv[i]);
        }
        for (int k = 0; k < 6; ++k) QCOMPARE(m.indices[k], kPlaneI[k]);
        // None in the file: computeTangentFrames made them, with tangents along +u.
        QCOMPARE(m.normals.size(), std::size_t(4));
        QCOMPARE(m.tangents.size(), std::size_t(4));
        QCOMPARE(m.uvToWorld.size(), std::size_t(4));
        for (int i = 0; i < 4; ++i) {
            QVERIFY(glm::length(m.normals[i] - glm::vec3(0, 0, 1)) < 1e-6f);
            QVERIFY(glm::length(m.tangents[i] - glm::vec4(1, 0, 0, 1)) < 1e-6f);
        }
        QCOMPARE(imported.texturePath, folder + "/maps/albedo.png");
        QVERIFY(!imported.textureEmbedded);
        QCOMPARE(imported.stats.triangles, std::size_t(2));
        QCOMPARE(imported.stats.warnings.size(), std::size_t(1));  // the texture file does not exist
        QVERIFY(contains(imported.stats.warnings[0], "does not exist"));
    }

    void plyAndGltfGiveTheSameMesh() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        writeText(folder + "/plane.obj", kPlaneObj);
        writeText(folder + "/plane.mtl", "newmtl wall\nmap_Kd albedo.png\n");
        writeText(folder + "/plane.ply", kPlanePly);
        writeText(folder + "/plane.gltf", planeGltf("plane.bin"));
        writeBytes(folder + "/plane.bin", planeBin());
        writeBytes(folder + "/albedo.png", "not really a png");
        const ImportedMesh obj = importMesh(folder + "/plane.obj");
        const ImportedMesh ply = importMesh(folder + "/plane.ply");
        const ImportedMesh gltf = importMesh(folder + "/plane.gltf");
        QString why;
        QVERIFY2(sameCorners(obj.mesh, ply.mesh, 0.0f, &why), qPrintable("PLY: " + why));
        QVERIFY2(sameCorners(obj.mesh, gltf.mesh, 1e-7f, &why), qPrintable("glTF: " + why));
        QCOMPARE(gltf.mesh.vertexCount(), std::size_t(4));
        QCOMPARE(gltf.texturePath, folder + "/albedo.png");
        QCOMPARE(obj.texturePath, folder + "/albedo.png");
        QVERIFY(ply.texturePath.empty());
        QVERIFY(gltf.stats.warnings.empty());
    }

    void nodeTransformsAreApplied() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        std::string json = planeGltf("plane.bin");
        // Translate by (0, 0, 2) and mirror x: positions move, the winding stays counter-clockwise
        // as seen from +z (the mirrored node's triangles are flipped back).
        json.replace(json.find("{\"mesh\":0}"), std::strlen("{\"mesh\":0}"),
                     "{\"mesh\":0,\"matrix\":[-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,2,1]}");
        writeText(folder + "/moved.gltf", json);
        writeBytes(folder + "/plane.bin", planeBin());
        const Mesh m = importMesh(folder + "/moved.gltf").mesh;
        QCOMPARE(m.triangleCount(), std::size_t(2));
        for (std::size_t t = 0; t < 2; ++t) {
            const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                            c = m.positions[m.indices[3 * t + 2]];
            QCOMPARE(a.z, 2.0f);
            QVERIFY(a.x <= 0.0f && b.x <= 0.0f && c.x <= 0.0f);
            QVERIFY(glm::cross(b - a, c - a).z > 0.0f);
        }
    }

    void roundTrip_data() {
        QTest::addColumn<QString>("extension");
        QTest::newRow("obj") << ".obj";
        QTest::newRow("ply") << ".ply";
        QTest::newRow("glb") << ".glb";
    }
    void roundTrip() {
        QFETCH(QString, extension);
        QTemporaryDir dir;
        const std::string path = dir.path().toStdString() + "/out" + extension.toStdString();
        Mesh m = seamedSheet();
        // Keep the test small: the lower-left 8 rows of cells (normals and tangents included).
        m.indices.resize(6 * 128 * 8);
        writeMesh(m, path);
        QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::Hidden), QStringList{"out" + extension});
        const ImportedMesh back = importMesh(path);
        QCOMPARE(back.mesh.normals.size(), back.mesh.vertexCount());
        QString why;
        QVERIFY2(sameCorners(m, back.mesh, 1e-6f, &why), qPrintable(why));
        // Seam vertices stay split: the same position with two uv.
        std::set<std::pair<float, float>> seamUv;
        for (std::size_t i = 0; i < back.mesh.vertexCount(); ++i)
            if (back.mesh.positions[i].x == 0.0f && back.mesh.positions[i].y == -1.0f)
                seamUv.insert({back.mesh.uvs[i].x, back.mesh.uvs[i].y});
        QCOMPARE(seamUv.size(), std::size_t(2));
    }

    void badInputs() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        auto expect = [&](const std::string& name, const std::string& problem) {
            const std::string path = folder + "/" + name;
            const std::string message = errorFrom([&] { importMesh(path); });
            QVERIFY2(contains(message, "'" + path + "'"), qPrintable(QString::fromStdString(name + ": " + message)));
            QVERIFY2(contains(message, problem), qPrintable(QString::fromStdString(name + ": " + message)));
        };
        expect("missing.obj", "not found");
        writeText(folder + "/nouv.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
        expect("nouv.obj", "has no texture coordinates");
        writeText(folder + "/empty.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\n");
        expect("empty.obj", "has no triangles");
        writeText(folder + "/lines.obj", "v 0 0 0\nv 1 0 0\nvt 0 0\nl 1 2\n");
        expect("lines.obj", "has no triangles");
        writeText(folder + "/nobuffer.gltf", planeGltf("gone.bin"));
        expect("nobuffer.gltf", "buffer");
        writeText(folder + "/two.obj",
                  "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                  "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 4/4\nusemtl c\nf 1/1 2/2 4/4\n");
        writeText(folder + "/two.mtl", "newmtl a\nmap_Kd a.png\nnewmtl b\nmap_Kd b.png\nnewmtl c\nmap_Kd a.png\n");
        expect("two.obj", "has 2 materials with different textures; Relievo supports one texture atlas");
        writeText(folder + "/corrupt.glb", "glTF\x02\0\0\0garbage that is no binary glTF at all");
        expect("corrupt.glb", "No suitable reader");  // Assimp's own text
        writeText(folder + "/corrupt.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\nproperty float y\n"
                  "property float z\nelement face 50\nproperty list uchar int vertex_indices\nend_header\nabc");
        expect("corrupt.ply", "cannot read the mesh (");
        writeText(folder + "/nan.obj", "v 0 0 0\nv nan 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n");
        const std::string nan = errorFrom([&] { importMesh(folder + "/nan.obj"); });
        QVERIFY2(nan.empty() || contains(nan, "non-finite"), nan.c_str());  // Assimp may read "nan" as 0
        writeText(folder + "/nanuv.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "property float s\nproperty float t\nelement face 1\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0 0 0\n1 0 0 inf 0\n1 1 0 1 1\n3 0 1 2\n");
        const std::string nanuv = errorFrom([&] { importMesh(folder + "/nanuv.ply"); });
        QVERIFY2(nanuv.empty() || contains(nanuv, "non-finite"), nanuv.c_str());
        // Several materials without textures, or sharing one, are fine.
        writeText(folder + "/shared.mtl", "newmtl a\nmap_Kd a.png\nnewmtl b\nmap_Kd a.png\nnewmtl c\nKd 1 0 0\n");
        std::string shared = readableObjWithMaterials("shared.mtl");
        writeText(folder + "/shared.obj", shared);
        const ImportedMesh ok = importMesh(folder + "/shared.obj");
        QCOMPARE(ok.mesh.triangleCount(), std::size_t(3));
        QCOMPARE(ok.texturePath, folder + "/a.png");
    }

    void failedExportsWriteNothing() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        const Mesh m = planeMesh();
        const std::string unknown = folder + "/plane.stl";
        std::string message = errorFrom([&] { writeMesh(m, unknown); });
        QVERIFY2(contains(message, "'" + unknown + "'") && contains(message, "unknown mesh format"), message.c_str());
        const std::string noFolder = folder + "/missing/plane.obj";
        message = errorFrom([&] { writeMesh(m, noFolder); });
        QVERIFY2(contains(message, "'" + noFolder + "'") && contains(message, "does not exist"), message.c_str());
        QVERIFY(QDir(dir.path()).mkdir("taken.glb"));  // the target is a folder: the rename fails
        const std::string taken = folder + "/taken.glb";
        message = errorFrom([&] { writeMesh(m, taken); });
        QVERIFY2(contains(message, "'" + taken + "'"), message.c_str());
        const std::string emptyTarget = folder + "/empty.ply";
        message = errorFrom([&] { writeMesh(Mesh{}, emptyTarget); });
        QVERIFY2(contains(message, "'" + emptyTarget + "'") && contains(message, "empty"), message.c_str());
        QCOMPARE(QDir(dir.path()).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot),
                 QStringList{"taken.glb"});
        QVERIFY(QDir(dir.path() + "/taken.glb").isEmpty());
        // An existing file is replaced whole.
        writeText(folder + "/plane.ply", "old");
        writeMesh(m, folder + "/plane.ply");
        QCOMPARE(importMesh(folder + "/plane.ply").mesh.triangleCount(), std::size_t(2));
    }

    void simplification() {
        const Mesh sheet = seamedSheet();
        const std::size_t grid = sheet.triangleCount();
        QCOMPARE(grid, std::size_t(2 * 128 * 128));
        for (double e : {1e-3, 5e-3}) {
            MeshStats stats;
            const Mesh s = simplifyMesh(sheet, e, &stats);
            QCOMPARE(stats.gridTriangles, grid);
            QCOMPARE(stats.triangles, s.triangleCount());
            QVERIFY(stats.warnings.empty());
            QVERIFY2(s.triangleCount() * 4 < grid, qPrintable(QString::number(s.triangleCount())));
            const double d = maxDistanceToReference(s, sheet);
            qInfo("maxError %g: %zu -> %zu triangles (%.1fx), verified distance %g", e, grid, s.triangleCount(),
                  double(grid) / double(s.triangleCount()), d);
            QVERIFY(d <= e);
            QCOMPARE(s.uvs.size(), s.vertexCount());
            QCOMPARE(s.normals.size(), s.vertexCount());
            QCOMPARE(s.tangents.size(), s.vertexCount());
            std::set<std::pair<float, float>> leftSeam, rightSeam;  // seam edges (endpoints' y) per island
            for (std::size_t t = 0; t < s.triangleCount(); ++t) {
                int left = 0;
                for (int c = 0; c < 3; ++c) {
                    const glm::vec2 uv = s.uvs[s.indices[3 * t + c]];
                    QVERIFY(uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f);
                    left += uv.x <= 0.5f ? 1 : 0;
                }
                QVERIFY2(left == 0 || left == 3, "a triangle crosses the uv seam");
                for (int c = 0; c < 3; ++c) {
                    const glm::vec3 p = s.positions[s.indices[3 * t + c]], q = s.positions[s.indices[3 * t + (c + 1) % 3]];
                    if (p.x == 0.0f && q.x == 0.0f)
                        (left ? leftSeam : rightSeam).insert({std::min(p.y, q.y), std::max(p.y, q.y)});
                }
            }
            QVERIFY(!leftSeam.empty());
            QVERIFY2(leftSeam == rightSeam, "the two sides of the seam differ: a crack");
            // The locked outline: every border vertex of the grid is kept (the seam's two ends twice).
            std::size_t outline = 0;
            for (const glm::vec3& p : s.positions)
                outline += (std::abs(p.x) == 1.0f || std::abs(p.y) == 1.0f) ? 1 : 0;
            QCOMPARE(outline, std::size_t(4 * 128 + 2));
        }
        // No error allowed, or next to none: the mesh stays as it is.
        MeshStats stats;
        const Mesh same = simplifyMesh(sheet, 0.0, &stats);
        QCOMPARE(same.indices, sheet.indices);
        QCOMPARE(stats.triangles, grid);
        const Mesh tiny = simplifyMesh(sheet, 1e-8, nullptr);
        QCOMPARE(tiny.triangleCount(), grid);
        QVERIFY(maxDistanceToReference(tiny, sheet) <= 1e-8);
    }

    void distanceToReference() {
        // A brute-force check of the grid search on a small mesh and points off the surface.
        const Mesh plane = planeMesh();
        Mesh points;
        points.positions = {{0.5f, 0.5f, 0.25f}, {2.0f, 0.5f, 0.0f}, {-3.0f, -4.0f, 0.0f}, {0.2f, 0.3f, -0.5f}};
        QCOMPARE(maxDistanceToReference(plane, points), 5.0);
        points.positions.resize(1);
        QVERIFY(std::abs(maxDistanceToReference(plane, points) - 0.25) < 1e-7);
        QVERIFY(std::isinf(maxDistanceToReference(Mesh{}, points)));
    }

private:
    static std::string readableObjWithMaterials(const std::string& mtl) {
        return "mtllib " + mtl +
               "\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
               "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 4/4\nusemtl c\nf 1/1 2/2 4/4\n";
    }
};

QTEST_APPLESS_MAIN(TestMeshIo)
#include "tst_meshio.moc"
