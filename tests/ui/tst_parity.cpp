// Parity of the studio and the batch renderer: for every lighting mode (point light, probe with
// a light count, saved light set, demo sky, SH9 of a probe and of a light set alone, background
// on and off) and every display mode, a saved project rendered by `relievo-cli render --project`
// equals the studio's view of the same project, pixel for pixel within llvmpipe's rounding.
// Both go through core/scene's builders; this suite keeps them from drifting apart.
#include "StudioTestMain.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/project/Project.hpp"
#include "core/relief/DemoScene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/MainWindow.hpp"
#include "ui/Viewport.hpp"
#include "ImageDifference.hpp"

#include <QApplication>
#include <QMessageBox>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::ui;

namespace {

// A small HDR probe with a warm bright patch, a blue sky gradient and a dark ground: every
// lighting path sees colour and direction in it.
Image makeTestProbe(int width, int height) {
    Image p(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double v = (y + 0.5) / height;  // 0 = zenith
            const bool sun = std::abs(x - width * 0.3) < width * 0.05 + 0.5 && std::abs(y - height * 0.25) < height * 0.08 + 0.5;
            const double sky = v < 0.5 ? 1.0 - v : 0.1;
            p.at(x, y, 0) = float(sun ? 40.0 : 0.3 * sky);
            p.at(x, y, 1) = float(sun ? 30.0 : 0.45 * sky);
            p.at(x, y, 2) = float(sun ? 20.0 : 0.9 * sky);
        }
    return p;
}

}  // namespace

class Parity : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> w;
    QTemporaryDir tmp;
    QString depthPath, colorPath, probePath, tinyProbePath, lightSetPath;

    void waitIdle() { QTRY_VERIFY_WITH_TIMEOUT(w->modelReady() && !w->jobs()->busy(), 120000); }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
        const DemoScene demo = makeDemoScene(128);
        Image srgb = demo.color;
        for (float& v : srgb.pixels) v = linearToSrgb(v);
        depthPath = tmp.filePath("depth.png");
        colorPath = tmp.filePath("color.png");
        writeImage(depthPath.toStdString(), demo.depth, {PixelFormat::UInt16, {}});
        writeImage(colorPath.toStdString(), srgb, {PixelFormat::UInt8, {}});
        const Image probe = makeTestProbe(128, 64);
        probePath = tmp.filePath("probe.exr");
        writeImage(probePath.toStdString(), probe, {PixelFormat::Float, {}});
        // 8 x 4 = 32 pixels: a request for 128 lights must be clamped the same way everywhere.
        tinyProbePath = tmp.filePath("tiny.exr");
        writeImage(tinyProbePath.toStdString(), makeTestProbe(8, 4), {PixelFormat::Float, {}});
        lightSetPath = tmp.filePath("lights.json");
        saveLightSetJson(medianCut(probe, 12).lights, lightSetPath.toStdString());

        w = std::make_unique<MainWindow>();
        w->setProperty("quietErrors", true);
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        w->resize(900, 600);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        waitIdle();
    }
    void cleanupTestCase() { w.reset(); }

    void studioEqualsBatch_data() {
        QTest::addColumn<QString>("lighting");
        QTest::addColumn<int>("display");
        const char* cases[] = {"point",           "point+sky-background", "probe-lights",      "probe-lights+background",
                               "tiny-probe-128",  "light-set",            "demo-sky",          "sh9-probe",
                               "sh9-light-set-only", "sh9-sky+background"};
        const char* displays[] = {"shaded", "albedo", "normals", "depth", "hit-steps"};
        for (const char* c : cases)
            for (int d = 0; d < 5; ++d) QTest::newRow(qPrintable(QString("%1/%2").arg(c, displays[d]))) << QString(c) << d;
    }

    void studioEqualsBatch() {
        QFETCH(QString, lighting);
        QFETCH(int, display);
        Project p;
        p.model.demo = false;
        p.model.depthPath = depthPath.toStdString();
        p.model.colorPath = colorPath.toStdString();
        p.render.method = Method::Relief;
        p.render.camera = {35.0, 50.0, 1.9, 45.0, 0.0, 0.0};
        p.render.display = DisplayMode(display);
        p.render.exposure = -0.5f;
        p.probe.lightCount = 24;
        if (lighting == "point") {
            p.render.lighting = LightingMode::PointLight;
        } else if (lighting == "point+sky-background") {
            p.render.lighting = LightingMode::PointLight;
            p.probe.demoSky = true;
            p.render.environmentBackground = true;
        } else if (lighting == "probe-lights") {
            p.render.lighting = LightingMode::LightSet;
            p.probe.probePath = probePath.toStdString();
        } else if (lighting == "probe-lights+background") {
            p.render.lighting = LightingMode::LightSet;
            p.probe.probePath = probePath.toStdString();
            p.render.environmentBackground = true;
            p.render.probeOnFloor = false;
            p.render.probeRotation = 30.0;
        } else if (lighting == "tiny-probe-128") {
            p.render.lighting = LightingMode::LightSet;
            p.probe.probePath = tinyProbePath.toStdString();
            p.probe.lightCount = 128;
        } else if (lighting == "light-set") {
            p.render.lighting = LightingMode::LightSet;
            p.probe.lightSetPath = lightSetPath.toStdString();
        } else if (lighting == "demo-sky") {
            p.render.lighting = LightingMode::LightSet;
            p.probe.demoSky = true;
            p.probe.sunAzimuth = 70.0, p.probe.sunElevation = 40.0;
        } else if (lighting == "sh9-probe") {
            p.render.lighting = LightingMode::SH9;
            p.probe.probePath = probePath.toStdString();
        } else if (lighting == "sh9-light-set-only") {
            p.render.lighting = LightingMode::SH9;
            p.probe.lightSetPath = lightSetPath.toStdString();
        } else if (lighting == "sh9-sky+background") {
            p.render.lighting = LightingMode::SH9;
            p.probe.demoSky = true;
            p.render.environmentBackground = true;
        } else {
            QFAIL("unknown case");
        }
        const QString file = tmp.filePath("parity.relievo");
        saveProjectFile(p, file.toStdString());
        QVERIFY(w->openProject(file));
        waitIdle();
        const QImage view = w->viewport()->grabRefined();
        QVERIFY(!view.isNull());

        const QString out = tmp.filePath("parity.png");
        QFile::remove(out);
        QProcess cli;
        cli.start(qEnvironmentVariable("RELIEVO_PARITY_CLI", RELIEVO_CLI), {"render", "--project", file, "--size", QString("%1x%2").arg(view.width()).arg(view.height()),
                                "-o", out});
        QVERIFY(cli.waitForFinished(120000));
        QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
        const QImage batch(out);
        QVERIFY(!batch.isNull());
        QCOMPARE(batch.size(), view.size());
        // llvmpipe runs the same shaders on the same data; differences come only from the
        // different framebuffers (Qt's FBO and OSMesa's) rounding the last bit.
        const test::ImageDifference d = test::imageDifference(batch, view, 3);
        if (d.share >= 0.001) {
            view.save(tmp.filePath("view-failed.png"));
            qWarning("studio view kept in %s", qPrintable(tmp.filePath("view-failed.png")));
            tmp.setAutoRemove(false);
        }
        QVERIFY2(d.share < 0.001, qPrintable(QString("%1% of pixels differ by more than 3/255 (worst %2)")
                                                 .arg(100.0 * d.share, 0, 'f', 3)
                                                 .arg(d.worst)));
    }
};

int main(int argc, char** argv) { return relievo::testing::studioTestMain<Parity>(argc, argv, "relievo-parity"); }

#include "tst_parity.moc"
