// The studio's pipeline without widgets or a display (QT_QPA_PLATFORM=offscreen): the document,
// its change sets and undo merging, and the scheduler. Changing a parameter runs exactly the
// jobs its `invalidates` set names; a superseded job's result never lands; a cancelled cone map
// stays cancelled through view changes until its key changes or the user asks again; jobs run
// below the GUI thread's priority; a 4096² depth map loads without blocking the GUI thread (the
// one wall-clock check: a 5 ms watchdog timer must never see a gap of 50 ms).
#include "core/cones/ConeMapFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/project/Parameters.hpp"
#include "core/scene/Scene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/Scheduler.hpp"
#include "ui/StatusText.hpp"
#include "WavyDepth.hpp"

#include <QElapsedTimer>
#include <QFile>
#include <QGuiApplication>
#include <QTemporaryDir>
#include <QTimer>
#include <QtTest>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <set>

#ifdef __linux__
#include <sys/resource.h>
#include <unistd.h>
#endif

using namespace relievo;
using namespace relievo::ui;

namespace {

// A square wavy depth map (tests/ui/WavyDepth.hpp).
Image wavyDepth(int n, double fx, double fy) { return test::wavyDepth(n, n, fx, fy); }

QString jobList(std::vector<JobKind> jobs) {
    std::sort(jobs.begin(), jobs.end());
    QStringList l;
    for (JobKind k : jobs) l << jobKindName(k);
    return "[" + l.join(", ") + "]";
}

}  // namespace

class SchedulerTest : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;
    std::unique_ptr<JobManager> jobs;
    std::unique_ptr<Document> doc;
    std::unique_ptr<Scheduler> scheduler;

    std::string file(const char* name) { return tmp.filePath(name).toStdString(); }
    void waitReady(int ms = 120000) { QTRY_VERIFY_WITH_TIMEOUT(scheduler->ready() && !jobs->busy(), ms); }
    // What the Jobs panel's Cancel does, for the running jobs whose name starts with `name`.
    int cancelJobs(const QString& name) {
        int n = 0;
        for (const auto& [id, job] : jobs->jobs())
            if (job.name.startsWith(name)) jobs->cancel(id), ++n;
        return n;
    }

    // A file model with cone methods on both sides of the split (both cone kinds live) and the
    // demo sky with few lights.
    Project base() {
        Project p;
        p.model.demo = false;
        p.model.depthPath = file("depth.png");
        p.model.colorPath = file("color.png");
        p.render.method = Method::Cone;
        p.splitView = true;
        p.splitMethod = Method::ConeConservative;
        p.probe.demoSky = true;
        p.probe.lightCount = 8;
        return p;
    }

