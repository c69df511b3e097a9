// `relievo --grab` is a batch mode: it never opens a dialog, it exits 1 as soon as a load
// fails (with the reason on stderr), and it gives up after --grab-timeout. The studio runs as
// a separate process here, as a script would run it.
#include "core/image/ImageIO.hpp"
#include "core/project/Project.hpp"
#include "core/relief/DemoScene.hpp"

#include <QProcess>

#include <sys/stat.h>
#include <QTemporaryDir>
#include <QtTest>

using namespace relievo;

class Grab : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;

    struct Run {
        int exitCode = -1;
        QString err;
        bool finished = false;
    };
    // Generous limit: a hang shows as `finished == false`, whatever the machine's speed.
    Run grab(const QString& project, const QStringList& extra = {}) {
        QProcess p;
        QStringList args{"--grab", tmp.filePath("shot.png")};
        args << extra << project;
        p.start(RELIEVO_STUDIO, args);
        Run r;
        r.finished = p.waitForFinished(300000);
        if (!r.finished) p.kill(), p.waitForFinished();
        r.exitCode = p.exitCode();
        r.err = QString::fromLocal8Bit(p.readAllStandardError());
        return r;
    }
    QString demoFiles() {
        const DemoScene demo = makeDemoScene(64);
        const QString depth = tmp.filePath("depth.png");
        writeImage(depth.toStdString(), demo.depth, {PixelFormat::UInt16, {}});
        return depth;
    }

private slots:
    void missingColourMapFailsWithoutADialog() {
        Project p;
        p.model.demo = false;
        p.model.depthPath = demoFiles().toStdString();
        p.model.colorPath = tmp.filePath("gone.png").toStdString();
        const QString file = tmp.filePath("missing.relievo");
        saveProjectFile(p, file.toStdString());
        const Run r = grab(file, {"--grab-timeout", "600"});
        QVERIFY2(r.finished, "relievo --grab returned");
        QCOMPARE(r.exitCode, 1);
        QVERIFY2(r.err.contains("gone.png") && r.err.contains("not found"), qPrintable(r.err));
        QVERIFY(!QFile::exists(tmp.filePath("shot.png")));
    }

    // A depth map that exists but cannot be decoded: the load job fails, and the run ends then,
    // not when the timeout passes (the timeout here is far longer than the test's patience).
    void failedLoadEndsTheRunAtOnce() {
        const QString bad = tmp.filePath("damaged.png");
        QFile f(bad);
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("\x89PNG\r\n\x1a\n this is not a PNG body");
        f.close();
        Project p;
        p.model.demo = false;
        p.model.depthPath = bad.toStdString();
        const QString file = tmp.filePath("damaged.relievo");
        saveProjectFile(p, file.toStdString());
        const Run r = grab(file, {"--grab-timeout", "3600"});
        QVERIFY2(r.finished, "relievo --grab returned");
        QCOMPARE(r.exitCode, 1);
        QVERIFY2(r.err.contains("damaged.png"), qPrintable(r.err));
        // Ended by the failure itself (the old studio waited out its timeout, then said so).
        QVERIFY2(r.err.contains("giving up after the error above"), qPrintable(r.err));
        QVERIFY2(!r.err.contains("not ready within") && !r.err.contains("in time"), qPrintable(r.err));
    }

    // A named pipe where the light set should be: refused by the input gate before anything
    // opens it (it used to block the load for ever), in the studio and in the CLI alike.
    void fifoLightSetIsRefused() {
        const QString fifo = tmp.filePath("lights.json");
        QVERIFY(::mkfifo(fifo.toLocal8Bit().constData(), 0600) == 0);
        Project p;
        p.render.lighting = LightingMode::LightSet;
        p.probe.lightSetPath = fifo.toStdString();
        const QString file = tmp.filePath("fifo.relievo");
        saveProjectFile(p, file.toStdString());
        const Run r = grab(file, {"--grab-timeout", "3600"});
        QVERIFY2(r.finished, "relievo --grab returned");
        QCOMPARE(r.exitCode, 1);
        QVERIFY2(r.err.contains("lights.json") && r.err.contains("named pipe"), qPrintable(r.err));
    }

    void timeoutIsHonoured() {
        // A 4096² depth map cannot load in a millisecond: the timeout message, exit 1.
        Image big(4096, 4096, 1, 0.5f);
        const QString depth = tmp.filePath("big.exr");
        writeImage(depth.toStdString(), big, {PixelFormat::Half, {}});
        Project p;
        p.model.demo = false;
        p.model.depthPath = depth.toStdString();
        const QString file = tmp.filePath("big.relievo");
        saveProjectFile(p, file.toStdString());
        const Run r = grab(file, {"--grab-timeout", "0.001"});
        QVERIFY(r.finished);
        QCOMPARE(r.exitCode, 1);
        QVERIFY2(r.err.contains("not ready within"), qPrintable(r.err));
        const Run bad = grab(file, {"--grab-timeout", "soon"});
        QCOMPARE(bad.exitCode, 2);
        QVERIFY(bad.err.contains("--grab-timeout"));
    }

    // The pixel budget holds in the studio too, and says how to raise it; raised, the map loads.
    void pixelBudgetIsAStudioOption() {
        Project p;
        p.model.demo = false;
        p.model.depthPath = demoFiles().toStdString();  // 64 x 64
        const QString file = tmp.filePath("budget.relievo");
        saveProjectFile(p, file.toStdString());
        const Run refused = grab(file, {"--max-pixels", "1000"});
        QVERIFY(refused.finished);
        QCOMPARE(refused.exitCode, 1);
        QVERIFY2(refused.err.contains("pixel budget of 1000") && refused.err.contains("relievo --max-pixels"),
                 qPrintable(refused.err));
        const Run loaded = grab(file, {"--max-pixels", "4096"});
        QVERIFY2(loaded.exitCode == 0, qPrintable(loaded.err));
        QCOMPARE(grab(file, {"--max-pixels", "lots"}).exitCode, 2);
    }

    // An image on the command line is opened as the depth map.
    void depthImageOnTheCommandLine() {
        QFile::remove(tmp.filePath("shot.png"));
        const Run r = grab(demoFiles());
        QVERIFY(r.finished);
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        QVERIFY(!QImage(tmp.filePath("shot.png")).isNull());
        const Run missing = grab(tmp.filePath("nowhere.png"));
        QCOMPARE(missing.exitCode, 1);
        QVERIFY2(missing.err.contains("nowhere.png"), qPrintable(missing.err));
        const Run badInterval = grab(demoFiles(), {"--autosave-interval", "often"});
        QCOMPARE(badInterval.exitCode, 2);
        QVERIFY2(badInterval.err.contains("--autosave-interval"), qPrintable(badInterval.err));
    }

    void goodProjectIsGrabbed() {
        Project p;
        p.model.demo = false;
        p.model.depthPath = demoFiles().toStdString();
        const QString file = tmp.filePath("good.relievo");
        saveProjectFile(p, file.toStdString());
        const Run r = grab(file);
        QVERIFY(r.finished);
        QVERIFY2(r.exitCode == 0, qPrintable(r.err));
        const QImage shot(tmp.filePath("shot.png"));
        QVERIFY(!shot.isNull());
        QVERIFY(shot.width() > 200 && shot.height() > 200);
    }
};

QTEST_GUILESS_MAIN(Grab)
#include "tst_grab.moc"
