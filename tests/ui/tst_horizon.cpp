// Horizon-map shadows in the studio (issue 13): the Probe panel's Shadows box starts the horizon
// map as a background job with progress; frames march (and the view says so) until it lands;
// then the view takes the map and equals relievo-cli's render of the saved project; a project
// keeps the shadow method and the light cutoff; a change back to ray-marched shadows or to
// another model while the job runs leaves no map of it (in the view or half-written in the cache).
#include "StudioTestMain.hpp"
#include "core/project/Project.hpp"
#include "core/relief/HorizonMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/scene/Scene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/MainWindow.hpp"
#include "ui/Scheduler.hpp"
#include "ui/Viewport.hpp"
#include "ImageDifference.hpp"
#include "WavyDepth.hpp"

#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QMessageBox>
#include <QProcess>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>

using namespace relievo;
using namespace relievo::ui;

class HorizonStudio : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;
    std::unique_ptr<MainWindow> w;
    // Progress values the job manager reported, by job id, and the names of the jobs started.
    std::map<int, std::vector<double>> progress;
    std::map<int, QString> names;
    std::vector<std::pair<QString, bool>> finished;  // name, succeeded

    Scheduler* scheduler() const { return w->scheduler(); }
    const Project& project() const { return w->document()->project(); }
    bool idle() const { return w->modelReady() && !w->jobs()->busy(); }
    QString state() const {
        return QString("modelReady %1, busy %2, horizon state %3, held %4, renderer %5")
            .arg(w->modelReady())
            .arg(w->jobs()->busy())
            .arg(int(scheduler()->state(JobKind::Horizon)))
            .arg(scheduler()->horizon() != nullptr)
            .arg(w->viewport()->rendererHasHorizonMap());
    }
    QComboBox* shadowBox() const { return w->findChild<QComboBox*>("shadowMethod"); }
    QDoubleSpinBox* cutoffBox() const { return w->findChild<QDoubleSpinBox*>("lightCutoff"); }
    void choose(ShadowMethod m) {
        QComboBox* box = shadowBox();
        box->setCurrentIndex(box->findData(int(m)));
    }
    QString cacheFolder() const { return tmp.filePath("cache/relievo"); }
    int horizonJobsStarted() const {
        int n = 0;
        for (JobKind k : scheduler()->startedJobs()) n += k == JobKind::Horizon;
        return n;
    }
    // Every file in the cache folder is a whole entry: no temporary left, each horizon map reads.
    void cacheHoldsOnlyWholeEntries() {
        for (const QFileInfo& f : QDir(cacheFolder()).entryInfoList(QDir::Files | QDir::Hidden)) {
            if (!f.fileName().startsWith("horizon-")) continue;
            QVERIFY2(f.suffix() == "rhz", qPrintable(f.fileName()));
            try {
                readHorizonMapFile(f.filePath().toStdString());
            } catch (const std::exception& e) {
                QFAIL(e.what());
            }
        }
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp.isValid());
        // A cache of this run's own: the first horizon map is computed, not found.
        qputenv("XDG_CACHE_HOME", tmp.filePath("cache").toLocal8Bit());
        QStandardPaths::setTestModeEnabled(true);
        QSettings().clear();
        writeImage(tmp.filePath("wavy.png").toStdString(), test::wavyDepth(96, 96, 0.11, 0.07), {PixelFormat::UInt16, {}});
        w = std::make_unique<MainWindow>();
        w->setProperty("quietErrors", true);
        w->askForMovedFile = [](const QString&, const QString&) { return QString(); };
        w->askSaveDiscardCancel = [](const QString&) { return int(QMessageBox::Discard); };
        w->resize(900, 640);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        connect(w->jobs(), &JobManager::jobStarted, this, [this](int id, const QString& name) { names[id] = name; });
        connect(w->jobs(), &JobManager::jobProgress, this, [this](int id, double f) { progress[id].push_back(f); });
        connect(w->jobs(), &JobManager::jobFinished, this,
                [this](int, const QString& name, bool ok, const QString&) { finished.emplace_back(name, ok); });
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        // The demo wall under the demo sky, a few lights, a searching method with shadows.
        w->document()->edit("setup", [](Project& p) {
            p.render.lighting = LightingMode::LightSet;
            p.probe.demoSky = true;
            p.probe.lightCount = 16;
            p.render.method = Method::Relief;
            p.render.shadows = true;
        });
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        QVERIFY(shadowBox() && cutoffBox());
        QVERIFY(shadowBox()->isEnabled());
        QCOMPARE(shadowBox()->currentData().toInt(), int(ShadowMethod::March));
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::NotNeeded);
    }
    void cleanupTestCase() { w.reset(); }

    // Horizon shadows asked for: the job starts, reports progress, frames march meanwhile (the
    // overlay says so), then the view takes the map; the picture changes, and equals the
    // batch renderer's of the saved project.
    void horizonOptionRunsTheJob() {
        const QImage marched = w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->marchingForHorizon());
        scheduler()->clearStartedJobs();
        progress.clear();
        names.clear();
        finished.clear();
        choose(ShadowMethod::Horizon);
        QCOMPARE(project().render.shadowMethod, ShadowMethod::Horizon);
        QCOMPARE(horizonJobsStarted(), 1);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Running);
        QVERIFY(!scheduler()->ready());
        // Before the job can land (that needs the event loop): the frame marches, and says so.
        const QImage meanwhile = w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->rendererHasHorizonMap());
        QVERIFY(w->viewport()->marchingForHorizon());
        QVERIFY2(w->viewport()->overlayText().contains("ray-marched shadows until the horizon map is ready"),
                 qPrintable(w->viewport()->overlayText()));
        const test::ImageDifference same = test::imageDifference(meanwhile, marched, 0);
        QVERIFY2(same.share == 0.0, qPrintable(QString("worst %1").arg(same.worst)));

        QTRY_VERIFY2_WITH_TIMEOUT(idle() && w->viewport()->rendererHasHorizonMap(), qPrintable(state()), 120000);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Ready);
        const auto h = scheduler()->horizon();
        QVERIFY(h);
        QVERIFY(!h->fromCache);
        QVERIFY(h->key.model == scene::modelKey(project()));
        QCOMPARE(h->map.sectors(), HorizonMapOptions{}.sectors);
        QCOMPARE(h->map.slopes.width, scheduler()->model()->model.depth.width);
        QCOMPARE(h->map.slopes.height, scheduler()->model()->model.depth.height);
        // Progress came from the job, rising, within [0, 1]; it finished once, successfully.
        int horizonJob = 0;
        for (const auto& [id, name] : names)
            if (name == "Horizon map") horizonJob = id;
        QVERIFY(horizonJob);
        QVERIFY2(!progress[horizonJob].empty(), "no progress reported");
        QVERIFY(std::is_sorted(progress[horizonJob].begin(), progress[horizonJob].end()));
        QVERIFY(progress[horizonJob].front() >= 0.0 && progress[horizonJob].back() <= 1.0);
        QCOMPARE(std::count(finished.begin(), finished.end(), std::make_pair(QString("Horizon map"), true)), 1);
        QCOMPARE(horizonJobsStarted(), 1);

        const QImage view = w->viewport()->grabRefined();
        QVERIFY(w->viewport()->refined());
        QVERIFY(!w->viewport()->marchingForHorizon());
        QVERIFY2(!w->viewport()->overlayText().contains("horizon map"), qPrintable(w->viewport()->overlayText()));
        // The horizon map's shadows are not the marched ones exactly: the map is in use.
        const test::ImageDifference changed = test::imageDifference(view, marched, 0);
        QVERIFY2(changed.share > 0.0, "the horizon-shadowed frame equals the marched one");

        const QString file = tmp.filePath("horizon.relievo");
        QVERIFY(w->saveProjectAs(file));
        const QString out = tmp.filePath("horizon.png");
        QProcess cli;  // inherits this run's cache: it finds the studio's map there
        cli.start(RELIEVO_CLI, {"render", "--project", file, "--size", QString("%1x%2").arg(view.width()).arg(view.height()),
                                "-o", out});
        QVERIFY(cli.waitForFinished(120000));
        QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
        const QImage batch(out);
        QCOMPARE(batch.size(), view.size());
        const test::ImageDifference d = test::imageDifference(batch, view, 3);
        qInfo("horizon shadows: %.4f%% of pixels differ from relievo-cli by more than 3/255 (worst %d); "
              "%.2f%% differ from the marched frame (%.2f%% by more than 3/255, worst %d)",
              100.0 * d.share, d.worst, 100.0 * changed.share, 100.0 * test::imageDifference(view, marched, 3).share,
              changed.worst);
        if (qEnvironmentVariableIsSet("RELIEVO_HORIZON_KEEP")) {
            view.save(qEnvironmentVariable("RELIEVO_HORIZON_KEEP") + "-horizon.png");
            marched.save(qEnvironmentVariable("RELIEVO_HORIZON_KEEP") + "-marched.png");
        }
        QVERIFY2(d.share < 0.001, qPrintable(QString("%1% of pixels differ by more than 3/255 (worst %2)")
                                                 .arg(100.0 * d.share, 0, 'f', 3)
                                                 .arg(d.worst)));
        // Back to ray-marched: the held map stays (nothing to compute), the frame marches again.
        scheduler()->clearStartedJobs();
        choose(ShadowMethod::March);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::NotNeeded);
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 60000);
        const test::ImageDifference back = test::imageDifference(w->viewport()->grabRefined(), marched, 0);
        QVERIFY2(back.share == 0.0, qPrintable(QString("worst %1").arg(back.worst)));
        choose(ShadowMethod::Horizon);
        QCOMPARE(horizonJobsStarted(), 0);  // held for this key: nothing runs
        QVERIFY(scheduler()->ready());
    }

    // The project keeps the shadow method and the cutoff; the panel shows them after Open.
    void projectKeepsTheSettings() {
        choose(ShadowMethod::Horizon);
        cutoffBox()->setValue(0.05);
        QCOMPARE(project().render.lightCutoff, 0.05);
        const QString file = tmp.filePath("kept.relievo");
        QVERIFY(w->saveProjectAs(file));
        w->newProject();
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        QCOMPARE(project().render.shadowMethod, ShadowMethod::March);
        QCOMPARE(project().render.lightCutoff, 0.0);
        QCOMPARE(shadowBox()->currentData().toInt(), int(ShadowMethod::March));
        QVERIFY(w->openProject(file));
        QCOMPARE(project().render.shadowMethod, ShadowMethod::Horizon);
        QCOMPARE(project().render.lightCutoff, 0.05);
        QCOMPARE(shadowBox()->currentData().toInt(), int(ShadowMethod::Horizon));
        QCOMPARE(cutoffBox()->value(), 0.05);
        // The reopened project shows horizon-map shadows again.
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && w->viewport()->rendererHasHorizonMap(), qPrintable(state()), 120000);
        QVERIFY(scheduler()->horizon());
        const Project saved = loadProjectFile(file.toStdString());
        QCOMPARE(saved.render.shadowMethod, ShadowMethod::Horizon);
        QCOMPARE(saved.render.lightCutoff, 0.05);
    }

    // Ray-marched again while the map of a new key is computed: it is cancelled, and nothing of
    // it lands (the held map stays the previous key's; the cache holds only whole entries).
    void backToMarchedCancels() {
        choose(ShadowMethod::Horizon);
        QTRY_VERIFY_WITH_TIMEOUT(idle() && w->viewport()->rendererHasHorizonMap(), 120000);
        scheduler()->clearStartedJobs();
        const int dropped = scheduler()->droppedResults();
        finished.clear();
        w->document()->setParameter(Param::Tiling, 1.0);  // another key: another map to compute
        QCOMPARE(horizonJobsStarted(), 1);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Running);
        QVERIFY(!scheduler()->horizon());  // the untiled map is not the tiled model's
        choose(ShadowMethod::March);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::NotNeeded);
        QTRY_VERIFY2_WITH_TIMEOUT(idle(), qPrintable(state()), 120000);
        // Cancelled while it ran, or (had it finished first) its result dropped: never landed.
        const bool cancelled = std::count(finished.begin(), finished.end(), std::make_pair(QString("Horizon map"), false)) == 1;
        QVERIFY2(cancelled || scheduler()->droppedResults() == dropped + 1, "the cancelled horizon map landed");
        QVERIFY(!scheduler()->horizon());
        w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->rendererHasHorizonMap());
        QVERIFY(!w->viewport()->marchingForHorizon());
        cacheHoldsOnlyWholeEntries();
        w->document()->setParameter(Param::Tiling, 0.0);
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        QVERIFY(scheduler()->horizon() && !scheduler()->horizon()->key.tiling);  // the held one, untouched
        QCOMPARE(horizonJobsStarted(), 1);
    }

    // Another model while the map is computed: the old model's job is cancelled; the new one's
    // map lands, made from the new depth (equal to the generator's own answer).
    void newModelCancels() {
        choose(ShadowMethod::Horizon);
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 120000);
        scheduler()->clearStartedJobs();
        w->document()->setParameter(Param::Tiling, 1.0);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Running);
        const QString wavy = tmp.filePath("wavy.png");
        w->document()->edit("another model", [&](Project& p) {
            p.model.demo = false;
            p.model.depthPath = wavy.toStdString();
        });
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Waiting);  // for the new model
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && w->viewport()->rendererHasHorizonMap(), qPrintable(state()), 120000);
        QCOMPARE(horizonJobsStarted(), 2);
        const auto h = scheduler()->horizon();
        QVERIFY(h);
        QVERIFY(h->key.model == scene::modelKey(project()));
        QVERIFY(h->key.tiling);
        const Image& depth = scheduler()->model()->model.depth;
        QCOMPARE(depth.width, 96);
        HorizonMapOptions options;
        options.tiling = true;
        const HorizonMap expected = computeHorizonMap(depth, options);
        QCOMPARE(h->map.slopes.width, expected.slopes.width);
        QCOMPARE(h->map.slopes.height, expected.slopes.height);
        QCOMPARE(h->map.sectors(), expected.sectors());
        QVERIFY(h->map.slopes.pixels == expected.slopes.pixels);
        cacheHoldsOnlyWholeEntries();
        // The new model's frame with its map: no note about marching.
        w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->marchingForHorizon());
    }

    // The Jobs panel's Cancel (here: the job manager's, as soon as the job starts): the product
    // is cancelled, the view marches and says so, view changes do not start it again, and
    // Compute does.
    void userCancelStaysCancelled() {
        writeImage(tmp.filePath("wavy2.png").toStdString(), test::wavyDepth(160, 160, 0.05, 0.09), {PixelFormat::UInt16, {}});
        scheduler()->clearStartedJobs();
        int cancelledJobs = 0;
        auto connection = connect(w->jobs(), &JobManager::jobStarted, this, [&](int id, const QString& name) {
            if (name == "Horizon map") w->jobs()->cancel(id), ++cancelledJobs;
        });
        w->document()->edit("a third model", [&](Project& p) { p.model.depthPath = tmp.filePath("wavy2.png").toStdString(); });
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && scheduler()->state(JobKind::Horizon) == ProductState::Cancelled, qPrintable(state()),
                                  120000);
        disconnect(connection);
        QCOMPARE(cancelledJobs, 1);
        QVERIFY(!scheduler()->horizon());
        w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->rendererHasHorizonMap());
        QVERIFY(w->viewport()->marchingForHorizon());
        QVERIFY2(w->viewport()->overlayText().contains("horizon map cancelled — ray-marched shadows"),
                 qPrintable(w->viewport()->overlayText()));
        w->document()->setParameter(Param::Exposure, project().render.exposure + 0.5);
        QTRY_VERIFY_WITH_TIMEOUT(idle(), 60000);
        QCOMPARE(scheduler()->state(JobKind::Horizon), ProductState::Cancelled);
        QCOMPARE(horizonJobsStarted(), 1);
        cacheHoldsOnlyWholeEntries();
        scheduler()->compute(JobKind::Horizon);
        QCOMPARE(horizonJobsStarted(), 2);
        QTRY_VERIFY2_WITH_TIMEOUT(idle() && w->viewport()->rendererHasHorizonMap(), qPrintable(state()), 120000);
        QCOMPARE(scheduler()->horizon()->map.slopes.width, 160);
        w->viewport()->grabRefined();
        QVERIFY(!w->viewport()->marchingForHorizon());
    }
};

int main(int argc, char** argv) { return relievo::testing::studioTestMain<HorizonStudio>(argc, argv, "tst_horizon"); }

#include "tst_horizon.moc"
