// Progressive light-set frames in the studio's view (docs/ARCHITECTURE.md, "Progressive
// frames"): with a probe of 1024 lights, the GUI thread is never blocked while the view renders
// to completion, while the camera is dragged and while the light count is edited (the one
// wall-clock check: a 20 ms watchdog timer must never see a gap of 200 ms); the view reports its
// progress until every light is in; and the finished picture is the one-pass render of
// `relievo-cli render --project` within llvmpipe's rounding (as tst_parity).
//
// Shader compilation is once per program and session (GLSL link plus llvmpipe's JIT of each
// state variant); the first picture is drawn before the watchdog starts.
#include "StudioTestMain.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/project/Parameters.hpp"
#include "core/project/Project.hpp"
#include "core/relief/DemoScene.hpp"
#include "ui/Document.hpp"
#include "ui/JobManager.hpp"
#include "ui/Scheduler.hpp"
#include "ui/Viewport.hpp"
#include "ImageDifference.hpp"
#include "WavyDepth.hpp"

#include <QApplication>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTimer>
#include <QRegularExpression>
#include <QWheelEvent>
#include <QtTest>

#include <algorithm>
#include <cmath>
#include <memory>

using namespace relievo;
using namespace relievo::ui;

namespace {

// 64 x 32 lat-long HDR probe: a small, very bright sun high in the sky, a blue sky gradient and
// a dark ground. The sun is the strongest of the median cut's lights by far.
Image sunProbe() {
    const int w = 64, h = 32;
    Image p(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v = (y + 0.5) / h;  // 0 = zenith
            const bool sun = std::abs(x - 20) <= 1 && std::abs(y - 9) <= 1;
            const double sky = v < 0.5 ? 1.0 - v : 0.08;
            p.at(x, y, 0) = float(sun ? 3000.0 : 0.35 * sky);
            p.at(x, y, 1) = float(sun ? 2600.0 : 0.5 * sky);
            p.at(x, y, 2) = float(sun ? 2000.0 : 0.9 * sky);
        }
    return p;
}

// Measures the longest time the GUI thread went without serving a 20 ms timer.
class Watchdog : public QObject {
public:
    Watchdog() {
        timer_.setInterval(20);
        connect(&timer_, &QTimer::timeout, this, [this] { tick(); });
    }
    void start() {
        worst_ = 0;
        clock_.start();
        last_ = 0;
        timer_.start();
    }
    qint64 stop() {
        tick();
        timer_.stop();
        return worst_;
    }

private:
    void tick() {
        const qint64 now = clock_.elapsed();
        worst_ = std::max(worst_, now - last_);
        last_ = now;
    }
    QTimer timer_;
    QElapsedTimer clock_;
    qint64 last_ = 0, worst_ = 0;
};

constexpr qint64 maxGapMs = 200;

}  // namespace

class Progressive : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;
    std::unique_ptr<Document> doc;
    std::unique_ptr<JobManager> jobs;
    std::unique_ptr<Scheduler> scheduler;
    std::unique_ptr<Viewport> view;
    Watchdog watchdog;
    // Progress seen by frameRendered, for the current picture.
    int lowestDone = 0, highestDone = 0, lastTotal = 0, partialFrames = 0, lastDone = 0, lastSlices = 0;
    bool decreased = false;

    void waitJobs() { QTRY_VERIFY_WITH_TIMEOUT(scheduler->ready() && !jobs->busy(), 60000); }
    void resetProgress() {
        lowestDone = 1 << 30;
        highestDone = 0;
        lastTotal = 0;
        partialFrames = 0;
        lastDone = lastSlices = 0;
        decreased = false;
    }
    // Waits (turning the event loop) until the view shows the complete picture.
    void waitComplete() { QTRY_VERIFY_WITH_TIMEOUT(view->refined(), 180000); }

