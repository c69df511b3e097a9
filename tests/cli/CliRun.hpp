#pragma once
// Runs relievo-cli (RELIEVO_CLI, the built program) as a separate process in a folder, and the
// checks its suites share: success, and a refusal that names the problem and writes nothing.
#include <QDir>
#include <QProcess>
#include <QString>
#include <QStringList>
#include <QtTest>

namespace relievo::testing {

inline constexpr int cliTimeoutMs = 60000;

struct CliRun {
    QString command, out, err;
    bool finished = false;
    int exitCode = -1;
    QString context() const { return "relievo-cli " + command + "\nstdout:\n" + out + "\nstderr:\n" + err; }
};

inline CliRun runCli(const QStringList& args, const QString& dir) {
    QProcess p;
    p.setWorkingDirectory(dir);
    CliRun r;
    r.command = args.join(' ');
    p.start(QStringLiteral(RELIEVO_CLI), args);
    if (!p.waitForStarted(cliTimeoutMs)) return r;
    r.finished = p.waitForFinished(cliTimeoutMs) && p.exitStatus() == QProcess::NormalExit;
    if (!r.finished) p.kill(), p.waitForFinished(5000);
    r.exitCode = p.exitCode();
    r.out = QString::fromLocal8Bit(p.readAllStandardOutput());
    r.err = QString::fromLocal8Bit(p.readAllStandardError());
    return r;
}

inline void checkSuccess(const CliRun& r) { QVERIFY2(r.finished && r.exitCode == 0, qPrintable(r.context())); }

// Non-zero exit, an error line holding `wanted` (alternatives separated by '|'), and the
// folder holds no file but `keep`.
inline void checkRefusal(const CliRun& r, const QString& dir, const QString& wanted, const QStringList& keep = {}) {
    QVERIFY2(r.finished, qPrintable("no exit: " + r.context()));
    QVERIFY2(r.exitCode != 0, qPrintable(r.context()));
    QVERIFY2(r.err.contains("relievo-cli: error:"), qPrintable(r.context()));
    bool found = false;
    for (const QString& w : wanted.split('|')) found = found || r.err.contains(w, Qt::CaseInsensitive);
    QVERIFY2(found, qPrintable("the error lacks '" + wanted + "': " + r.context()));
    const QStringList left = QDir(dir).entryList(QDir::Files | QDir::Hidden | QDir::System);
    QVERIFY2(left == keep, qPrintable("left behind: " + left.join(", ") + "\n" + r.context()));
}

}  // namespace relievo::testing