private slots:
    void initTestCase() {
        QVERIFY(tmp.isValid());
        const int n = 64;
        const Image depth = wavyDepth(n, 0.3, 0.2);
        writeImage(file("depth.png"), depth, {PixelFormat::UInt16, {}});
        writeImage(file("depth2.png"), wavyDepth(n, 0.25, 0.35), {PixelFormat::UInt16, {}});
        Image color(n, n, 3, 0.5f), color2(n, n, 3, 0.25f);
        writeImage(file("color.png"), color, {PixelFormat::UInt8, {}});
        writeImage(file("color2.png"), color2, {PixelFormat::UInt8, {}});
        Image normals(n, n, 3);
        Image relief(n, n, 4);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                normals.at(x, y, 0) = normals.at(x, y, 1) = 0.5f, normals.at(x, y, 2) = 1.0f;
                for (int c = 0; c < 3; ++c) relief.at(x, y, c) = normals.at(x, y, c);
                relief.at(x, y, 3) = depth.at(x, y);
            }
        writeImage(file("normals.png"), normals, {PixelFormat::UInt8, {}});
        writeImage(file("relief.png"), relief, {PixelFormat::UInt8, {}});
        // An exported cone map of depth.png as loaded (a conservative map serves every kind).
        const scene::Model loaded = scene::buildModel(scene::modelKey(base()));
        ConeMapFile cone;
        cone.depth = loaded.depth;
        cone.normals = normals;
        ConeMapOptions conservative;
        conservative.kind = ConeKind::Conservative;
        cone.cone = computeConeMap(loaded.depth, conservative);
        cone.kind = ConeKind::Conservative;
        cone.sourceHash = hashDepth(loaded.depth);
        writeConeMapFile(file("cone.exr"), cone);
        Image probe(64, 32, 3, 0.2f), probe2(64, 32, 3, 0.1f);
        for (int x = 20; x < 24; ++x) probe.at(x, 8, 0) = probe2.at(x + 10, 6, 1) = 50.0f;
        writeImage(file("probe.exr"), probe);
        writeImage(file("probe2.exr"), probe2);
        saveLightSetJson(medianCut(probe, 4).lights, file("lights.json"));
        // The cancel tests' model: its cone map takes long enough to be stopped while it runs.
        writeImage(file("cones.png"), wavyDepth(512, 0.07, 0.05), {PixelFormat::UInt16, {}});
        // The 4096² depth map of the responsiveness test (16-bit PNG, as photogrammetry gives).
        writeImage(file("big.png"), wavyDepth(4096, 0.01, 0.013), {PixelFormat::UInt16, {}});
    }

    // Each test function starts from a fresh document and scheduler: no order dependence.
    void init() {
        jobs = std::make_unique<JobManager>();
        doc = std::make_unique<Document>();
        scheduler = std::make_unique<Scheduler>(doc.get(), jobs.get());
    }
    void cleanup() {
        scheduler.reset();
        jobs->cancelAll();
        jobs->waitForAll();
        QCoreApplication::processEvents();
        doc.reset();
        jobs.reset();
    }

    void mergedUndoStepsThatComeBackAreDropped() {
        QSignalSpy spy(doc.get(), &Document::changed);
        doc->setParameter(Param::Exposure, 1.0);
        doc->setParameter(Param::Exposure, 2.0);
        QCOMPARE(doc->undoStack()->count(), 1);  // one drag, one step
        QVERIFY(doc->isModified());
        doc->setParameter(Param::Exposure, 0.0);  // back to the start
        QCOMPARE(doc->undoStack()->count(), 0);
        QVERIFY(!doc->isModified());
        QCOMPARE(spy.count(), 3);
        const auto cs = spy.last().at(0).value<ChangeSet>();
        QVERIFY(cs.has(Param::Exposure));
        QCOMPARE(cs.products, Products(Product::View));
        doc->setParameter(Param::Exposure, 0.0);  // no change: no step, no signal
        QCOMPARE(spy.count(), 3);
        // Different parameters never merge.
        doc->setParameter(Param::StepsLinear, 20);
        doc->setParameter(Param::StepsBinary, 4);
        QCOMPARE(doc->undoStack()->count(), 2);
    }

    // A camera or light drag is a View-only change: no job, no product touched.
    void viewDragsStartNoJobs() {
        waitReady();
        scheduler->clearStartedJobs();
        QSignalSpy spy(doc.get(), &Document::changed);
        for (int i = 1; i <= 10; ++i) {
            OrbitCamera cam = doc->project().render.camera;
            Light light = doc->project().render.light;
            cam.azimuth += i;
            light.elevation -= 1;
            doc->setViewWithoutUndo(cam, light);
        }
        doc->commitView("move");
        QCOMPARE(spy.count(), 10);
        for (const auto& args : spy) QCOMPARE(args.at(0).value<ChangeSet>().products, Products(Product::View));
        QCOMPARE(doc->undoStack()->count(), 1);
        QVERIFY(scheduler->ready());
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({}));
    }

    // For every parameter of the table: from a project where it matters, one change starts
    // exactly the jobs of the products it invalidates, each once.
    void eachParameterStartsExactlyTheJobsItInvalidates() {
        struct Case {
            std::function<void(Project&)> base;     // where the parameter matters (empty: base())
            std::function<void(Project&)> perturb;  // the change (empty: the generic one)
            std::vector<JobKind> cones;             // the cone jobs it starts (default: both)
        };
        std::map<Param, Case> cases;
        auto path = [this](const char* f) { return file(f); };
        cases[Param::DepthPath].perturb = [=](Project& p) { p.model.depthPath = path("depth2.png"); };
        cases[Param::ColorPath].perturb = [=](Project& p) { p.model.colorPath = path("color2.png"); };
        cases[Param::NormalsPath].perturb = [=](Project& p) { p.model.normalsPath = path("normals.png"); };
        cases[Param::ReliefPath].perturb = [=](Project& p) { p.model.reliefPath = path("relief.png"); };
        cases[Param::ConePath].perturb = [=](Project& p) { p.model.conePath = path("cone.exr"); };
        cases[Param::Channel].perturb = [](Project& p) { p.model.channel = std::string(1, '0'); };  // (not = "0": GCC 12's -Wrestrict false positive)
        cases[Param::Method] = {[](Project& p) { p.splitView = false; },
                                [](Project& p) { p.render.method = Method::ConeConservative; },
                                {JobKind::ConservativeCones}};
        cases[Param::SplitView] = {[](Project& p) { p.splitView = false; }, {}, {JobKind::ConservativeCones}};
        cases[Param::SplitMethod] = {[](Project& p) { p.splitMethod = Method::Relief; },
                                     [](Project& p) { p.splitMethod = Method::ConeConservative; },
                                     {JobKind::ConservativeCones}};
        cases[Param::ProbePath] = {[=](Project& p) {
                                       p.probe.demoSky = false;
                                       p.probe.probePath = path("probe.exr");
                                   },
                                   [=](Project& p) { p.probe.probePath = path("probe2.exr"); },
                                   {}};
        cases[Param::DemoSky].base = [](Project& p) { p.probe.demoSky = false; };
        // The grid's settings matter only with a model that has a grid: the demo model.
        auto demoModel = [](Project& p) {
            p.model = ModelInputs{};
            p.model.demo = false;
            p.model.demoModel = true;
        };
        cases[Param::TriangleSize].base = demoModel;
        cases[Param::AdaptiveError].base = demoModel;
        cases[Param::LightSetPath].perturb = [=](Project& p) { p.probe.lightSetPath = path("lights.json"); };

        for (const Parameter& prm : parameters()) {
            const Case c = cases.count(prm.id) ? cases[prm.id] : Case{};
            Project start = base();
            if (c.base) c.base(start);
            scheduler = std::make_unique<Scheduler>(doc.get(), jobs.get());  // holds nothing yet
            doc->reset(start, QString());
            waitReady();
            scheduler->clearStartedJobs();
            start = doc->project();  // with the cone cache references the jobs set
            Project after = start;
            if (c.perturb) {
                c.perturb(after);
            } else if (prm.numeric()) {  // as tst_parameters perturbs
                const double v = prm.get(after);
                if (prm.kind == ParamKind::Bool) prm.set(after, v != 0.0 ? 0.0 : 1.0);
                else if (prm.kind == ParamKind::Int) prm.set(after, v + 1 <= prm.max ? v + 1 : v - 1);
                else if (prm.kind == ParamKind::Real) prm.set(after, v + 0.125 * (prm.uiMax - prm.uiMin) <= prm.max ? v + 0.125 * (prm.uiMax - prm.uiMin) : v - 0.125 * (prm.uiMax - prm.uiMin));
                else {
                    const auto& ch = prm.choices->choices;
                    std::size_t i = 0;
                    while (ch[i].value != int(v)) ++i;
                    prm.set(after, ch[(i + 1) % ch.size()].value);
                }
            } else if (prm.kind == ParamKind::Colour) {
                prm.colour(after) += glm::vec3(0.25f);
            } else if (prm.kind == ParamKind::ProbeBuild) {
                prm.build(after).width += 2;
            } else {
                prm.text(after).push_back('x');
            }
            QVERIFY2(changeSet(start, after).has(prm.id), prm.label);
            doc->edit("change", [&](Project& p) { p = after; });
            waitReady();

            std::vector<JobKind> expected;
            const Products inv = prm.invalidates;
            if (inv.has(Product::Model)) expected.push_back(JobKind::Model);
            if (inv.has(Product::Macro)) expected.push_back(JobKind::Macro);  // started beside the model
            if (inv.has(Product::Normals)) expected.push_back(JobKind::Normals);
            if (inv.has(Product::Cones)) {
                const std::vector<JobKind> cones = c.cones.empty() ? std::vector{JobKind::RelaxedCones, JobKind::ConservativeCones} : c.cones;
                expected.insert(expected.end(), cones.begin(), cones.end());
            }
            if (inv.has(Product::Environment)) expected.push_back(JobKind::Environment);
            if (inv.has(Product::ProbePreview)) expected.push_back(JobKind::ProbePreview);
            QVERIFY2(jobList(scheduler->startedJobs()) == jobList(expected),
                     qPrintable(QString("%1: started %2, expected %3")
                                    .arg(prm.label, jobList(scheduler->startedJobs()), jobList(expected))));
            // Every product of the new keys is there.
            const Project& p = doc->project();
            QVERIFY2(scheduler->model() && scheduler->model()->key == scene::modelKey(p), prm.label);
            QVERIFY2(scheduler->scene() && scheduler->scene()->key == scene::normalsKey(p), prm.label);
            QVERIFY2(scheduler->environment() && scheduler->environment()->key == *scene::environmentKey(p), prm.label);
            QVERIFY2(scheduler->probePreview() && scheduler->probePreview()->key == *scene::probePreviewKey(p), prm.label);
            for (const scene::ConeKey& k : scene::coneKeys(p)) {
                QVERIFY2(scheduler->cone(ConeKind::Relaxed) || scheduler->cone(ConeKind::Conservative), prm.label);
                Q_UNUSED(k);
            }
        }
    }

    // The macrostructure: triangle sizes changed before their mesh lands supersede it (only the
    // last one is held and shown); its changes never reload the model; back to the plane, nothing
    // is shown and no job runs.
    void macroIsItsOwnProduct() {
        Project start = base();
        start.model = ModelInputs{};
        start.model.demo = false;
        start.model.demoModel = true;
        scheduler = std::make_unique<Scheduler>(doc.get(), jobs.get());
        doc->reset(start, QString());
        waitReady();
        QVERIFY(scheduler->shownMacro() && scheduler->shownMacro()->key.triangleSize == 20);
        const auto model = scheduler->model();
        scheduler->clearStartedJobs();
        for (int size : {10, 6, 4}) doc->setParameter(Param::TriangleSize, size);
        waitReady();
        QCOMPARE(scheduler->model(), model);
        for (JobKind k : scheduler->startedJobs()) QCOMPARE(k, JobKind::Macro);
        QVERIFY(scheduler->macro() && scheduler->macro()->key.triangleSize == 4);
        QCOMPARE(scheduler->shownMacro(), scheduler->macro());
        QCOMPARE(scheduler->state(JobKind::Macro), ProductState::Ready);
        doc->edit("plane", [](Project& p) {
            p.model.demoModel = false;
            p.model.demo = true;
        });
        waitReady();
        QVERIFY(!scheduler->shownMacro());
        QCOMPARE(scheduler->state(JobKind::Macro), ProductState::NotNeeded);
    }

    // Start a slow load (4096²), change the model before it lands: the first never shows up.
    void supersededResultNeverLands() {
        waitReady();
        std::vector<std::string> landed;
        connect(scheduler.get(), &Scheduler::modelChanged, this, [&] { landed.push_back(scheduler->model()->key.inputs.depthPath); });
        std::vector<std::string> shown;
        connect(scheduler.get(), &Scheduler::sceneChanged, this, [&] { shown.push_back(scheduler->scene()->key.model.inputs.depthPath); });
        doc->edit("big", [&](Project& p) {
            p.model.demo = false;
            p.model.depthPath = file("big.png");
        });
        QVERIFY(jobs->busy());
        doc->edit("small", [&](Project& p) { p.model.depthPath = file("depth.png"); });
        waitReady();
        QCOMPARE(scheduler->model()->key.inputs.depthPath, file("depth.png"));
        QCOMPARE(scheduler->scene()->key.model.inputs.depthPath, file("depth.png"));
        QVERIFY(std::find(landed.begin(), landed.end(), file("big.png")) == landed.end());
        QVERIFY(std::find(shown.begin(), shown.end(), file("big.png")) == shown.end());
        QCOMPARE(int(landed.size()), 1);

        // The same through requestModel: the later request supersedes the earlier; the document
        // takes the last one only, as one undo step.
        landed.clear();
        const int steps = doc->undoStack()->count();
        scheduler->requestModel("open big", [&](Project& p) { p.model.depthPath = file("big.png"); });
        QVERIFY(scheduler->requestPending());
        scheduler->requestModel("open other", [&](Project& p) { p.model.depthPath = file("depth2.png"); });
        waitReady();
        QCOMPARE(doc->project().model.depthPath, file("depth2.png"));
        QCOMPARE(doc->undoStack()->count(), steps + 1);
        QCOMPARE(landed, std::vector<std::string>{file("depth2.png")});

        // A request that fails leaves the document and the model as they were.
        const Project before = doc->project();
        QSignalSpy failed(scheduler.get(), &Scheduler::failed);
        scheduler->requestModel("missing", [&](Project& p) { p.model.depthPath = file("no-such.png"); });
        waitReady();
        QCOMPARE(failed.count(), 1);
        QVERIFY(doc->project() == before);
        QCOMPARE(scheduler->model()->key.inputs.depthPath, file("depth2.png"));
    }

    // Away from a held key and straight back: the job started for the key in between is
    // cancelled, and its result never lands over the held one.
    void backToAHeldKeyDropsTheJobInBetween() {
        waitReady();
        const double held = doc->project().render.depthScale;
        std::vector<double> shown;
        connect(scheduler.get(), &Scheduler::sceneChanged, this, [&] { shown.push_back(scheduler->scene()->key.depthScale); });
        scheduler->clearStartedJobs();
        doc->setParameter(Param::DepthScale, held + 0.005);  // starts a normals job
        doc->setParameter(Param::DepthScale, held);          // back: that job is of no use
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::Normals}));
        waitReady();
        QCOMPARE(scheduler->scene()->key.depthScale, held);
        QVERIFY2(shown.empty(), "no scene of another depth scale was shown");
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::Normals}));  // and nothing rebuilt
    }

    // A load that failed is retried when the user opens the project again (the file may have
    // been fixed meanwhile), not remembered as failed for ever.
    void failedLoadIsRetriedOnOpen() {
        waitReady();
        Project p;
        p.model.demo = false;
        p.model.depthPath = file("late.png");
        QSignalSpy failed(scheduler.get(), &Scheduler::failed);
        doc->reset(p, QString());
        waitReady();
        QCOMPARE(failed.count(), 1);
        writeImage(file("late.png"), wavyDepth(64, 0.2, 0.1), {PixelFormat::UInt16, {}});
        doc->reset(p, QString());
        waitReady();
        QCOMPARE(failed.count(), 1);
        QVERIFY(scheduler->model());
        QCOMPARE(scheduler->model()->key.inputs.depthPath, file("late.png"));
    }

    // A 4096² depth map loads (decode, hash, normals, thumbnails) on the pool: the GUI thread's
    // 5 ms watchdog never sees a gap of 50 ms.
    void bigDepthMapNeverBlocksTheGuiThread() {
        waitReady();
        QElapsedTimer clock;
        qint64 last = 0, worstGap = 0;
        QTimer watchdog;
        watchdog.setInterval(5);
        connect(&watchdog, &QTimer::timeout, this, [&] {
            const qint64 now = clock.elapsed();
            worstGap = std::max(worstGap, now - last);
            last = now;
        });
        clock.start();
        watchdog.start();
        doc->edit("big", [&](Project& p) {
            p.model.demo = false;
            p.model.depthPath = file("big.png");
            p.render.method = Method::Relief;
        });
        waitReady(300000);
        worstGap = std::max(worstGap, clock.elapsed() - last);
        watchdog.stop();
        qInfo("4096² load: worst GUI-thread gap %lld ms over %lld ms", worstGap, clock.elapsed());
        QVERIFY2(worstGap < 50, qPrintable(QString("the GUI thread was blocked for %1 ms").arg(worstGap)));
        const auto m = scheduler->model();
        QCOMPARE(m->model.depth.width, 4096);
        QCOMPARE(m->model.depthHash, hashDepth(m->model.depth));  // computed in the job
        QVERIFY(!m->depthThumb.isNull());
        QCOMPARE(scheduler->scene()->textures->normals.width, 4096);
    }

    // The user cancels a cone map: it stays cancelled through zooms, orbits, framing, undo and
    // other products' jobs (no job starts), and the view can say so; a change of its key (tiling)
    // starts it again, and so does Compute (Scheduler::compute) or choosing a cone method anew.
    void cancelledConeMapStaysCancelledUntilAskedAgain() {
        Project p;
        p.model.demo = false;
        p.model.depthPath = file("cones.png");
        p.render.method = Method::Relief;
        doc->reset(p, QString());
        waitReady();
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::NotNeeded);
        QCOMPARE(coneStatusText(*scheduler, Method::Relief, Method::Relief), QString());

        // Choosing the cone method starts the map; the user cancels it at once (as the Jobs
        // panel's Cancel does), so that it cannot have finished.
        scheduler->clearStartedJobs();
        QSignalSpy states(scheduler.get(), &Scheduler::productStateChanged);
        doc->setParameter(Param::Method, double(int(Method::Cone)));
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::RelaxedCones}));
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::Running);
        QCOMPARE(coneStatusText(*scheduler, Method::Interval, Method::Cone), QString("interval until the cone map is ready"));
        QCOMPARE(cancelJobs("Cone map"), 1);
        QTRY_VERIFY_WITH_TIMEOUT(!jobs->busy(), 60000);
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::Cancelled);
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));
        QVERIFY(!scheduler->cancelled(ConeKind::Conservative));
        QVERIFY(!scheduler->cone(ConeKind::Relaxed));
        QVERIFY2(scheduler->ready(), "a cancelled product is settled: nothing is awaited");
        QVERIFY(states.count() >= 2);  // started, cancelled
        QCOMPARE(coneStatusText(*scheduler, Method::Interval, Method::Cone), QString("cone map cancelled — interval shown"));
        QCOMPARE(coneStatusText(*scheduler, Method::Cone, Method::Cone), QString());  // nothing substituted

        // View changes: wheel notches (one merged undo step), an orbit drag, framing, exposure,
        // steps, the light, and undoing some of them.
        scheduler->clearStartedJobs();
        for (int i = 0; i < 5; ++i) {
            OrbitCamera cam = doc->project().render.camera;
            cam.distance *= 0.9;
            doc->setViewWithoutUndo(cam, doc->project().render.light);
            doc->commitView("Zoom", UndoId::Zoom);
            QCoreApplication::processEvents();
        }
        for (int i = 1; i <= 5; ++i) {
            OrbitCamera cam = doc->project().render.camera;
            cam.azimuth += 3 * i;
            cam.elevation = std::min(cam.elevation + 2, 89.0);
            doc->setViewWithoutUndo(cam, doc->project().render.light);
            QCoreApplication::processEvents();
        }
        doc->commitView("Move camera");
        doc->edit("Frame model", [](Project& q) { q.render.camera.panX = q.render.camera.panY = 0.0, q.render.camera.distance = 2.0; });
        doc->setParameter(Param::Exposure, 1.5);
        doc->setParameter(Param::StepsCone, 20);
        doc->setParameter(Param::LightAzimuth, 75.0);
        doc->undoStack()->undo();
        doc->undoStack()->undo();
        QCoreApplication::processEvents();
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({}));
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));

        // Another product's job starting and landing (the environment) does not restart it.
        doc->edit("sky", [](Project& q) {
            q.probe.demoSky = true;
            q.probe.lightCount = 8;
        });
        waitReady();
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::Environment, JobKind::ProbePreview}));
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));

        // A change of the cone map's key (tiling) is a new map: it starts.
        scheduler->clearStartedJobs();
        doc->setParameter(Param::Tiling, 1.0);
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::Normals, JobKind::RelaxedCones}));
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::Running);
        QCOMPARE(cancelJobs("Cone map"), 1);
        QTRY_VERIFY_WITH_TIMEOUT(!jobs->busy(), 60000);
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));

        // Away to a method without cones and back: choosing the cone method asks again.
        scheduler->clearStartedJobs();
        doc->setParameter(Param::Method, double(int(Method::Relief)));
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::NotNeeded);
        doc->setParameter(Param::Method, double(int(Method::ConeSecant)));  // relaxed cones too
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::RelaxedCones}));
        QCOMPARE(cancelJobs("Cone map"), 1);
        QTRY_VERIFY_WITH_TIMEOUT(!jobs->busy(), 60000);
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));

        // Compute: the user asks again; the map lands.
        scheduler->clearStartedJobs();
        scheduler->compute(coneJob(ConeKind::Relaxed));
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::RelaxedCones}));
        waitReady();
        QCOMPARE(scheduler->coneState(ConeKind::Relaxed), ProductState::Ready);
        QVERIFY(scheduler->cone(ConeKind::Relaxed));
        QCOMPARE(scheduler->cone(ConeKind::Relaxed)->key, scene::coneKeys(doc->project()).front());
        QCOMPARE(coneStatusText(*scheduler, Method::Interval, Method::ConeSecant), QString("interval until the cone map is ready"));
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({JobKind::RelaxedCones}));  // and nothing else
    }

    // A cone map that fails (an exported map of another tiling) says why, as the view says it.
    void failedConeMapSaysWhy() {
        waitReady();
        Project p = base();
        p.model.colorPath.clear();
        p.model.conePath = file("cone.exr");  // made without tiling
        p.render.tiling = true;
        p.splitView = false;
        p.render.method = Method::ConeConservative;
        p.probe = ProbeInputs{};
        doc->reset(p, QString());
        waitReady();
        QCOMPARE(scheduler->coneState(ConeKind::Conservative), ProductState::Failed);
        QVERIFY2(scheduler->failure(JobKind::ConservativeCones).contains("non-tiling"),
                 qPrintable(scheduler->failure(JobKind::ConservativeCones)));
        const QString text = coneStatusText(*scheduler, Method::Interval, Method::ConeConservative);
        QVERIFY2(text.startsWith("cone map failed: ") && text.contains("non-tiling") && text.endsWith("interval shown"), qPrintable(text));
        // Not retried by a zoom.
        scheduler->clearStartedJobs();
        OrbitCamera cam = doc->project().render.camera;
        cam.distance *= 0.8;
        doc->setViewWithoutUndo(cam, doc->project().render.light);
        doc->commitView("Zoom", UndoId::Zoom);
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({}));
    }

    // The studio's message for a colour image read as depth names the panel's channel box, not
    // the command line's --channel.
    void channelHintNamesThePanel() {
        waitReady();
        Image colour(16, 16, 3);
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) colour.at(x, y, 0) = x / 15.0f, colour.at(x, y, 1) = 0.5f, colour.at(x, y, 2) = y / 15.0f;
        writeImage(file("colour-as-depth.png"), colour, {PixelFormat::UInt8, {}});
        QSignalSpy failed(scheduler.get(), &Scheduler::requestFailed);
        scheduler->requestModel("open", [&](Project& q) {
            q.model.demo = false;
            q.model.depthPath = file("colour-as-depth.png");
        });
        waitReady();
        QTRY_VERIFY(!scheduler->requestPending());
        QCOMPARE(failed.count(), 1);
        const QString message = failed.at(0).at(0).toString();
        QVERIFY2(message.contains("colour-as-depth.png") && message.contains("Channel box") && !message.contains("--channel"),
                 qPrintable(message));
        QVERIFY(scheduler->failedRequest());
        QCOMPARE(scheduler->failedRequest()->depthPath, file("colour-as-depth.png"));
        QCOMPARE(studioErrorText("x: no depth map given (use --depth, --relief or --demo)"),
                 QString("x: no depth map given (choose one in the Model panel, or use the demo wall)"));
    }

    // A job's thread, and every TBB worker of the parallel loop it runs, are below the GUI
    // thread's priority (nice), so a cone map on every core leaves the view its frames.
    void jobsRunBelowTheGuiThread() {
#ifndef __linux__
        QSKIP("thread nice values are Linux's");
#else
        const int gui = getpriority(PRIO_PROCESS, id_t(::gettid()));
        struct Spy : Progress {
            Progress& inner;
            mutable std::mutex mutex;
            mutable std::set<pid_t> threads;
            mutable int lowest = 100;  // the smallest nice value seen (the highest priority)
            explicit Spy(Progress& p) : inner(p) {}
            void report(double f) override { inner.report(f); }
            bool cancelled() const override {  // polled from every thread of the loop
                const pid_t tid = ::gettid();
                const int nice = getpriority(PRIO_PROCESS, id_t(tid));
                std::lock_guard<std::mutex> lock(mutex);
                threads.insert(tid);
                lowest = std::min(lowest, nice);
                return inner.cancelled();
            }
        };
        std::optional<std::pair<int, int>> seen;  // lowest nice, threads
        const Image depth = wavyDepth(384, 0.09, 0.04);
        jobs->start<std::pair<int, int>>(
            "priority probe",
            [depth](Progress& pr) {
                Spy spy(pr);
                computeConeMap(depth, ConeMapOptions{}, &spy);
                std::lock_guard<std::mutex> lock(spy.mutex);
                return std::pair<int, int>(spy.lowest, int(spy.threads.size()));
            },
            [&](std::pair<int, int> r) { seen = r; });
        QTRY_VERIFY_WITH_TIMEOUT(seen.has_value(), 120000);
        qInfo("GUI thread nice %d; job threads: %d, lowest nice %d", gui, seen->second, seen->first);
        QVERIFY2(seen->first >= std::max(gui, JobManager::backgroundNice),
                 qPrintable(QString("a job thread ran at nice %1 (GUI thread %2)").arg(seen->first).arg(gui)));
        if (QThread::idealThreadCount() > 1)
            QVERIFY2(seen->second >= 2, "the cone map's loop ran on the job's thread and at least one TBB worker");
#endif
    }

    // The user stops a load: the previous model stays and the load is not restarted by later
    // changes of other products.
    void cancelledLoadKeepsThePreviousModel() {
        waitReady();
        const auto previous = scheduler->model();
        QVERIFY(previous);
        doc->edit("big", [&](Project& p) {
            p.model.demo = false;
            p.model.depthPath = file("big.png");
        });
        QVERIFY(jobs->busy());
        jobs->cancelAll();
        QTRY_VERIFY_WITH_TIMEOUT(!jobs->busy(), 60000);
        QVERIFY(scheduler->ready());
        QCOMPARE(scheduler->model(), previous);
        scheduler->clearStartedJobs();
        doc->setParameter(Param::LightCount, 64);  // no source: nothing to build, and no reload
        doc->setParameter(Param::Exposure, 1.0);
        QCOMPARE(jobList(scheduler->startedJobs()), jobList({}));
    }
};

int main(int argc, char** argv) {
    QTemporaryDir cache;  // the cone-map cache of this run only
    qputenv("XDG_CACHE_HOME", cache.path().toLocal8Bit());
    QGuiApplication app(argc, argv);
    SchedulerTest test;
    return QTest::qExec(&test, argc, argv);
}

#include "tst_scheduler.moc"
