// relievo-cli bench on the user's own maps (issue 13, point 6): --depth (with --color and the
// depth options) and --project measure those maps instead of the demo wall; bad inputs refused.
#include "CliRun.hpp"

#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"
#include "core/project/Project.hpp"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::testing;

class CliBench : public QObject {
    Q_OBJECT
    QTemporaryDir m_tmp;

    static QJsonObject readJson(const QString& path) {
        QFile f(path);
        if (!f.open(QIODevice::ReadOnly)) return {};
        return QJsonDocument::fromJson(f.readAll()).object();
    }
    // hits within one texel per method name
    static std::map<QString, double> accuracy(const QJsonObject& doc) {
        std::map<QString, double> out;
        for (const QJsonValue& m : doc["methods"].toArray())
            out[m["method"].toString()] = m["hits_within_one_texel"].toDouble();
        return out;
    }

private slots:
    void ownDepthMap() {
        const QString dir = m_tmp.path();
        Image depth(64, 48, 1);
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) depth.at(x, y) = float(0.5 + 0.45 * std::sin(x * 0.4) * std::cos(y * 0.3));
        writeImage((dir + "/wavy.exr").toStdString(), depth, {PixelFormat::Float, {"Y"}});
        const CliRun r = runCli({"bench", "--depth", "wavy.exr", "--size", "96x96", "--frames", "1", "--json", "wavy.json"}, dir);
        checkSuccess(r);
        QVERIFY2(r.out.contains("wavy.exr 64x48"), qPrintable(r.out));
        const QJsonObject doc = readJson(dir + "/wavy.json");
        QCOMPARE(doc["maps"].toString(), QStringLiteral("wavy.exr 64x48"));
        const auto acc = accuracy(doc);
        QCOMPARE(int(acc.size()), int(allMethods.size()));
        // A real answer on these maps: a searching method beats plain parallax.
        QVERIFY2(acc.at("relief") > acc.at("parallax"), qPrintable(QString("%1 vs %2").arg(acc.at("relief")).arg(acc.at("parallax"))));
        // --invert measures another surface (the same map upside down): other hits.
        checkSuccess(runCli({"bench", "--depth", "wavy.exr", "--invert", "--size", "96x96", "--frames", "1", "--json", "inv.json"}, dir));
        QVERIFY(accuracy(readJson(dir + "/inv.json")).at("parallax") != acc.at("parallax"));
    }

    void projectMaps() {
        const QString dir = m_tmp.path();
        Project p;
        p.model.demo = false;
        p.model.depthPath = (dir + "/wavy.exr").toStdString();
        p.render.method = Method::Cone;  // the bench uses its own settings, not the project's
        saveProjectFile(p, (dir + "/p.relievo").toStdString());
        const CliRun r = runCli({"bench", "--project", "p.relievo", "--size", "96x96", "--frames", "1", "--compare"}, dir);
        checkSuccess(r);
        QVERIFY2(r.out.contains("wavy.exr 64x48"), qPrintable(r.out));
    }

    // The rough maps of our making (demo --rough) are what BENCHMARKS.md measures beside the demo wall.
    void roughMapsFromDemo() {
        const QString dir = m_tmp.filePath("rough");
        checkSuccess(runCli({"demo", "--rough", "cracks", "--size", "64", "-o", dir}, m_tmp.path()));
        const ImageInfo info = probeImage((dir + "/rough_cracks_depth.png").toStdString());
        QCOMPARE(info.width, 64);
        QCOMPARE(info.bitsPerChannel, 16);
        const CliRun r = runCli({"bench", "--depth", "rough_cracks_depth.png", "--size", "64x64", "--frames", "1"}, dir);
        checkSuccess(r);
        QVERIFY2(r.out.contains("rough_cracks_depth.png 64x64"), qPrintable(r.out));
        const QString bad = m_tmp.filePath("rough-bad");
        checkRefusal(runCli({"demo", "--rough", "gravel", "-o", bad}, m_tmp.path()), bad, "gravel");
        checkRefusal(runCli({"demo", "--rough", "rock", "--size", "100", "-o", bad}, m_tmp.path()), bad, "multiple of 16");
    }

    void badInputs() {
        const QString dir = m_tmp.filePath("bad");
        QVERIFY(QDir().mkpath(dir));
        checkRefusal(runCli({"bench", "--depth", "missing.png", "--frames", "1"}, dir), dir, "missing.png");
        checkRefusal(runCli({"bench", "--color", "c.png", "--frames", "1"}, dir), dir, "--depth");
        checkRefusal(runCli({"bench", "--project", "none.relievo", "--frames", "1"}, dir), dir, "none.relievo");
    }
};

QTEST_GUILESS_MAIN(CliBench)
#include "tst_cli_bench.moc"
