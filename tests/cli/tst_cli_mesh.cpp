// relievo-cli mesh and demo --model (issue 11): the demo model's five files, the grid mesh
// written and read back (triangle count, uv), adaptive sampling within its bound against the
// full-resolution surface, and bad inputs refused with a message and nothing written.
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/MeshImport.hpp"
#include "core/geometry/Simplify.hpp"
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include "CliRun.hpp"

#include <QtTest>

#include <QDir>
#include <QFileInfo>

#include <limits>
#include <QTemporaryDir>

#include <algorithm>
#include <cmath>
#include <cstdint>

using namespace relievo;
using namespace relievo::testing;

namespace {

// The k = 1 grid over the pixels of the cells that the coarse grid kept (the reference the
// CLI's adaptive check uses; written here independently from the vertices' texel centres).
Mesh coveredReference(const GeometryImage& g, const Mesh& coarse) {
    GeometryImage covered = g;
    std::vector<std::uint8_t> mask(g.valid.size(), 0);
    for (std::size_t f = 0; f < coarse.triangleCount(); ++f) {
        int i0 = g.width, i1 = -1, j0 = g.height, j1 = -1;
        for (int c = 0; c < 3; ++c) {
            const glm::vec2 uv = coarse.uvs[coarse.indices[3 * f + c]];
            const int i = int(std::lround(uv.x * g.width - 0.5)), j = int(std::lround((1.0 - uv.y) * g.height - 0.5));
            i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
        }
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) mask[g.index(i, j)] = 1;
    }
    covered.invalidPixels = 0;
    for (std::size_t p = 0; p < mask.size(); ++p) {
        covered.valid[p] = std::uint8_t(covered.valid[p] && mask[p]);
        covered.invalidPixels += covered.valid[p] ? 0 : 1;
    }
    return buildGridMesh(covered, 1);
}

}  // namespace

class CliMesh : public QObject {
    Q_OBJECT

    QTemporaryDir m_tmp;
    QString m_model;  // the demo model's folder, written once

    QString freshDir(const QString& name) {
        const QString dir = m_tmp.filePath(name);
        if (!QDir().mkpath(dir)) qFatal("cannot create %s", qPrintable(dir));
        return dir;
    }
    std::string geometryPath() const { return (m_model + "/model_geometry.exr").toStdString(); }

private slots:
    void initTestCase() {
        QVERIFY(m_tmp.isValid());
        m_model = m_tmp.filePath("model");
        const CliRun r = runCli({"demo", "--model", m_model}, m_tmp.path());
        checkSuccess(r);
    }

    void demoModelFiles() {
        const QStringList files = QDir(m_model).entryList(QDir::Files | QDir::Hidden);
        QCOMPARE(files, (QStringList{"model.mtl", "model.obj", "model_color.png", "model_depth.png", "model_geometry.exr"}));
        const ImageInfo g = probeImage(geometryPath());
        QCOMPARE(g.channels, 4);
        const ImageInfo d = probeImage((m_model + "/model_depth.png").toStdString());
        const ImageInfo c = probeImage((m_model + "/model_color.png").toStdString());
        QCOMPARE(d.width, g.width);
        QVERIFY(d.height == g.height && c.width == g.width && c.height == g.height);
        QFile mtl(m_model + "/model.mtl");
        QVERIFY(mtl.open(QIODevice::ReadOnly));
        QVERIFY(mtl.readAll().contains("map_Kd model_color.png"));
        // The OBJ is the geometry image's grid at triangle size 8, so it shares the maps' uv.
        const GeometryImage gi = loadGeometryImage(geometryPath());
        QVERIFY(gi.invalidPixels > 0);
        const Mesh grid = buildGridMesh(gi, 8);
        const ImportedMesh obj = importMesh((m_model + "/model.obj").toStdString());
        QCOMPARE(obj.mesh.triangleCount(), grid.triangleCount());
        QCOMPARE(QFileInfo(QString::fromStdString(obj.texturePath)).fileName(), QStringLiteral("model_color.png"));
        QVERIFY(maxDistanceToReference(obj.mesh, grid) < 1e-5 && maxDistanceToReference(grid, obj.mesh) < 1e-5);
        // The plane demo is unchanged.
        const QString plane = freshDir("plane");
        checkSuccess(runCli({"demo", "-o", plane}, plane));
        QCOMPARE(QDir(plane).entryList(QDir::Files), (QStringList{"demo_color.png", "demo_depth.png"}));
    }

