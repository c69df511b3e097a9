// Whole models in the studio (issue 11): the macrostructure is a background product of its
// own, shown in the Model panel and framed by the view; a mesh project reopened draws what
// `relievo-cli render --project` draws; a bad geometry image is an error, not a crash. Under a
// real X server (xvfb-run, xcb, llvmpipe GL 4.5 core).
#include "StudioTestMain.hpp"
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"
#include "core/project/Project.hpp"
#include "core/scene/Scene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/MainWindow.hpp"
#include "ui/ModelPanel.hpp"
#include "ui/Scheduler.hpp"
#include "ui/Viewport.hpp"
#include "ImageDifference.hpp"

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QLabel>
#include <QMessageBox>
#include <QMimeData>
#include <QProcess>
#include <QSettings>
#include <QSpinBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QTemporaryDir>
#include <QToolButton>
#include <QtTest>

#include <cmath>

using namespace relievo;
using namespace relievo::ui;

class Models : public QObject {
    Q_OBJECT
    std::unique_ptr<MainWindow> w;
    QTemporaryDir tmp;
    QString modelDir;

    Scheduler* scheduler() const { return w->scheduler(); }
    ModelPanel* panel() const { return w->findChild<ModelPanel*>(); }
    QString macroLabel() const {
        auto* l = w->findChild<QLabel*>("macroInfo");
        return l ? l->text() : QString("(no macroInfo label)");
    }
    // Everything the project asks for has landed (or failed), no job runs.
    bool idle() const { return w->modelReady() && !w->jobs()->busy(); }
    QString state() const {
        const ModelInputs& m = w->document()->project().model;
        return QString("modelReady %1, busy %2, macro state %3, shown %4, demo %5, depth '%6', colour '%7', mesh '%8', geometry '%9'")
            .arg(w->modelReady())
            .arg(w->jobs()->busy())
            .arg(int(scheduler()->state(JobKind::Macro)))
            .arg(w->viewport()->shownMacro() ? QString::fromStdString(w->viewport()->shownMacro()->macro.source) : QString("plane"))
            .arg(m.demo)
            .arg(QString::fromStdString(m.depthPath), QString::fromStdString(m.colorPath), QString::fromStdString(m.meshPath),
                 QString::fromStdString(m.geometryPath));
    }
    void waitIdle() { QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000); }
    // The demo model's files, as `relievo-cli demo --model` writes them (once).
    QString demoModelFile(const char* name) {
        if (modelDir.isEmpty()) {
            modelDir = tmp.filePath("model");
            QProcess cli;
            cli.start(RELIEVO_CLI, {"demo", "--model", modelDir});
            if (!cli.waitForFinished(120000) || cli.exitCode() != 0)
                qWarning("relievo-cli demo --model: %s", cli.readAllStandardError().constData());
        }
        return QDir(modelDir).filePath(QLatin1String(name));
    }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
        w = std::make_unique<MainWindow>();
        w->setProperty("quietErrors", true);
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        w->resize(1200, 800);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        waitIdle();
        QVERIFY(panel());
        QCOMPARE(macroLabel(), QString("Plane"));
        QVERIFY(!w->viewport()->shownMacro());
    }
    void cleanupTestCase() { w.reset(); }

    // The Display box lists the model display modes (it reads the parameter table).
    void displayBoxHasTheModelModes() {
        QComboBox* display = nullptr;
        for (QComboBox* c : w->findChildren<QComboBox*>())
            if (c->findData(int(DisplayMode::Shaded)) >= 0 && c->findText("Hole mask") >= 0) display = c;
        QVERIFY(display);
        for (DisplayMode m : {DisplayMode::Wireframe, DisplayMode::TangentFrame, DisplayMode::HoleMask})
            QVERIFY(display->findData(int(m)) >= 0);
    }

    // File → Open Demo Model: one undo step; the mesh lands, the label counts its triangles, the
    // view frames its bounding sphere and orbits around its centre.
    void demoModelFromTheMenu() {
        auto* action = w->findChild<QAction*>("actionOpenDemoModel");
        QVERIFY(action);
        const int steps = w->document()->undoStack()->count();
        action->trigger();
        QCOMPARE(w->document()->undoStack()->count(), steps + 1);
        const Project& p = w->document()->project();
        QVERIFY(p.model.demoModel && !p.model.demo);
        QCOMPARE(p.render.depthScale, 0.02);
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->shownMacro(), 120000);
        const auto macro = w->viewport()->shownMacro();
        QCOMPARE(QString::fromStdString(macro->macro.source), QString("demo model"));
        QVERIFY2(macroLabel().contains("triangles"), qPrintable(macroLabel()));
        const OrbitCamera& cam = w->document()->project().render.camera;
        QCOMPARE(cam.targetX, macro->macro.centre.x);
        QCOMPARE(cam.targetY, macro->macro.centre.y);
        QCOMPARE(cam.targetZ, macro->macro.centre.z);
        QVERIFY(cam.distance > macro->macro.radius);
        const QImage view = w->viewport()->grabRefined();
        QVERIFY(!view.isNull());
        QVERIFY(w->viewport()->rendererHasMesh());
        QCOMPARE(w->viewport()->rendererTriangles(), macro->macro.stats.triangles);
        // The frame key's action frames the model too (after the camera moved away).
        w->document()->edit("move", [](Project& q) { q.render.camera.targetX += 1.0, q.render.camera.distance = 30.0; });
        w->findChild<QAction*>("actionFrameModel")->trigger();
        QCOMPARE(w->document()->project().render.camera.targetX, macro->macro.centre.x);
        QCOMPARE(w->document()->project().render.camera.distance, cam.distance);
    }

    // A triangle size change rebuilds the macrostructure only: the maps are not loaded again,
    // and the camera stays (the same model).
    void triangleSizeRebuildsOnlyTheMacro() {
        auto* size = w->findChild<QSpinBox*>("triangleSizeBox");
        QVERIFY(size);
        QVERIFY(size->isEnabled());
        QCOMPARE(size->value(), 20);
        const auto model = scheduler()->model();
        const auto before = w->viewport()->shownMacro();
        QVERIFY(model && before);
        const OrbitCamera cam = w->document()->project().render.camera;
        const QString labelBefore = macroLabel();
        scheduler()->clearStartedJobs();
        size->setValue(8);
        QCOMPARE(w->document()->project().model.triangleSize, 8);
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->shownMacro() != before, 120000);
        QCOMPARE(int(scheduler()->startedJobs().size()), 1);
        QCOMPARE(scheduler()->startedJobs().front(), JobKind::Macro);
        QCOMPARE(scheduler()->model(), model);  // the same maps, not reloaded
        const auto after = w->viewport()->shownMacro();
        QCOMPARE(after->key.triangleSize, 8);
        QVERIFY2(after->macro.stats.triangles > before->macro.stats.triangles,
                 qPrintable(QString("%1 → %2").arg(before->macro.stats.triangles).arg(after->macro.stats.triangles)));
        QVERIFY2(macroLabel() != labelBefore && macroLabel().contains("triangles"), qPrintable(macroLabel()));
        QCOMPARE(w->document()->project().render.camera, cam);
        w->viewport()->grabRefined();
        QCOMPARE(w->viewport()->rendererTriangles(), after->macro.stats.triangles);
    }

    // The demo model's OBJ with its maps in the Mesh field; saved, reopened, and drawn as the
    // batch renderer draws the same project.
    void meshProjectReopenedEqualsBatch() {
        const QString obj = demoModelFile("model.obj");
        QVERIFY2(QFile::exists(obj), qPrintable(obj));
        panel()->setMeshFile(obj);
        {
            const ModelInputs& m = w->document()->project().model;
            QVERIFY(!m.demoModel && m.geometryPath.empty());
            QCOMPARE(QString::fromStdString(m.meshPath), QFileInfo(obj).absoluteFilePath());
        }
        QVERIFY(!w->findChild<QSpinBox*>("triangleSizeBox")->isEnabled());  // meshes have no grid
        panel()->setFiles(demoModelFile("model_depth.png"), demoModelFile("model_color.png"));
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->shownMacro() &&
                                     w->viewport()->shownMacro()->macro.source == "mesh" &&
                                     !w->document()->project().model.demo,
                                 120000);
        QVERIFY(!w->document()->project().model.meshPath.empty());  // kept by the map choice
        QVERIFY2(macroLabel().contains("triangles"), qPrintable(macroLabel()));
        // Framed on the mesh (it is another model than the demo model's grid).
        QCOMPARE(w->document()->project().render.camera.targetX, w->viewport()->shownMacro()->macro.centre.x);
        // Seen from the front (the wall's convex side faces +z, the plane's up), a little aslant.
        w->document()->edit("view", [](Project& q) {
            q.render.camera.azimuth = -90.0;
            q.render.camera.elevation = 70.0;
            q.render.method = Method::Relief;
        });
        w->viewport()->frameModel();
        const QString file = tmp.filePath("mesh.relievo");
        QVERIFY(w->saveProjectAs(file));

        w->newProject();
        QTRY_VERIFY_WITH_TIMEOUT(idle() && !w->viewport()->shownMacro(), 120000);
        QCOMPARE(macroLabel(), QString("Plane"));
        QVERIFY(w->openProject(file));
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->shownMacro(), 120000);
        const Project saved = loadProjectFile(file.toStdString());
        QCOMPARE(w->document()->project().render.camera, saved.render.camera);  // a project's camera is kept
        const QImage view = w->viewport()->grabRefined();
        QVERIFY(!view.isNull());
        QVERIFY(w->viewport()->refined());
        if (qEnvironmentVariableIsSet("RELIEVO_MODELS_KEEP")) view.save(qEnvironmentVariable("RELIEVO_MODELS_KEEP"));
        {  // the wall is in the picture, not only the background
            const QImage v = view.convertToFormat(QImage::Format_RGB32);
            const QRgb corner = v.pixel(0, 0);
            qint64 other = 0;
            for (int y = 0; y < v.height(); ++y)
                for (int x = 0; x < v.width(); ++x) other += v.pixel(x, y) != corner;
            QVERIFY2(other > qint64(v.width()) * v.height() / 20, qPrintable(QString("%1 pixels of the model").arg(other)));
        }

        const QString out = tmp.filePath("mesh.png");
        QProcess cli;
        cli.start(RELIEVO_CLI, {"render", "--project", file, "--size", QString("%1x%2").arg(view.width()).arg(view.height()), "-o", out});
        QVERIFY(cli.waitForFinished(120000));
        QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
        const QImage batch(out);
        QCOMPARE(batch.size(), view.size());
        const test::ImageDifference d = test::imageDifference(batch, view, 3);
        qInfo("mesh project: %.4f%% of pixels differ by more than 3/255 (worst %d)", 100.0 * d.share, d.worst);
        if (d.share >= 0.001) {
            view.save(tmp.filePath("view-failed.png"));
            qWarning("studio view kept in %s", qPrintable(tmp.filePath("view-failed.png")));
            tmp.setAutoRemove(false);
        }
        QVERIFY2(d.share < 0.001, qPrintable(QString("%1% of pixels differ by more than 3/255 (worst %2)")
                                                 .arg(100.0 * d.share, 0, 'f', 3)
                                                 .arg(d.worst)));
    }

    // An 8-bit PNG is no geometry image: an error naming the file; the last good mesh stays.
    void badGeometryImageIsAnError() {
        const auto good = w->viewport()->shownMacro();
        QVERIFY(good);
        const QString bad = tmp.filePath("not_geometry.png");
        Image img(16, 8, 3);
        for (float& v : img.pixels) v = 0.5f;
        writeImage(bad.toStdString(), img, {PixelFormat::UInt8, {}});
        QSignalSpy failed(scheduler(), &Scheduler::failed);
        panel()->setGeometryFile(bad);
        QVERIFY(w->document()->project().model.meshPath.empty());  // one macrostructure at a time
        QTRY_VERIFY_WITH_TIMEOUT(idle() && scheduler()->state(JobKind::Macro) == ProductState::Failed, 120000);
        QVERIFY(failed.count() >= 1);
        const QString message = failed.last().at(0).toString();
        QVERIFY2(message.contains("not_geometry.png"), qPrintable(message));
        QVERIFY2(macroLabel().contains("not_geometry.png"), qPrintable(macroLabel()));
        QCOMPARE(w->viewport()->shownMacro(), good);  // the last good one stays on screen
        QVERIFY(!w->viewport()->grabRefined().isNull());
        // Undo: the mesh again, no error.
        w->document()->undoStack()->undo();
        QTRY_VERIFY_WITH_TIMEOUT(idle() && scheduler()->state(JobKind::Macro) == ProductState::Ready, 120000);
        QVERIFY2(macroLabel().contains("triangles"), qPrintable(macroLabel()));
    }

    // A mesh dropped on the Mesh field that names its texture, with a depth map and no colour
    // map: the texture becomes the colour map when the mesh lands, one undo step of its own.
    void droppedMeshTakesItsTexture() {
        w->newProject();
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && !w->viewport()->shownMacro(), qPrintable(state()), 60000);
        panel()->setFiles(demoModelFile("model_depth.png"), QString());
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && !w->document()->project().model.demo, qPrintable(state()), 60000);
        QVERIFY(w->document()->project().model.colorPath.empty());
        auto* edit = w->findChild<QWidget*>("meshEdit");
        QVERIFY(edit);
        QMimeData mime;
        mime.setUrls({QUrl::fromLocalFile(demoModelFile("model.obj"))});
        QDragEnterEvent enter(QPoint(5, 5), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QCoreApplication::sendEvent(edit, &enter);
        QVERIFY(enter.isAccepted());
        QDropEvent drop(QPointF(5, 5), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
        QCoreApplication::sendEvent(edit, &drop);
        QVERIFY(drop.isAccepted());
        QCOMPARE(QFileInfo(QString::fromStdString(w->document()->project().model.meshPath)).fileName(), QString("model.obj"));
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && !w->document()->project().model.colorPath.empty(), qPrintable(state()), 60000);
        QCOMPARE(QFileInfo(QString::fromStdString(w->document()->project().model.colorPath)).fileName(), QString("model_color.png"));
        QCOMPARE(w->document()->undoStack()->undoText(), QString("Use the mesh's texture"));
        // Undone, it stays undone (offered once per mesh and maps).
        w->document()->undoStack()->undo();
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        QVERIFY(w->document()->project().model.colorPath.empty());
        QVERIFY(!w->document()->project().model.meshPath.empty());
    }

    // A geometry image whose maps have another size: an error naming both, not a crash.
    void mapsOfAnotherSizeAreAnError() {
        const QString small = tmp.filePath("small_depth.png");
        Image d(32, 32, 1);
        for (float& v : d.pixels) v = 0.25f;
        writeImage(small.toStdString(), d, {PixelFormat::UInt16, {}});
        panel()->setFiles(small, QString());
        QTRY_VERIFY_WITH_TIMEOUT(idle() && QString::fromStdString(w->document()->project().model.depthPath).endsWith("small_depth.png"),
                                 120000);
        QSignalSpy failed(scheduler(), &Scheduler::failed);
        panel()->setGeometryFile(demoModelFile("model_geometry.exr"));
        QTRY_VERIFY_WITH_TIMEOUT(idle() && scheduler()->state(JobKind::Macro) == ProductState::Failed, 120000);
        QVERIFY(failed.count() >= 1);
        const QString message = failed.last().at(0).toString();
        QVERIFY2(message.contains("model_geometry.exr") && message.contains("small_depth.png"), qPrintable(message));
        QVERIFY(w->viewport()->shownMacro() && w->viewport()->shownMacro()->macro.source == "mesh");
        QVERIFY(!w->viewport()->grabRefined().isNull());
        // Its own maps: shown.
        panel()->setFiles(demoModelFile("model_depth.png"), demoModelFile("model_color.png"));
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->shownMacro() &&
                                     w->viewport()->shownMacro()->macro.source == "geometry image",
                                 120000);
        QCOMPARE(scheduler()->state(JobKind::Macro), ProductState::Ready);
        // × back to the plane: the orbit centre is the plane's.
        w->findChild<QToolButton*>("geometryClear")->click();
        QTRY_VERIFY_WITH_TIMEOUT(idle() && !w->viewport()->shownMacro(), 120000);
        QCOMPARE(macroLabel(), QString("Plane"));
        const OrbitCamera& cam = w->document()->project().render.camera;
        QCOMPARE(cam.targetX, 0.0);
        QCOMPARE(cam.targetY, 0.0);
        QCOMPARE(cam.targetZ, 0.0);
        w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->rendererHasMesh());
    }
};

int main(int argc, char** argv) { return relievo::testing::studioTestMain<Models>(argc, argv, "relievo-models"); }

#include "tst_models.moc"
