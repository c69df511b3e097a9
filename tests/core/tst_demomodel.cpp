// The procedural demo model (issue 11, core/geometry/DemoModel.hpp): the arched opening is a
// hole of the geometry image, every valid position lies on the cylinder, the grid mesh avoids
// the hole and its normals point outward, away from the cylinder's axis.
#include "core/geometry/DemoModel.hpp"
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/Tangents.hpp"

#include "ErrorMessages.hpp"

#include <QtTest>

#include <glm/geometric.hpp>

#include <cmath>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

class TestDemoModel : public QObject {
    Q_OBJECT

private slots:
    void mapsAndHole() {
        const DemoModel m = makeDemoModel(704, 256);
        QCOMPARE(m.geometry.width, 704);
        QCOMPARE(m.geometry.height, 256);
        QCOMPARE(m.geometry.channels, 4);
        QCOMPARE(m.depth.width, 704);
        QCOMPARE(m.depth.height, 256);
        QCOMPARE(m.depth.channels, 1);
        QCOMPARE(m.color.width, 704);
        QCOMPARE(m.color.height, 256);
        QCOMPARE(m.color.channels, 3);
        const double R = DemoModelShape::radius;
        const double arc = DemoModelShape::arcDegrees * 3.14159265358979323846 / 180.0;
        QVERIFY(std::abs(m.height - R * arc * 256.0 / 704.0) < 1e-12);
        std::size_t holes = 0;
        for (int j = 0; j < 256; ++j)
            for (int i = 0; i < 704; ++i) {
                const float a = m.geometry.at(i, j, 3);
                QVERIFY(a == 0.0f || a == 1.0f);
                if (a == 0.0f) {
                    ++holes;
                    continue;
                }
                const double x = m.geometry.at(i, j, 0), y = m.geometry.at(i, j, 1), z = m.geometry.at(i, j, 2);
                QVERIFY(std::isfinite(x) && std::isfinite(y) && std::isfinite(z));
                QVERIFY2(std::abs(std::hypot(x, z) - R) < 1e-5, qPrintable(QString("pixel %1,%2").arg(i).arg(j)));
                QVERIFY(y >= 0.0 && y <= m.height);
                QVERIFY(std::abs(std::atan2(x, z)) <= arc / 2 + 1e-6);
                const float d = m.depth.at(i, j);
                QVERIFY(d >= 0.0f && d <= 1.0f);
            }
        // The opening: about 2·a·spring + π a²/2 of the wall's area R·arc·height.
        const double a = DemoModelShape::archHalfWidth;
        const double area = 2 * a * DemoModelShape::archSpring + 3.14159265358979323846 * a * a / 2;
        const double expected = area / (R * arc * m.height) * 704.0 * 256.0;
        QVERIFY2(std::abs(double(holes) - expected) < 0.02 * expected, qPrintable(QString("%1 hole pixels, expected %2").arg(holes).arg(expected)));
        // The centre of the floor is open, the top centre and the far sides are wall.
        QCOMPARE(m.geometry.at(352, 255, 3), 0.0f);
        QCOMPARE(m.geometry.at(352, 0, 3), 1.0f);
        QCOMPARE(m.geometry.at(0, 255, 3), 1.0f);
        QCOMPARE(m.geometry.at(703, 255, 3), 1.0f);
        // Deterministic.
        QVERIFY(makeDemoModel(704, 256).depth.pixels == m.depth.pixels);
    }

    void meshFacesOutward() {
        const DemoModel m = makeDemoModel(704, 256);
        const GeometryImage g = geometryFromImage(m.geometry, "demo");
        QVERIFY(g.invalidPixels > 0);
        MeshStats stats;
        Mesh mesh = buildGridMesh(g, 8, &stats);
        QVERIFY(!mesh.empty());
        QCOMPARE(stats.triangles, mesh.triangleCount());
        computeTangentFrames(mesh, g.aspect());
        for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
            const glm::vec3 p = mesh.positions[v];
            const glm::vec3 radial = glm::normalize(glm::vec3(p.x, 0.0f, p.z));
            QVERIFY2(glm::dot(mesh.normals[v], radial) > 0.999f, qPrintable(QString("vertex %1").arg(v)));
            // Every vertex sits on a valid pixel (its texel centre), none inside the opening.
            const int i = int(std::lround(mesh.uvs[v].x * 704.0 - 0.5)), j = int(std::lround((1.0 - mesh.uvs[v].y) * 256.0 - 0.5));
            QVERIFY(i >= 0 && i < 704 && j >= 0 && j < 256);
            QVERIFY(g.isValid(i, j));
            QCOMPARE(m.geometry.at(i, j, 0), p.x);
            QVERIFY(mesh.uvs[v].x >= 0.0f && mesh.uvs[v].x <= 1.0f && mesh.uvs[v].y >= 0.0f && mesh.uvs[v].y <= 1.0f);
        }
        // Triangles face the normals too (counter-clockwise seen from outside).
        for (std::size_t f = 0; f < mesh.triangleCount(); ++f) {
            const glm::vec3 p0 = mesh.positions[mesh.indices[3 * f]], p1 = mesh.positions[mesh.indices[3 * f + 1]],
                            p2 = mesh.positions[mesh.indices[3 * f + 2]];
            const glm::vec3 c = (p0 + p1 + p2) / 3.0f;
            QVERIFY(glm::dot(glm::cross(p1 - p0, p2 - p0), glm::vec3(c.x, 0.0f, c.z)) > 0.0f);
        }
    }

    void badSizes() {
        QVERIFY(contains(errorFrom([] { makeDemoModel(8, 8); }), "demo model size"));
        QVERIFY(contains(errorFrom([] { makeDemoModel(64, 128); }), "demo model size"));
    }
};

QTEST_APPLESS_MAIN(TestDemoModel)
#include "tst_demomodel.moc"