    void gridMeshReadsBack() {
        const QString dir = freshDir("grid");
        const CliRun r = runCli({"mesh", "--geometry", QString::fromStdString(geometryPath()), "--triangle-size", "8", "-o", "m.obj"}, dir);
        checkSuccess(r);
        const GeometryImage gi = loadGeometryImage(geometryPath());
        MeshStats stats;
        const Mesh grid = buildGridMesh(gi, 8, &stats);
        QVERIFY2(r.out.contains(QString::number(grid.triangleCount()) + " triangles"), qPrintable(r.out));
        QVERIFY2(r.out.contains(QString::number(stats.holePixels) + " hole pixels"), qPrintable(r.out));
        const ImportedMesh m = importMesh((dir + "/m.obj").toStdString());
        QCOMPARE(m.mesh.triangleCount(), grid.triangleCount());
        for (const glm::vec2& uv : m.mesh.uvs) QVERIFY(uv.x >= 0.0f && uv.x <= 1.0f && uv.y >= 0.0f && uv.y <= 1.0f);
        // .ply and .glb too.
        for (const char* name : {"m.ply", "m.glb"}) {
            checkSuccess(runCli({"mesh", "--geometry", QString::fromStdString(geometryPath()), "--triangle-size", "8", "-o", name}, dir));
            QCOMPARE(importMesh((dir + "/" + name).toStdString()).mesh.triangleCount(), grid.triangleCount());
        }
    }

    void adaptiveWithinBound() {
        const QString dir = freshDir("adaptive");
        const CliRun r = runCli({"mesh", "--geometry", QString::fromStdString(geometryPath()), "--triangle-size", "8", "--adaptive", "0.002",
                              "-o", "a.obj"}, dir);
        checkSuccess(r);
        QVERIFY2(r.out.contains("ratio"), qPrintable(r.out));
        const GeometryImage gi = loadGeometryImage(geometryPath());
        const Mesh grid = buildGridMesh(gi, 8);
        const ImportedMesh a = importMesh((dir + "/a.obj").toStdString());
        QVERIFY2(a.mesh.triangleCount() < grid.triangleCount(), qPrintable(r.out));
        const double d = maxDistanceToReference(a.mesh, coveredReference(gi, grid));
        QVERIFY2(d <= 0.002 + 1e-5, qPrintable(QString("distance %1").arg(d)));
        // An imported mesh is simplified against itself.
        checkSuccess(runCli({"mesh", "--mesh", m_model + "/model.obj", "--adaptive", "0.002", "-o", "b.glb"}, dir));
        const ImportedMesh full = importMesh((m_model + "/model.obj").toStdString());
        const ImportedMesh b = importMesh((dir + "/b.glb").toStdString());
        QVERIFY(b.mesh.triangleCount() < full.mesh.triangleCount());
        QVERIFY(maxDistanceToReference(b.mesh, full.mesh) <= 0.002 + 1e-5);
    }

    void badInputs() {
        const QString dir = freshDir("bad");
        Image gray(32, 32, 3, 0.5f);
        writeImage((dir + "/eight.png").toStdString(), gray, {PixelFormat::UInt8, {}});
        const QStringList keep{"eight.png"};
        const QString geo = QString::fromStdString(geometryPath());
        checkRefusal(runCli({"mesh", "--geometry", "eight.png", "-o", "m.obj"}, dir), dir, "eight.png", keep);
        checkRefusal(runCli({"mesh", "--geometry", geo, "--triangle-size", "0", "-o", "m.obj"}, dir), dir, "--triangle-size", keep);
        checkRefusal(runCli({"mesh", "--geometry", geo, "--triangle-size", "1000", "-o", "m.obj"}, dir), dir, "triangle size", keep);
        checkRefusal(runCli({"mesh", "--mesh", "missing.obj", "-o", "m.obj"}, dir), dir, "missing.obj", keep);
        checkRefusal(runCli({"mesh", "--geometry", geo, "-o", "m.stl"}, dir), dir, "m.stl", keep);
        checkRefusal(runCli({"mesh", "--geometry", geo, "--mesh", m_model + "/model.obj", "-o", "m.obj"}, dir), dir, "--geometry|--mesh", keep);
        checkRefusal(runCli({"mesh", "-o", "m.obj"}, dir), dir, "--geometry", keep);
        checkRefusal(runCli({"mesh", "--geometry", geo, "-o", "nofolder/m.obj"}, dir), dir, "nofolder", keep);
    }

