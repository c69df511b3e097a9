// Crash recovery. In process: the recovery copy is written only when there is new unsaved work,
// removed when the work is saved or the session ends, and a live session's copy is nobody
// else's. As a user meets it: the real studio (a separate process) opens a depth map, is killed
// (SIGKILL) once its copy is written, and the next studio restores the work.
#include "core/image/ImageIO.hpp"
#include "core/project/Project.hpp"
#include "core/relief/DemoScene.hpp"
#include "ui/Autosave.hpp"
#include "ui/Document.hpp"

#include <QDir>
#include <QFileInfo>
#include <QProcess>
#include <QSignalSpy>
#include <QSysInfo>
#include <QTemporaryDir>
#include <QtTest>

using namespace relievo;
using namespace relievo::ui;

class AutosaveTest : public QObject {
    Q_OBJECT
    QTemporaryDir tmp;

    QString folder(const QString& name) { return tmp.filePath(name); }
    static QStringList copies(const QString& dir) { return QDir(dir).entryList({"*.relievo"}, QDir::Files, QDir::Name); }

    // The studio with its recovery folder, settings and data of this test only.
    void startStudio(QProcess& p, const QString& recovery, const QStringList& args) {
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        env.insert("RELIEVO_RECOVERY_DIR", recovery);
        env.insert("XDG_CONFIG_HOME", folder("config"));
        env.insert("XDG_DATA_HOME", folder("data"));
        p.setProcessEnvironment(env);
        p.start(RELIEVO_STUDIO, args);
        QVERIFY2(p.waitForStarted(30000), qPrintable(p.errorString()));
    }
    static QString output(QProcess& p) {
        return QString::fromLocal8Bit(p.readAllStandardOutput()) + QString::fromLocal8Bit(p.readAllStandardError());
    }

private slots:
    void copyIsWrittenOnlyForNewUnsavedWork() {
        const QString dir = folder("in-process");
        Document doc;
        Autosave autosave(&doc, dir);
        QVERIFY2(autosave.start(60 * 60 * 1000), qPrintable(autosave.errorString()));  // saveNow() by hand below
        QVERIFY(QFileInfo::exists(dir));
        QSignalSpy written(&autosave, &Autosave::written);
        QVERIFY(autosave.saveNow());
        QCOMPARE(written.count(), 0);  // nothing unsaved: no copy
        QVERIFY(copies(dir).isEmpty());

        doc.edit("exposure", [](Project& p) { p.render.exposure = 1.5f; });
        QVERIFY(autosave.saveNow());
        QCOMPARE(written.count(), 1);
        QCOMPARE(copies(dir), QStringList{QFileInfo(autosave.recoveryFile()).fileName()});
        QCOMPARE(loadProjectFile(autosave.recoveryFile().toStdString()).render.exposure, 1.5f);
        QVERIFY(autosave.saveNow());
        QCOMPARE(written.count(), 1);  // no change since: not written again

        doc.edit("more exposure", [](Project& p) { p.render.exposure = 2.0f; });
        QVERIFY(autosave.saveNow());
        QCOMPARE(written.count(), 2);
        QCOMPARE(loadProjectFile(autosave.recoveryFile().toStdString()).render.exposure, 2.0f);
        const QString id = QFileInfo(autosave.recoveryFile()).completeBaseName();
        QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden, QDir::Name),
                 (QStringList{id + ".document", id + ".lock", id + ".relievo"}));  // no temporary file left beside them

        // Undone back to the saved state: nothing to recover.
        doc.undoStack()->undo();
        doc.undoStack()->undo();
        QVERIFY(!doc.isModified());
        QVERIFY(copies(dir).isEmpty());

        doc.edit("again", [](Project& p) { p.render.exposure = 3.0f; });
        QVERIFY(autosave.saveNow());
        QCOMPARE(copies(dir).size(), 1);
        doc.markSaved(folder("saved.relievo"));  // what a successful save does
        QVERIFY(copies(dir).isEmpty());

        doc.edit("after the save", [](Project& p) { p.render.exposure = 4.0f; });
        QVERIFY(autosave.saveNow());
        QCOMPARE(copies(dir).size(), 1);
        autosave.stop();  // a clean end
        QVERIFY(copies(dir).isEmpty());
        QVERIFY2(QDir(dir).entryList(QDir::Files).isEmpty(), "no lock is left either");
    }

    // Two sessions in one folder: neither claims the other's copy while it runs; once it has
    // ended without cleaning up (its lock left behind by a crash), it is an orphan.
    void aLiveSessionsCopyIsNotAnOrphan() {
        const QString dir = folder("two-sessions");
        Document a, b;
        auto first = std::make_unique<Autosave>(&a, dir);
        QVERIFY(first->start());
        a.edit("work", [](Project& p) { p.render.steps.linear = 33; });
        QVERIFY(first->saveNow());
        Autosave second(&b, dir);
        QVERIFY(second.start());
        QVERIFY(second.claimOrphans().empty());
        const QString copy = first->recoveryFile();
        // What a crash leaves: the copy and a lock of this host naming a process that is gone.
        const QString lock = QString(copy).replace(".relievo", ".lock");
        QFile::copy(copy, copy + ".keep");
        first.reset();  // a clean end removes both...
        QVERIFY(!QFile::exists(copy) && !QFile::exists(lock));
        QVERIFY(QFile::rename(copy + ".keep", copy));  // ...so put back what a crash would leave
        QFile stale(lock);
        QVERIFY(stale.open(QIODevice::WriteOnly));
        stale.write("2147483646\nrelievo\n" + QSysInfo::machineHostName().toUtf8() + "\n");
        stale.close();
        const auto orphans = second.claimOrphans();
        QCOMPARE(int(orphans.size()), 1);
        QCOMPARE(orphans[0].file, copy);
        QCOMPARE(second.load(orphans[0]).render.steps.linear, 33);
        second.discard(orphans[0]);
        QVERIFY(!QFile::exists(copy));
        QVERIFY(second.claimOrphans().empty());
    }

    // The studio, killed with unsaved work, gives it back at the next start.
    void killedStudioIsRestored() {
        const QString recovery = folder("recovery");
        const QString depth = folder("wall depth.png");
        writeImage(depth.toStdString(), makeDemoScene(64).depth, {PixelFormat::UInt16, {}});

        // 1. A session opens a depth map (an edit it has not saved) and autosaves it.
        QProcess first;
        startStudio(first, recovery, {"--autosave-interval", "0.3", depth});
        QTRY_VERIFY_WITH_TIMEOUT(copies(recovery).size() == 1 || first.state() != QProcess::Running, 40000);
        QVERIFY2(first.state() == QProcess::Running, qPrintable(output(first)));
        const QString copy = recovery + "/" + copies(recovery).first();
        const Project saved = loadProjectFile(copy.toStdString());
        QVERIFY(!saved.model.demo);
        QCOMPARE(QString::fromStdString(saved.model.depthPath), QFileInfo(depth).absoluteFilePath());
        {
            Document doc;
            Autosave probe(&doc, recovery);
            QVERIFY2(probe.claimOrphans().empty(), "a running studio's copy is not an orphan");
        }
        first.kill();  // SIGKILL: no chance to clean up
        QVERIFY(first.waitForFinished(30000));
        QCOMPARE(first.exitStatus(), QProcess::CrashExit);
        QVERIFY(QFile::exists(copy));

        // 2. A batch run restores it without asking and shows it; it leaves the copy for a
        //    session that will keep the work.
        QProcess batch;
        const QString shot = folder("restored.png");
        startStudio(batch, recovery, {"--restore-recovery", "--grab", shot, "--grab-timeout", "120"});
        QVERIFY(batch.waitForFinished(150000));
        const QString said = output(batch);
        QVERIFY2(batch.exitStatus() == QProcess::NormalExit && batch.exitCode() == 0, qPrintable(said));
        QVERIFY2(said.contains("Restored the unsaved work") && said.contains(copy), qPrintable(said));
        QVERIFY(!QImage(shot).isNull());
        QVERIFY(QFile::exists(copy));

        // 3. The next session restores it into its own document: its own copy (another session's
        //    file) holds the depth map it never opened itself, and the old copy is gone.
        QProcess next;
        startStudio(next, recovery, {"--restore-recovery", "--autosave-interval", "0.3"});
        QTRY_VERIFY_WITH_TIMEOUT((!QFile::exists(copy) && copies(recovery).size() == 1) || next.state() != QProcess::Running, 40000);
        QVERIFY2(next.state() == QProcess::Running, qPrintable(output(next)));
        const QString adopted = recovery + "/" + copies(recovery).first();
        QVERIFY(adopted != copy);
        const Project restored = loadProjectFile(adopted.toStdString());
        QVERIFY(!restored.model.demo);
        QCOMPARE(QString::fromStdString(restored.model.depthPath), QFileInfo(depth).absoluteFilePath());
        QVERIFY2(restored == saved, "the restored document is the killed session's, field by field");
        next.kill();
        QVERIFY(next.waitForFinished(30000));

        // 4. Without the flag, a batch run asks nothing and leaves the orphan alone.
        QProcess quiet;
        startStudio(quiet, recovery, {"--grab", folder("quiet.png"), depth});
        QVERIFY(quiet.waitForFinished(150000));
        QVERIFY2(quiet.exitCode() == 0, qPrintable(output(quiet)));
        QVERIFY(QFile::exists(adopted));
    }
};

QTEST_GUILESS_MAIN(AutosaveTest)
#include "tst_autosave.moc"
