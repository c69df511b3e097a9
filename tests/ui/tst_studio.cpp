// The studio end to end under a real X server (xvfb-run, xcb, llvmpipe GL 4.5 core).
#include "core/relief/DemoScene.hpp"
#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"
#include "core/image/ColorMap.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/image/DepthMap.hpp"
#include "ui/Autosave.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/MainWindow.hpp"
#include "ui/Scheduler.hpp"
#include "ui/Viewport.hpp"
#include "ImageDifference.hpp"

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QLabel>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QSurfaceFormat>
#include <QSysInfo>
#include <QTemporaryDir>
#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::ui;

namespace {

// Share of pixels that differ by more than `tolerance` (0..255) in any channel.
double differing(const QImage& a, const QImage& b, int tolerance = 2) {
    return relievo::test::imageDifference(a, b, tolerance).share;
}

using relievo::test::differingOverModel;
using relievo::test::meanOverModel;

}  // namespace

class Studio : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> w;
    QTemporaryDir tmp;

    QImage frame() { return w->viewport()->grabRefined(); }
    // A folder of this test function's own, so no test reads what another wrote.
    QString here(const QString& name) {
        const QString dir = tmp.filePath(QString::fromLatin1(QTest::currentTestFunction()));
        QDir().mkpath(dir);
        return dir + "/" + name;
    }
    template <class T> T* inDock(const char* dock) { return w->findChild<QDockWidget*>(dock)->widget()->findChild<T*>(); }
    QComboBox* comboInAlgorithm(int index) {
        return w->findChild<QDockWidget*>("algorithmDock")->widget()->findChildren<QComboBox*>().at(index);
    }
    void waitIdle() {
        QTRY_VERIFY_WITH_TIMEOUT(w->modelReady() && !w->jobs()->busy(), 60000);
    }
    void writeDemoFiles(const QString& dir) {
        QDir().mkpath(dir);
        const DemoScene demo = makeDemoScene(128);
        Image srgb = demo.color;
        for (float& v : srgb.pixels) v = linearToSrgb(v);
        writeImage((dir + "/depth.png").toStdString(), demo.depth, {PixelFormat::UInt16, {}});
        writeImage((dir + "/color.png").toStdString(), srgb, {PixelFormat::UInt8, {}});
    }
    void openFiles(const QString& dir) {
        w->requestModel("open files", [dir](Project& p) {
            p.model.demo = false;
            p.model.depthPath = (dir + "/depth.png").toStdString();
            p.model.colorPath = (dir + "/color.png").toStdString();
        });
        QTRY_VERIFY_WITH_TIMEOUT(!w->document()->project().model.demo, 30000);
        waitIdle();
    }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->setProperty("quietErrors", true);
        w->resize(1100, 700);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        waitIdle();
        QVERIFY2(!w->viewport()->glRenderer().isEmpty(), "the viewport has a GL 4.5 context");
    }
    // Every test function starts from the same state, whatever ran before it (or failed half-way):
    // the demo project, default layout, camera mode, the window shown, nothing running.
    void init() {
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        w->newProject();
        w->resetLayout();
        w->viewport()->setLightMode(false);
        if (!w->isVisible()) {
            w->show();
            QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        }
        waitIdle();
    }
    // After every test function, also one that failed half-way: no job it started may run on
    // into the next one, and no dialog hook may keep captures of its locals.
    void cleanup() {
        if (!w) return;
        w->jobs()->cancelAll();
        QTRY_VERIFY_WITH_TIMEOUT(!w->jobs()->busy(), 60000);
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
    }
    void cleanupTestCase() {
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        w.reset();
    }

    // Every method, through the Algorithm panel's combo box, shows something different from
    // plain texture mapping; every display mode shows what it says.
    void methodsAndDisplayModesChangeThePicture() {
        QComboBox* method = comboInAlgorithm(0);
        QCOMPARE(method->count(), int(allMethods.size()));
        method->setCurrentIndex(method->findText("texture"));
        const QImage texture = frame();
        std::map<QString, QImage> shots;
        for (int i = 0; i < method->count(); ++i) {
            method->setCurrentIndex(i);
            QCOMPARE(methodName(w->document()->project().render.method).data(), method->itemText(i).toStdString());
            shots[method->itemText(i)] = frame();
        }
        for (const auto& [name, img] : shots) {
            if (name == "texture") continue;
            QVERIFY2(differing(img, texture) > 0.05, qPrintable(name + " looks like texture mapping"));
        }
        QVERIFY(differing(shots["relief"], shots["binary"]) > 0.005);
        QVERIFY(differing(shots["parallax"], shots["relief"]) > 0.01);

        method->setCurrentIndex(method->findText("relief"));
        QComboBox* display = comboInAlgorithm(1);
        auto show = [&](const char* label) {
            display->setCurrentIndex(display->findText(label, Qt::MatchStartsWith));
            return frame();
        };
        const QImage shaded = show("Shaded");
        const QImage normals = show("Normals");
        const auto n = meanOverModel(normals);
        QVERIFY2(n[2] > n[0] + 40 && n[2] > n[1] + 40, "normals point mostly out of the surface: blue");
        const QImage depth = show("Depth");
        const QImage d = depth.convertToFormat(QImage::Format_RGB32);
        const QRgb background = d.pixel(2, 2);
        for (int j = 0; j < d.height(); j += 7)
            for (int i = 0; i < d.width(); i += 7) {
                const QRgb c = d.pixel(i, j);
                if (c == background) continue;
                QVERIFY(std::abs(qRed(c) - qGreen(c)) <= 1 && std::abs(qGreen(c) - qBlue(c)) <= 1);
            }
        const QImage albedo = show("Albedo");
        const auto a = meanOverModel(albedo);
        QVERIFY2(a[0] > a[2] + 30, "the demo bricks are red");
        QVERIFY(differingOverModel(albedo, shaded) > 0.2);
        const QImage heat10 = show("Hit steps");
        w->document()->edit("more steps", [](Project& p) { p.render.steps.linear = 40; });
        const QImage heat40 = show("Hit steps");
        QVERIFY2(meanOverModel(heat40)[0] > meanOverModel(heat10)[0] + 20, "more linear steps: a hotter heat map");
        w->document()->undoStack()->undo();
        show("Shaded");
        QCOMPARE(differing(frame(), shaded), 0.0);
    }

    void stepCountChangeAndUndo() {
        auto* linear = w->findChild<QDockWidget*>("stepsDock")->widget()->findChildren<QSpinBox*>().at(0);
        Document* doc = w->document();
        const bool wasModified = doc->isModified();
        QCOMPARE(linear->value(), 10);
        linear->setValue(25);
        QCOMPARE(doc->project().render.steps.linear, 25);
        QVERIFY(doc->isModified());
        QVERIFY(w->isWindowModified());
        doc->undoStack()->undo();
        QCOMPARE(doc->project().render.steps.linear, 10);
        QCOMPARE(linear->value(), 10);
        QCOMPARE(doc->isModified(), wasModified);
        doc->undoStack()->redo();
        QCOMPARE(linear->value(), 25);
        doc->undoStack()->undo();
    }

    // Save, reopen: the same document; the headless render of the saved project is the
    // viewport's picture.
    void saveReopenAndRenderHeadless() {
        const QString dir = here("proj");
        writeDemoFiles(dir + "/images");
        openFiles(dir + "/images");
        Document* doc = w->document();
        doc->edit("settings", [](Project& p) {
            p.render.method = Method::Interval;
            p.render.steps = {14, 6, 3, 5};
            p.render.camera = {40.0, 50.0, 1.7, 40.0, 0.05, -0.02};
            p.render.light = {100.0, 35.0, true, 2.5, {1.0f, 0.9f, 0.8f}};
            p.render.material = {0.15f, 0.2f, 20.0f};
            p.render.exposure = 0.5f;
            p.render.depthScale = 0.06;
            p.render.display = DisplayMode::Shaded;
            p.model.invert = false;
            p.splitView = false;
            p.splitMethod = Method::Relief;
        });
        waitIdle();
        const QString file = dir + "/scene.relievo";
        QVERIFY(w->saveProjectAs(file));
        QVERIFY(!doc->isModified());
        const Project saved = doc->project();
        const QImage viewport = frame();

        w->newProject();
        waitIdle();
        QVERIFY(!(doc->project() == saved));
        QVERIFY(w->openProject(file));
        QVERIFY2(doc->project() == saved, "the reopened document equals the saved one, field by field");
        QVERIFY(!doc->isModified());
        waitIdle();
        QCOMPARE(differing(frame(), viewport), 0.0);

        const QString out = here("headless.png");
        QProcess cli;
        cli.start(RELIEVO_CLI, {"render", "--project", file, "--size",
                                QString("%1x%2").arg(viewport.width()).arg(viewport.height()), "-o", out});
        QVERIFY(cli.waitForFinished(60000));
        QCOMPARE(cli.exitCode(), 0);
        QImage headless(out);
        QVERIFY(!headless.isNull());
        const double off = differing(headless, viewport, 3);
        qInfo("headless vs viewport: %.4f%% of pixels differ by more than 3/255", 100 * off);
        QVERIFY(off < 0.001);
    }

    // The project stores paths relative to itself: moving the folder keeps it working; an image
    // that moved on its own is asked for.
    void movedProjectFolderAndMovedImage() {
        const QString from = here("proj"), to = here("moved");
        writeDemoFiles(from + "/images");
        openFiles(from + "/images");
        QVERIFY(w->saveProjectAs(from + "/scene.relievo"));
        w->newProject();
        waitIdle();
        QVERIFY(QDir().rename(from, to));
        bool asked = false;
        w->askForMovedFile = [&](const QString&, const QString&) {
            asked = true;
            return QString();
        };
        QVERIFY(w->openProject(to + "/scene.relievo"));
        QVERIFY(!asked);
        QVERIFY(QString::fromStdString(w->document()->project().model.depthPath).startsWith(QDir(to).canonicalPath()) ||
                QString::fromStdString(w->document()->project().model.depthPath).startsWith(to));
        waitIdle();

        QVERIFY(QFile::rename(to + "/images/color.png", here("color-elsewhere.png")));
        QString askedFor;
        w->askForMovedFile = [&](const QString& role, const QString& missing) {
            askedFor = role + ":" + QFileInfo(missing).fileName();
            return here("color-elsewhere.png");
        };
        QVERIFY(w->openProject(to + "/scene.relievo"));
        QCOMPARE(askedFor, QString("color:color.png"));
        QCOMPARE(QString::fromStdString(w->document()->project().model.colorPath), QFileInfo(here("color-elsewhere.png")).absoluteFilePath());
        QVERIFY2(w->document()->isModified(), "relocating an image is a change to save");
        waitIdle();
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };  // no dangling captures
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
    }

    // A large load: progress only grows, and cancelling leaves the previous model and document
    // as they were. (That the GUI thread keeps answering is tst_scheduler's watchdog test.)
    void jobProgressCancelAndResponsiveness() {
        const int n = 2048;
        Image big(n, n, 1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) big.at(x, y) = float(0.5 + 0.5 * std::sin(x * 0.05) * std::cos(y * 0.07));
        const QString bigPath = here("big.exr");
        writeImage(bigPath.toStdString(), big);

        // The load's own reports (the normals job that follows reports from 0 again).
        int loadId = 0;
        std::vector<double> progress;
        // The context object ends these connections whenever the test returns, even early.
        QObject scope;
        connect(w->jobs(), &JobManager::jobStarted, &scope, [&](int id) {
            if (!loadId) loadId = id;
        });
        connect(w->jobs(), &JobManager::jobProgress, &scope, [&](int id, double f) {
            if (id == loadId) progress.push_back(f);
        });
        bool finished = false, succeeded = false;
        connect(w->jobs(), &JobManager::jobFinished, &scope, [&](int, const QString&, bool ok) {
            finished = true;
            succeeded = ok;
        });
        w->requestModel("open big", [&](Project& p) {
            p.model = ModelInputs{};
            p.model.demo = false;
            p.model.depthPath = bigPath.toStdString();
        });
        QTRY_VERIFY_WITH_TIMEOUT(finished, 60000);
        QVERIFY(succeeded);
        qInfo("load of %dx%d: %zu progress reports", n, n, progress.size());
        QVERIFY(progress.size() >= 2);
        for (std::size_t i = 1; i < progress.size(); ++i) QVERIFY(progress[i] >= progress[i - 1]);
        waitIdle();
        QCOMPARE(w->document()->project().model.depthPath, bigPath.toStdString());

        // Cancel: start loading another model and stop it at its first progress report.
        const Project before = w->document()->project();
        const QImage shownBefore = frame();
        finished = false;
        progress.clear();
        loadId = 0;  // the next job started is the request
        w->requestModel("invert big", [](Project& p) { p.model.invert = true; });
        QTRY_VERIFY_WITH_TIMEOUT(!progress.empty() || finished, 30000);
        const auto& jobs = w->jobs()->jobs();
        QVERIFY(!jobs.empty());
        w->jobs()->cancel(jobs.begin()->first);
        QTRY_VERIFY_WITH_TIMEOUT(finished, 30000);
        QVERIFY(!succeeded);
        QVERIFY2(w->document()->project() == before, "a cancelled load changes nothing");
        QVERIFY(w->modelReady());
        QCOMPARE(differing(frame(), shownBefore), 0.0);
    }

    // Choosing a cone method starts the cone-map job and shows interval mapping meanwhile, then
    // switches; the project refers to the cache entry; an exported cone map can be loaded.
    void coneMethodsComputeTheirMapInTheBackground() {
        waitIdle();
        Document* doc = w->document();
        doc->edit("demo", [](Project& p) { p.model = ModelInputs{}; });
        waitIdle();
        doc->edit("interval", [](Project& p) { p.render.method = Method::Interval; p.splitView = false; });
        const QImage interval = frame();
        comboInAlgorithm(0)->setCurrentIndex(comboInAlgorithm(0)->findText("cone"));
        QCOMPARE(doc->project().render.method, Method::Cone);
        bool coneJob = false;
        for (const auto& [id, job] : w->jobs()->jobs()) coneJob |= job.name.contains("Cone map");
        QVERIFY2(coneJob || w->viewport()->hasConeMap(ConeKind::Relaxed), "a cone-map job runs (or the cache answered)");
        if (coneJob) {
            const QImage meanwhile = frame();
            QVERIFY(w->viewport()->showingSubstitute());
            QCOMPARE(differing(meanwhile, interval), 0.0);
        }
        waitIdle();
        QVERIFY(w->viewport()->hasConeMap(ConeKind::Relaxed));
        QVERIFY(!doc->project().relaxedConeKey.empty());
        const QImage cone = frame();
        QVERIFY(!w->viewport()->showingSubstitute());
        QVERIFY(differing(cone, interval, 2) > 0.0001);  // a different method now...
        QVERIFY(differing(cone, interval, 40) < 0.02);   // ...of the same surface

        // An exported cone map of the model's depth is used directly, without a job.
        const QString dir = here("cone-files");
        writeDemoFiles(dir);
        openFiles(dir);
        const Image depth = loadDepthMap((dir + "/depth.png").toStdString()).depth;
        ConeMapFile f;
        f.depth = depth;
        f.normals = computeNormals(depth, 0.075, false);
        ConeMapOptions conservative;
        conservative.kind = ConeKind::Conservative;
        f.cone = computeConeMap(depth, conservative);
        f.kind = ConeKind::Conservative;
        f.sourceHash = hashDepth(depth);
        writeConeMapFile((dir + "/cone.exr").toStdString(), f);
        w->requestModel("cone file", [&](Project& p) { p.model.conePath = (dir + "/cone.exr").toStdString(); });
        waitIdle();
        QCOMPARE(doc->project().model.conePath, (dir + "/cone.exr").toStdString());
        QVERIFY(w->viewport()->hasConeMap(ConeKind::Conservative));

        // A cone map of another depth map is refused; the model stays as it was.
        Image other = depth;
        other.at(3, 3) = 1.0f - other.at(3, 3);
        f.sourceHash = hashDepth(other);
        writeConeMapFile((dir + "/other.exr").toStdString(), f);
        const Project before = doc->project();
        w->requestModel("wrong cone file", [&](Project& p) { p.model.conePath = (dir + "/other.exr").toStdString(); });
        waitIdle();
        QVERIFY(w->statusBar()->currentMessage().contains("another depth map"));
        QVERIFY(doc->project() == before);
        doc->edit("relief", [](Project& p) { p.render.method = Method::Relief; });
        waitIdle();
    }

    // The Probe panel's demo sky lights the model through a median-cut job; the project keeps the
    // probe inputs, and its headless render equals the view.
    void demoSkyLightsTheModelAndIsSaved() {
        waitIdle();
        Document* doc = w->document();
        doc->edit("demo", [](Project& p) {
            p.model = ModelInputs{};
            p.render.method = Method::Relief;
            p.splitView = false;
        });
        waitIdle();
        const QImage pointLit = frame();
        auto* probePanel = w->findChild<QDockWidget*>("probeDock")->widget();
        QCheckBox* sky = nullptr;
        for (QCheckBox* c : probePanel->findChildren<QCheckBox*>())
            if (c->text().startsWith("Demo sky")) sky = c;
        QVERIFY(sky);
        sky->setChecked(true);
        QCOMPARE(doc->project().render.lighting, LightingMode::LightSet);
        doc->edit("fewer lights", [](Project& p) {
            p.probe.lightCount = 16;
            p.render.exposure = -1.0f;
        });
        waitIdle();
        QVERIFY(w->viewport()->hasEnvironment());
        const QImage skyLit = frame();
        QVERIFY(differingOverModel(skyLit, pointLit) > 0.2);
        const QString file = here("sky.relievo");
        QVERIFY(w->saveProjectAs(file));
        const Project saved = doc->project();
        QVERIFY(w->openProject(file));
        QVERIFY(doc->project() == saved);
        waitIdle();
        const QImage reopened = frame();
        QCOMPARE(differing(reopened, skyLit), 0.0);
        const QString out = here("sky-headless.png");
        QProcess cli;
        cli.start(RELIEVO_CLI, {"render", "--project", file, "--size", QString("%1x%2").arg(reopened.width()).arg(reopened.height()), "-o", out});
        QVERIFY(cli.waitForFinished(120000));
        QCOMPARE(cli.exitCode(), 0);
        const double off = differing(QImage(out), reopened, 3);
        qInfo("sky-lit headless vs viewport: %.4f%% of pixels differ by more than 3/255", 100 * off);
        QVERIFY(off < 0.001);
        doc->edit("point light again", [](Project& p) {
            p.render.lighting = LightingMode::PointLight;
            p.probe = ProbeInputs{};
            p.render.exposure = 0.0f;
        });
        waitIdle();
    }

    void damagedProjectFilesAreRefused_data() {
        QTest::addColumn<QByteArray>("content");
        QTest::addColumn<QString>("expected");
        QTest::addRow("truncated JSON") << QByteArray("{\"format\": 1, \"camera\": {\"azimuth\": 3") << "damaged or truncated";
        QTest::addRow("wrong type") << QByteArray("{\"format\": 1, \"steps\": {\"linear\": \"ten\"}}") << "'steps.linear' must be a number";
        QTest::addRow("newer format") << QByteArray("{\"format\": 99}") << "newer Relievo";
        QTest::addRow("not JSON") << QByteArray("\x89PNG\r\n\x1a\n....") << "not a valid project";
        QTest::addRow("missing image") << QByteArray("{\"format\": 1, \"model\": {\"demo\": false, \"depth\": {\"relative\": \"nowhere.png\", \"absolute\": \"/nonexistent/nowhere.png\"}}}")
                                       << "was not found";
    }
    void damagedProjectFilesAreRefused() {
        QFETCH(QByteArray, content);
        QFETCH(QString, expected);
        const QString path = here("damaged.relievo");
        {
            QFile f(path);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(content);
        }
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        const Project before = w->document()->project();
        QVERIFY(!w->openProject(path));
        QVERIFY2(w->statusBar()->currentMessage().contains(expected), qPrintable(w->statusBar()->currentMessage()));
        QVERIFY(w->statusBar()->currentMessage().contains("damaged.relievo"));
        QVERIFY(w->document()->project() == before);
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        QCOMPARE(f.readAll(), content);  // never overwritten
    }

    void lightModeMovesTheLight() {
        Viewport* vp = w->viewport();
        Document* doc = w->document();
        vp->setFocus();
        QTest::keyClick(vp, Qt::Key_L);
        QVERIFY(vp->lightMode());
        QVERIFY(w->statusBar()->findChildren<QLabel*>().size() > 0);
        bool labelSays = false;
        for (QLabel* l : w->statusBar()->findChildren<QLabel*>()) labelSays |= l->text().contains("Light mode");
        QVERIFY(labelSays);
        const double az = doc->project().render.light.azimuth;
        const double camAz = doc->project().render.camera.azimuth;
        const int undoBefore = doc->undoStack()->count();
        const QPoint c = vp->rect().center();
        QTest::mousePress(vp, Qt::LeftButton, {}, c);
        for (int i = 1; i <= 5; ++i) {
            QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(10 * i, 0)), vp->mapToGlobal(QPointF(c + QPoint(10 * i, 0))),
                             Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(vp, &move);
        }
        QTest::mouseRelease(vp, Qt::LeftButton, {}, c + QPoint(50, 0));
        QVERIFY(std::fabs(doc->project().render.light.azimuth - (az - 25.0)) < 1e-9);
        QCOMPARE(doc->project().render.camera.azimuth, camAz);
        QCOMPARE(doc->undoStack()->count(), undoBefore + 1);  // one drag, one undo step
        QTest::keyClick(vp, Qt::Key_L);
        QVERIFY(!vp->lightMode());
        doc->undoStack()->undo();
        QVERIFY(std::fabs(doc->project().render.light.azimuth - az) < 1e-9);
    }

    // A camera drag repaints the view and touches nothing else: no job, no panel refresh (the
    // light colour button's style sheet, which re-polishes it, is not set again).
    void cameraDragTouchesOnlyTheView() {
        auto* probePanel = w->findChild<QDockWidget*>("probeDock")->widget();
        QPushButton* colour = nullptr;
        for (QPushButton* b : probePanel->findChildren<QPushButton*>())
            if (!b->styleSheet().isEmpty()) colour = b;
        QVERIFY(colour);
        struct StyleCounter : QObject {
            int changes = 0;
            bool eventFilter(QObject*, QEvent* e) override {
                if (e->type() == QEvent::StyleChange) ++changes;
                return false;
            }
        } counter;
        colour->installEventFilter(&counter);
        w->scheduler()->clearStartedJobs();
        int frames = 0;
        QObject scope;
        connect(w->viewport(), &Viewport::frameRendered, &scope, [&] { ++frames; });
        Viewport* vp = w->viewport();
        const QPoint c = vp->rect().center();
        QTest::mousePress(vp, Qt::LeftButton, {}, c);
        for (int i = 1; i <= 5; ++i) {
            QMouseEvent move(QEvent::MouseMove, QPointF(c + QPoint(8 * i, 4 * i)), vp->mapToGlobal(QPointF(c + QPoint(8 * i, 4 * i))),
                             Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(vp, &move);
            QTRY_VERIFY(frames >= i);  // each move repaints
        }
        QTest::mouseRelease(vp, Qt::LeftButton, {}, c + QPoint(40, 20));
        QCOMPARE(counter.changes, 0);
        QVERIFY(w->scheduler()->startedJobs().empty());
        QVERIFY(w->modelReady());
        // A change of the light colour does restyle it.
        w->document()->edit("colour", [](Project& p) { p.render.light.color = {0.5f, 0.7f, 1.0f}; });
        QVERIFY(counter.changes > 0);
        colour->removeEventFilter(&counter);
    }

    void dockLayoutIsRestored() {
        auto* steps = w->findChild<QDockWidget*>("stepsDock");
        auto* jobs = w->findChild<QDockWidget*>("jobsDock");
        QCOMPARE(w->dockWidgetArea(steps), Qt::RightDockWidgetArea);
        w->addDockWidget(Qt::LeftDockWidgetArea, steps);
        jobs->setFloating(true);
        QCOMPARE(w->dockWidgetArea(steps), Qt::LeftDockWidgetArea);
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        QVERIFY(w->close());  // saves the layout for the next start

        MainWindow second;
        second.setProperty("quietErrors", true);
        second.show();
        QVERIFY(QTest::qWaitForWindowExposed(&second));
        QCOMPARE(second.dockWidgetArea(second.findChild<QDockWidget*>("stepsDock")), Qt::LeftDockWidgetArea);
        QVERIFY(second.findChild<QDockWidget*>("jobsDock")->isFloating());
        second.resetLayout();
        QCOMPARE(second.dockWidgetArea(second.findChild<QDockWidget*>("stepsDock")), Qt::RightDockWidgetArea);
        QVERIFY(!second.findChild<QDockWidget*>("jobsDock")->isFloating());
        QTRY_VERIFY_WITH_TIMEOUT(second.modelReady() && !second.jobs()->busy(), 60000);
        w->show();
    }

    // After a crash the next start offers the work back: Discard deletes it for good, Restore
    // brings it back as unsaved work of the document it was a copy of.
    void recoveryIsOfferedAfterACrash() {
        const QString dir = here("recovery");
        // What a killed session leaves: its copy, and its lock naming a process that is gone.
        auto leaveOrphan = [&](float exposure, const QString& documentPath) {
            Document d;
            Autosave a(&d, dir);
            if (!a.start()) return QString();
            d.reset(Project{}, documentPath);
            d.edit("work", [&](Project& p) { p.render.exposure = exposure; });
            a.saveNow();
            const QString copy = a.recoveryFile(), lock = QString(copy).replace(".relievo", ".lock"),
                          document = QString(copy).replace(".relievo", ".document");
            QFile::copy(copy, copy + ".keep");
            QFile::copy(document, document + ".keep");
            a.stop();  // removes them: put them back
            QFile::rename(copy + ".keep", copy);
            QFile::rename(document + ".keep", document);
            QFile f(lock);
            if (!f.open(QIODevice::WriteOnly)) return QString();
            f.write("2147483646\nrelievo\n" + QSysInfo::machineHostName().toUtf8() + "\n");
            return copy;
        };
        const QString unwanted = leaveOrphan(1.5f, QString());
        QVERIFY(!unwanted.isEmpty());
        w->setRecoveryDirectory(dir);
        QStringList questions;
        w->askRestore = [&](const QString& q) {
            questions << q;
            return false;
        };
        QVERIFY(!w->offerRecovery());
        QCOMPARE(questions.size(), 1);
        QVERIFY2(questions[0].contains("untitled"), qPrintable(questions[0]));
        QVERIFY2(!QFile::exists(unwanted), "discarded work is deleted");
        QVERIFY(!w->document()->isModified());
        QVERIFY(!w->offerRecovery());
        QCOMPARE(questions.size(), 1);  // nothing left to ask about

        const QString project = here("wall.relievo");
        const QString kept = leaveOrphan(2.5f, project);
        QVERIFY(!kept.isEmpty());
        w->askRestore = [&](const QString& q) {
            questions << q;
            return true;
        };
        QVERIFY(w->offerRecovery());
        QCOMPARE(questions.size(), 2);
        QVERIFY2(questions[1].contains("wall.relievo"), qPrintable(questions[1]));
        QCOMPARE(w->document()->project().render.exposure, 2.5f);
        QCOMPARE(w->document()->filePath(), project);
        QVERIFY(w->document()->isModified());
        QVERIFY(w->isWindowModified());
        QVERIFY2(QFile::exists(kept), "this window does not autosave: the copy stays until a session that does takes it");
        w->askRestore = [](const QString&) { return false; };
        QVERIFY(!w->offerRecovery());  // discards it
        QVERIFY(!QFile::exists(kept));
        w->setRecoveryDirectory(Autosave::defaultDirectory());
    }

    void unsavedChangesAskBeforeClosing() {
        w->document()->edit("change", [](Project& p) { p.render.exposure = 1.25f; });
        QVERIFY(w->isWindowModified());
        int asked = 0;
        w->askSaveDiscardCancel = [&](const QString&) {
            ++asked;
            return int(QMessageBox::Cancel);
        };
        QVERIFY(!w->close());
        QCOMPARE(asked, 1);
        QVERIFY(w->isVisible());
        w->askSaveDiscardCancel = [&](const QString&) {
            ++asked;
            return int(QMessageBox::Discard);
        };
        QVERIFY(w->close());
        QCOMPARE(asked, 2);
    }
};

int main(int argc, char** argv) {
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    QSurfaceFormat::setDefaultFormat(format);
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QTemporaryDir cache;  // the cone-map cache of this run only
    qputenv("XDG_CACHE_HOME", cache.path().toLocal8Bit());
    QApplication app(argc, argv);
    QApplication::setOrganizationName("RelievoTests");
    QApplication::setApplicationName("tst_studio");
    Studio test;
    return QTest::qExec(&test, argc, argv);
}

#include "tst_studio.moc"