    // Issue 11's bad inputs through `render`: each a message naming the file, nothing written.
    void renderRefusesBadModels() {
        const QString dir = freshDir("bad-render");
        auto write = [&](const QString& name, const QByteArray& text) {
            QFile f(dir + "/" + name);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(text);
        };
        auto floatImage = [&](const QString& name, int channels, float value) {
            writeImage((dir + "/" + name).toStdString(), Image(32, 32, channels, value), {PixelFormat::Float, {}});
        };
        writeImage((dir + "/eight.png").toStdString(), Image(32, 32, 3, 0.5f), {PixelFormat::UInt8, {}});
        floatImage("one.exr", 1, 0.5f);
        floatImage("two.exr", 2, 0.5f);
        floatImage("nan.exr", 3, std::numeric_limits<float>::quiet_NaN());
        floatImage("good.exr", 3, 0.0f);
        {
            Image g(32, 32, 3);  // a valid plane of 32 x 32 positions
            for (int y = 0; y < 32; ++y)
                for (int x = 0; x < 32; ++x) g.at(x, y, 0) = float(x), g.at(x, y, 1) = float(-y);
            writeImage((dir + "/good.exr").toStdString(), g, {PixelFormat::Float, {}});
        }
        writeImage((dir + "/depth16.png").toStdString(), Image(16, 16, 1, 0.5f), {PixelFormat::UInt8, {}});
        writeImage((dir + "/depth32.png").toStdString(), Image(32, 32, 1, 0.5f), {PixelFormat::UInt8, {}});
        write("nouv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
        write("empty.obj", "# nothing\nv 0 0 0\n");
        write("nobuffer.gltf", R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "missing.bin", "byteLength": 96}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
                          {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}}]}],
            "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})");
        write("two.mtl", "newmtl a\nmap_Kd a.png\nnewmtl b\nmap_Kd b.png\n");
        write("twotex.obj", "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                            "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 2/2 4/4 3/3\n");
        const QStringList keep = QDir(dir).entryList(QDir::Files);
        auto render = [&](const QStringList& model, const QString& depth = "depth32.png") {
            return runCli(QStringList{"render"} + model + QStringList{"--depth", depth, "--size", "32x32", "-o", "out.png",
                                                                     "--hits", "hits.exr"},
                          dir);
        };
        checkRefusal(render({"--geometry", "eight.png"}), dir, "eight.png", keep);
        checkRefusal(render({"--geometry", "eight.png"}), dir, "float", keep);
        checkRefusal(render({"--geometry", "one.exr"}), dir, "one.exr", keep);
        checkRefusal(render({"--geometry", "two.exr"}), dir, "two.exr", keep);
        checkRefusal(render({"--geometry", "nan.exr"}), dir, "nan.exr", keep);
        checkRefusal(render({"--geometry", "good.exr"}, "depth16.png"), dir, "good.exr", keep);
        checkRefusal(render({"--geometry", "good.exr"}, "depth16.png"), dir, "16 × 16", keep);
        checkRefusal(render({"--mesh", "nouv.obj"}), dir, "nouv.obj", keep);
        checkRefusal(render({"--mesh", "empty.obj"}), dir, "empty.obj", keep);
        checkRefusal(render({"--mesh", "nobuffer.gltf"}), dir, "nobuffer.gltf", keep);
        checkRefusal(render({"--mesh", "twotex.obj"}), dir, "twotex.obj", keep);
        checkRefusal(render({"--mesh", "twotex.obj"}), dir, "texture", keep);
        checkRefusal(render({"--geometry", "good.exr", "--mesh", "nouv.obj"}), dir, "one of", keep);
        // And the good geometry image renders, with the mesh channels in the hits.
        checkSuccess(render({"--geometry", "good.exr", "--triangle-size", "4"}));
        const ImageInfo hits = probeImage((dir + "/hits.exr").toStdString());
        QCOMPARE(hits.channels, 11);
    }
};

QTEST_GUILESS_MAIN(CliMesh)
#include "tst_cli_mesh.moc"