private slots:
    void initTestCase() {
        QStandardPaths::setTestModeEnabled(true);
        const DemoScene demo = makeDemoScene(128);
        Image srgb = demo.color;
        for (float& v : srgb.pixels) v = linearToSrgb(v);
        writeImage(tmp.filePath("depth.png").toStdString(), demo.depth, {PixelFormat::UInt16, {}});
        writeImage(tmp.filePath("color.png").toStdString(), srgb, {PixelFormat::UInt8, {}});
        writeImage(tmp.filePath("probe.exr").toStdString(), sunProbe(), {PixelFormat::Float, {}});

        doc = std::make_unique<Document>();
        jobs = std::make_unique<JobManager>();
        scheduler = std::make_unique<Scheduler>(doc.get(), jobs.get());
        view = std::make_unique<Viewport>(doc.get(), scheduler.get());
        connect(view.get(), &Viewport::frameRendered, this, [this] {
            if (view->lightsTotal() == 0) return;
            if (view->lightsTotal() != lastTotal) resetProgress();
            lastTotal = view->lightsTotal();
            // Within one picture (its slices counting up), the lights shown only grow.
            if (view->slicesOfPicture() > lastSlices && view->lightsDone() < lastDone) decreased = true;
            lastSlices = view->slicesOfPicture();
            lastDone = view->lightsDone();
            lowestDone = std::min(lowestDone, view->lightsDone());
            highestDone = std::max(highestDone, view->lightsDone());
            if (view->lightsDone() < view->lightsTotal()) ++partialFrames;
        });
        view->resize(320, 240);
        view->show();
        QVERIFY(QTest::qWaitForWindowExposed(view.get()));
        QVERIFY2(!view->glRenderer().isEmpty(), "the viewport has a GL 4.5 context");

        Project p;
        p.model.demo = false;
        p.model.depthPath = tmp.filePath("depth.png").toStdString();
        p.model.colorPath = tmp.filePath("color.png").toStdString();
        p.render.method = Method::Relief;
        p.render.camera = {35.0, 50.0, 1.6, 45.0, 0.0, 0.0};
        p.render.lighting = LightingMode::LightSet;
        p.render.exposure = -1.0f;
        p.probe.probePath = tmp.filePath("probe.exr").toStdString();
        p.probe.lightCount = 16;  // the warm-up picture: compiles the programs and their variants
        doc->reset(p, QString());
        waitJobs();
        const QImage first = view->grabRefined();
        QVERIFY(!first.isNull());
        QVERIFY(view->refined());
        QCOMPARE(view->lightsTotal(), 16);
        // A picture that does not fit one paint, so that its preview and chunks compile their
        // llvmpipe variants here, before any watchdog (a scene now goes in over several paints,
        // so the first picture above no longer draws a preview).
        doc->setParameter(Param::LightCount, 256);
        waitJobs();
        waitComplete();
    }
    void cleanupTestCase() {
        view.reset();
        scheduler.reset();
        jobs.reset();
        doc.reset();
    }

    // 1024 lights: the environment job lands, the view refines slice by slice to the complete
    // picture, never blocking the GUI thread, and its progress grows to every light.
    void rendersToCompletionWithoutBlocking() {
        resetProgress();
        watchdog.start();
        doc->setParameter(Param::LightCount, 1024);
        waitJobs();
        QCOMPARE(scheduler->environment()->environment.lights->lights.size(), std::size_t(1024));
        waitComplete();
        const qint64 gap = watchdog.stop();
        qInfo("1024 lights at 320x240: %d slices, worst GUI-thread gap %lld ms", view->slicesOfPicture(), gap);
        QVERIFY2(gap < maxGapMs, qPrintable(QString("the GUI thread was blocked for %1 ms").arg(gap)));
        QCOMPARE(view->lightsTotal(), 1024);
        QCOMPARE(view->lightsDone(), 1024);
        QCOMPARE(view->refineFraction(), 1.0);
        QVERIFY2(view->slicesOfPicture() > 1, "a 1024-light picture takes more than one slice here");
        QVERIFY2(partialFrames > 0 && lowestDone < 1024, "partial progress was shown before the end");
        QVERIFY(!decreased);
        QVERIFY2(view->overlayText().contains("complete"), qPrintable(view->overlayText()));
    }

    // A picture drawn in one paint reports its frame time, also after a repaint that had no GL
    // work left to do (a grab, an exposure change): it used to read "0.0 ms per frame".
    void onePaintPictureKeepsItsFrameTime() {
        const int before = doc->project().probe.lightCount;
        doc->setParameter(Param::LightCount, 8);
        waitJobs();
        QVERIFY(!view->grabRefined().isNull());  // the whole picture in one paint
        QVERIFY(!view->grabRefined().isNull());  // a repaint of the finished picture
        const QRegularExpressionMatch m = QRegularExpression("([0-9.]+) ms per frame").match(view->overlayText());
        QVERIFY2(m.hasMatch(), qPrintable(view->overlayText()));
        QVERIFY2(m.captured(1).toDouble() > 0.0, qPrintable(view->overlayText()));
        doc->setParameter(Param::LightCount, before);  // the next cases need pictures of many paints
        waitJobs();
        waitComplete();
    }

    // The finished picture is the one-pass render of the same project.
    void finishedPictureIsTheOnePassRender() {
        QVERIFY(view->refined());
        const QImage shown = view->grabRefined();  // complete already: only shown again
        QVERIFY(!shown.isNull());
        const QString file = tmp.filePath("progressive.relievo");
        saveProjectFile(doc->project(), file.toStdString());
        const QString out = tmp.filePath("one-pass.png");
        QProcess cli;
        cli.start(RELIEVO_CLI, {"render", "--project", file, "--size", QString("%1x%2").arg(shown.width()).arg(shown.height()), "-o", out});
        QVERIFY(cli.waitForFinished(300000));
        QVERIFY2(cli.exitCode() == 0, cli.readAllStandardError().constData());
        const QImage batch(out);
        QVERIFY(!batch.isNull());
        QCOMPARE(batch.size(), shown.size());
        const test::ImageDifference d = test::imageDifference(batch, shown, 3);
        qInfo("progressive vs one-pass: %.4f%% of pixels differ by more than 3/255 (worst %d)", 100.0 * d.share, d.worst);
        QVERIFY2(d.share < 0.001, qPrintable(QString("%1% of pixels differ (worst %2)").arg(100.0 * d.share).arg(d.worst)));
        // And the picture is not trivially equal: the relief is lit (not the background alone).
        const QRgb corner = shown.pixel(0, 0);
        int lit = 0;
        for (int y = 0; y < shown.height(); ++y)
            for (int x = 0; x < shown.width(); ++x) lit += shown.pixel(x, y) != corner ? 1 : 0;
        QVERIFY(lit > shown.width() * shown.height() / 4);
    }

    // A camera drag with the mouse: every move shows the cheap preview at once, and after the
    // drag the view refines to the complete picture again, the GUI thread answering throughout.
    void cameraDragNeverBlocks() {
        int frames = 0, previews = 0;
        QObject scope;
        connect(view.get(), &Viewport::frameRendered, &scope, [&] {
            ++frames;
            if (!view->refined() && view->overlayText().contains("preview")) ++previews;
        });
        const double azimuth = doc->project().render.camera.azimuth;
        watchdog.start();
        const QPoint c = view->rect().center();
        QTest::mousePress(view.get(), Qt::LeftButton, {}, c);
        for (int i = 1; i <= 8; ++i) {
            const QPointF at(c + QPoint(6 * i, 2 * i));
            QMouseEvent move(QEvent::MouseMove, at, view->mapToGlobal(at), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
            QApplication::sendEvent(view.get(), &move);
            QTest::qWait(30);  // a hand moves the mouse over time; the event loop turns meanwhile
        }
        QTest::mouseRelease(view.get(), Qt::LeftButton, {}, c + QPoint(48, 16));
        QVERIFY(std::fabs(doc->project().render.camera.azimuth - (azimuth - 48 * 0.4)) < 1e-9);
        QVERIFY2(previews > 0, "the drag showed the preview");
        waitComplete();
        const qint64 gap = watchdog.stop();
        qInfo("camera drag and refinement: %d frames, worst GUI-thread gap %lld ms", frames, gap);
        QVERIFY2(gap < maxGapMs, qPrintable(QString("the GUI thread was blocked for %1 ms").arg(gap)));
        QVERIFY(frames >= 8);
        QCOMPARE(view->lightsDone(), 1024);
    }

    // Editing the light count as the spin box does (one parameter edit per step): each step
    // restarts the picture with the new set, without blocking; the last one completes.
    void lightCountEditsNeverBlock() {
        watchdog.start();
        for (int n : {900, 700, 512}) {
            doc->setParameter(Param::LightCount, n);
            QTest::qWait(60);
        }
        waitJobs();
        QTRY_COMPARE_WITH_TIMEOUT(view->lightsTotal(), 512, 60000);
        resetProgress();
        waitComplete();
        const qint64 gap = watchdog.stop();
        qInfo("light-count edits and refinement: worst GUI-thread gap %lld ms", gap);
        QVERIFY2(gap < maxGapMs, qPrintable(QString("the GUI thread was blocked for %1 ms").arg(gap)));
        QCOMPARE(view->lightsTotal(), 512);
        QCOMPARE(view->lightsDone(), 512);
        QVERIFY(view->overlayText().contains("complete"));
    }

    // A 2048² map and colour go into the view without blocking the GUI thread while they are
    // read, uploaded with their mip levels and the maxmip pyramid, and drawn (the view puts a scene in over as many
    // paints as it needs; 4096² maps are measured by hand, docs/BENCHMARKS.md).
    void bigMapLoadsWithoutBlocking() {
        writeImage(tmp.filePath("big.png").toStdString(), test::wavyDepth(2048, 2048, 0.013, 0.011), {PixelFormat::UInt16, {}});
        // With a colour map, as the warm-up scene: a scene without one is another state for
        // llvmpipe, whose first frame compiles a shader variant (about 0.25 s here).
        Image color(2048, 2048, 3);
        for (int y = 0; y < 2048; ++y)
            for (int x = 0; x < 2048; ++x)
                for (int c = 0; c < 3; ++c) color.at(x, y, c) = float(((x >> 6) + (y >> 6) + c) % 3) * 0.4f + 0.1f;
        writeImage(tmp.filePath("big_color.png").toStdString(), color, {PixelFormat::UInt8, {}});
        Project p = doc->project();
        p.model.depthPath = tmp.filePath("big.png").toStdString();
        p.model.colorPath = tmp.filePath("big_color.png").toStdString();
        p.render.lighting = LightingMode::PointLight;
        p.render.method = Method::Relief;
        watchdog.start();
        doc->reset(p, QString());
        waitJobs();
        waitComplete();  // refined() waits for the upload too: it is timed
        const qint64 gap = watchdog.stop();
        qInfo("2048² map read, uploaded and drawn: worst GUI-thread gap %lld ms", gap);
        QVERIFY2(gap < maxGapMs, qPrintable(QString("the GUI thread was blocked for %1 ms").arg(gap)));
        QVERIFY(!view->grabRefined().isNull());  // the map's picture, complete
    }

    // Cancel, then zoom (issue 10): the cancelled cone map is not started again by wheel notches
    // on the view, and the overlay says that interval mapping is shown instead.
    void cancelledConeMapStaysCancelledThroughZooms() {
        // A 512² model: its cone map takes long enough to be cancelled while it runs.
        writeImage(tmp.filePath("cones.png").toStdString(), test::wavyDepth(512, 512, 0.07, 0.05), {PixelFormat::UInt16, {}});
        Project p = doc->project();
        p.model.depthPath = tmp.filePath("cones.png").toStdString();
        p.model.colorPath.clear();
        p.render.lighting = LightingMode::PointLight;
        p.render.method = Method::Relief;
        doc->reset(p, QString());
        waitJobs();
        scheduler->clearStartedJobs();
        doc->setParameter(Param::Method, double(int(Method::Cone)));
        QCOMPARE(scheduler->startedJobs().size(), std::size_t(1));
        int cancelled = 0;
        for (const auto& [id, job] : jobs->jobs())
            if (job.name.startsWith("Cone map")) jobs->cancel(id), ++cancelled;
        QCOMPARE(cancelled, 1);
        QTRY_VERIFY_WITH_TIMEOUT(!jobs->busy(), 60000);
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));
        scheduler->clearStartedJobs();
        const double distance = doc->project().render.camera.distance;
        for (int i = 0; i < 5; ++i) {
            const QPointF at = QPointF(view->rect().center());
            QWheelEvent wheel(at, view->mapToGlobal(at), QPoint(), QPoint(0, 120), Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
            QApplication::sendEvent(view.get(), &wheel);
            QTest::qWait(20);
        }
        waitComplete();
        QVERIFY2(doc->project().render.camera.distance < distance * 0.6, "the wheel zoomed in");
        QVERIFY2(scheduler->startedJobs().empty(), "a wheel zoom started a job");
        QVERIFY(scheduler->cancelled(ConeKind::Relaxed));
        QVERIFY(view->showingSubstitute());
        QVERIFY2(view->overlayText().contains("cone map cancelled — interval shown"), qPrintable(view->overlayText()));
    }
};

int main(int argc, char** argv) { return relievo::testing::studioTestMain<Progressive>(argc, argv, "relievo-progressive"); }

#include "tst_progressive.moc"
