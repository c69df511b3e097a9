// relievo-cli's inputs and outputs (issue 9, docs/LIMITS.md): every loader goes through one gate
// (a regular file, named in every message: no pipe blocks, no folder gives a library's text), a
// light set's numbers are finite, the pixel budget is checked from the header, out-of-memory is
// one line naming the file, and outputs are all or nothing: a failing run leaves every file
// that was there before as it was, whatever the length of the names.
//
// RELIEVO_CLI_UNDER_TEST=/path/to/relievo-cli runs the suite against another build (an older
// one fails these cases).
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include "HandMadePng.hpp"

#include <QtTest>

#include <QByteArray>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>

#include <cstdint>
#include <limits>
#include <random>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

using namespace relievo;

namespace {

constexpr int kTimeoutMs = 60000;  // a hang (the old FIFO case) fails after this
const QString kErrorPrefix = QStringLiteral("relievo-cli: error:");

QString cliPath() {
    const QByteArray other = qgetenv("RELIEVO_CLI_UNDER_TEST");
    return other.isEmpty() ? QStringLiteral(RELIEVO_CLI) : QString::fromLocal8Bit(other);
}


Image noiseImage(int width, int height, unsigned seed) {
    Image img(width, height, 1);
    std::minstd_rand rng(seed);
    for (float& v : img.pixels) v = float(rng() % 256u) / 255.0f;
    return img;
}

// An image's width, or -1 when it is missing or not an image (never an exception in a test).
int widthOf(const QString& path) {
    try {
        return probeImage(path.toStdString()).width;
    } catch (const std::exception&) {
        return -1;
    }
}

QByteArray readAll(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray("<missing>");
}

void writeBytes(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    QVERIFY2(f.open(QIODevice::WriteOnly | QIODevice::Truncate), qPrintable(path));
    QCOMPARE(f.write(bytes), qint64(bytes.size()));
}

struct Limits {
    rlim_t fileSize = RLIM_INFINITY;     // RLIMIT_FSIZE: writes past it fail with EFBIG
    rlim_t addressSpace = RLIM_INFINITY;  // RLIMIT_AS: allocations past it fail
};

struct Run {
    QString command;
    bool finished = false;
    int exitCode = -1;
    QProcess::ExitStatus exitStatus = QProcess::CrashExit;
    QString out, err;
    QStringList errorLines() const {
        QStringList lines;
        for (const QString& line : err.split('\n'))
            if (line.startsWith(kErrorPrefix)) lines << line;
        return lines;
    }
    QString context() const { return "relievo-cli " + command + "\nstdout:\n" + out + "\nstderr:\n" + err; }
};

Run runCli(const QStringList& args, const QString& dir, Limits limits = {}) {
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    if (!env.contains("GALLIUM_DRIVER")) env.insert("GALLIUM_DRIVER", "llvmpipe");
    env.insert("MESA_SHADER_CACHE_DISABLE", "true");  // no cache writes under a file size limit
    p.setProcessEnvironment(env);
    p.setWorkingDirectory(dir);
    // Runs in the child between fork and exec: only async-signal-safe calls.
    p.setChildProcessModifier([limits] {
        if (limits.fileSize != RLIM_INFINITY) {
            ::signal(SIGXFSZ, SIG_IGN);  // an ignored signal stays ignored across exec: write() fails instead
            const rlimit r{limits.fileSize, limits.fileSize};
            ::setrlimit(RLIMIT_FSIZE, &r);
        }
        if (limits.addressSpace != RLIM_INFINITY) {
            const rlimit r{limits.addressSpace, limits.addressSpace};
            ::setrlimit(RLIMIT_AS, &r);
        }
    });
    Run r;
    r.command = args.join(' ');
    p.start(cliPath(), args);
    if (!p.waitForStarted(kTimeoutMs)) {
        r.err = "could not start: " + p.errorString();
        return r;
    }
    r.finished = p.waitForFinished(kTimeoutMs);
    if (!r.finished) {
        p.kill();
        p.waitForFinished(5000);
    }
    r.exitCode = p.exitCode();
    r.exitStatus = p.exitStatus();
    r.out = QString::fromLocal8Bit(p.readAllStandardOutput());
    r.err = QString::fromLocal8Bit(p.readAllStandardError());
    return r;
}

}  // namespace

class CliIo : public QObject {
    Q_OBJECT

    QTemporaryDir m_tmp;
    int m_runs = 0;

    QString freshDir() {
        const QString dir = m_tmp.filePath(QStringLiteral("run-%1").arg(++m_runs));
        if (!QDir().mkpath(dir)) qFatal("cannot create %s", qPrintable(dir));
        return dir;
    }
    static QStringList temporaries(const QString& dir) {
        return QDir(dir).entryList({QStringLiteral(".*tmp*")}, QDir::Files | QDir::Hidden | QDir::System);
    }

    // A refusal: finished (no hang), exit 1, exactly one error line holding every `wanted`.
    static void checkRefusal(const Run& r, const QStringList& wanted) {
        QVERIFY2(r.finished, qPrintable("no exit within the timeout: " + r.context()));
        QVERIFY2(r.exitStatus == QProcess::NormalExit, qPrintable("crashed: " + r.context()));
        QVERIFY2(r.exitCode == 1, qPrintable(QStringLiteral("exit code %1: ").arg(r.exitCode) + r.context()));
        const QStringList lines = r.errorLines();
        QVERIFY2(lines.size() == 1, qPrintable(QStringLiteral("%1 error lines: ").arg(lines.size()) + r.context()));
        for (const QString& w : wanted) {  // alternatives separated by '|'
            bool found = false;
            for (const QString& alternative : w.split('|')) found = found || lines.front().contains(alternative, Qt::CaseInsensitive);
            QVERIFY2(found, qPrintable("error line lacks '" + w + "': " + r.context()));
        }
    }
    static void checkSuccess(const Run& r) {
        QVERIFY2(r.finished && r.exitStatus == QProcess::NormalExit && r.exitCode == 0, qPrintable(r.context()));
        QVERIFY2(r.errorLines().isEmpty(), qPrintable(r.context()));
    }

private slots:
    void initTestCase() {
        QVERIFY2(QFileInfo(cliPath()).isExecutable(), qPrintable(cliPath()));
        QVERIFY(m_tmp.isValid());
        QCOMPARE(testing::pngCrc32("IEND"), 0xAE426082u);
    }

    // Finding 1: an EXR light set with one infinite direction was accepted and rendered NaN.
    void exrLightSetWithInfinityRefused() {
        const QString dir = freshDir();
        Image set(3, 2, 3, 0.0f);
        for (int i = 0; i < 3; ++i) set.at(i, 0, 2) = 1.0f, set.at(i, 1, 0) = set.at(i, 1, 1) = set.at(i, 1, 2) = 1.0f;
        set.at(1, 0, 0) = std::numeric_limits<float>::infinity();
        const QString path = dir + "/inf.exr";
        writeImage(path.toStdString(), set, {PixelFormat::Float, {"R", "G", "B"}});
        const Run r = runCli({"render", "--demo", "--light-set", path, "--size", "16x16", "-o", dir + "/out.png"}, dir);
        checkRefusal(r, {path, "light 1", "non-finite"});
        if (QTest::currentTestFailed()) return;
        QVERIFY(!QFileInfo::exists(dir + "/out.png"));
    }

    // Finding 2: a named pipe as the light set hung for ever.
    void fifoLightSetRefusedWithoutBlocking() {
        const QString dir = freshDir();
        const QString fifo = dir + "/lights.json";
        QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
        const Run r = runCli({"render", "--demo", "--light-set", fifo, "--size", "16x16", "-o", dir + "/out.png"}, dir);
        checkRefusal(r, {fifo, "named pipe"});
        if (QTest::currentTestFailed()) return;
    }

    // Finding 2: a folder as the light set gave "basic_filebuf::underflow ...", naming no file.
    void folderLightSetNamed() {
        const QString dir = freshDir();
        const QString folder = dir + "/lights.json";
        QVERIFY(QDir().mkpath(folder));
        const Run r = runCli({"render", "--demo", "--light-set", folder, "--size", "16x16", "-o", dir + "/out.png"}, dir);
        checkRefusal(r, {folder, "folder"});
        if (QTest::currentTestFailed()) return;
        QVERIFY2(!r.err.contains("basic_filebuf"), qPrintable(r.err));
    }

    // Finding 3: an output name of about 240 characters or more always failed (the temporary
    // name passed the 255-character limit). 250 characters, extension included.
    void outputNamesOf250Characters() {
        const QString dir = freshDir();
        const QString depth = dir + "/d.png";
        writeImage(depth.toStdString(), noiseImage(16, 16, 1), {PixelFormat::UInt8, {}});
        const QString normals = dir + "/" + QString(246, 'n') + ".png";
        checkSuccess(runCli({"normals", "--depth", depth, "-o", normals}, dir));
        if (QTest::currentTestFailed()) return;
        QCOMPARE(widthOf(normals), 16);
        const QString json = dir + "/" + QString(245, 'j') + ".json", exr = dir + "/" + QString(246, 'e') + ".exr";
        checkSuccess(runCli({"lights", "--sky", "--count", "4", "-o", json, "--exr", exr}, dir));
        if (QTest::currentTestFailed()) return;
        QVERIFY(readAll(json).contains("\"lights\""));
        QCOMPARE(widthOf(exr), 4);
        QVERIFY2(temporaries(dir).isEmpty(), qPrintable(temporaries(dir).join(", ")));
    }

    // Finding 3: when writing --hits failed, render deleted the -o file that was there before.
    // The file size limit lets the 128x128 PNG (about 22 KB) through and stops the hits EXR
    // (about 230 KB) halfway.
    void failingHitsLeavesEarlierOutput() {
        const QString dir = freshDir();
        const QString out = dir + "/out.png", hits = dir + "/hits.exr";
        writeBytes(out, "the previous picture");
        Limits limits;
        limits.fileSize = 100000;
        const Run r = runCli({"render", "--demo", "--size", "128x128", "-o", out, "--hits", hits}, dir, limits);
        checkRefusal(r, {hits});
        if (QTest::currentTestFailed()) return;
        QCOMPARE(readAll(out), QByteArray("the previous picture"));
        QVERIFY(!QFileInfo::exists(hits));
        QVERIFY2(temporaries(dir).isEmpty(), qPrintable(temporaries(dir).join(", ")));
    }

    // Finding 3: lights exited 1 with -o and --exr already replaced. The overlay PNG (about
    // 60 KB) is the output that does not fit; the JSON and EXR of 16 lights do.
    void failingLightsLeavesEveryEarlierOutput() {
        const QString dir = freshDir();
        const QString json = dir + "/l.json", exr = dir + "/l.exr", overlay = dir + "/overlay.png";
        writeBytes(json, "previous json");
        writeBytes(exr, "previous exr");
        Limits limits;
        limits.fileSize = 40000;
        const Run r = runCli({"lights", "--sky", "--count", "16", "-o", json, "--exr", exr, "--overlay", overlay}, dir, limits);
        checkRefusal(r, {overlay});
        if (QTest::currentTestFailed()) return;
        QCOMPARE(readAll(json), QByteArray("previous json"));
        QCOMPARE(readAll(exr), QByteArray("previous exr"));
        QVERIFY(!QFileInfo::exists(overlay));
        QVERIFY2(temporaries(dir).isEmpty(), qPrintable(temporaries(dir).join(", ")));
        // The same command without the limit writes all three.
        checkSuccess(runCli({"lights", "--sky", "--count", "16", "-o", json, "--exr", exr, "--overlay", overlay}, dir));
        if (QTest::currentTestFailed()) return;
        QVERIFY(readAll(json).contains("\"lights\""));
        QCOMPARE(widthOf(exr), 16);
        QVERIFY(QFileInfo(overlay).size() > 40000);
    }

    // Finding 5: a tiny PNG declaring 16384x16384 passed the side limit and was decoded.
    void pixelBudgetCheckedFromTheHeader() {
        const QString dir = freshDir();
        const QString huge = dir + "/huge.png";
        writeBytes(huge, testing::pngDeclaring(16384, 16384));
        QVERIFY(QFileInfo(huge).size() < 200);
        const Run r = runCli({"normals", "--depth", huge, "-o", dir + "/n.png"}, dir);
        checkRefusal(r, {huge, "16384x16384", "pixel budget", "67108864", "--max-pixels"});
        if (QTest::currentTestFailed()) return;
        QVERIFY(!QFileInfo::exists(dir + "/n.png"));
        // Raised, the budget lets the header through: what stops the run is now the missing data.
        const Run raised = runCli({"normals", "--depth", huge, "--max-pixels", "268435456", "-o", dir + "/n.png"}, dir);
        QVERIFY2(raised.exitCode == 1 && !raised.err.contains("pixel budget"), qPrintable(raised.context()));
    }

    // Finding 5: out of memory after loading was a bare "std::bad_alloc". Under a 1 GiB address
    // space a 16x16 depth map works and an 8192x8192 one (within the pixel budget) does not.
    void outOfMemoryNamesTheFile() {
#ifdef RELIEVO_SANITIZED
        QSKIP("AddressSanitizer needs terabytes of address space for its shadow memory: an address-space "
              "limit, which this test sets to run out of memory, stops it at start-up (the Release suite runs it)");
#endif
        const QString dir = freshDir();
        const QString small = dir + "/small.png", big = dir + "/big.png";
        writeImage(small.toStdString(), noiseImage(16, 16, 2), {PixelFormat::UInt8, {}});
        writeImage(big.toStdString(), Image(8192, 8192, 1, 0.5f), {PixelFormat::UInt8, {}});
        Limits limits;
        limits.addressSpace = rlim_t(1) << 30;
        checkSuccess(runCli({"normals", "--depth", small, "-o", dir + "/small-n.exr"}, dir, limits));
        if (QTest::currentTestFailed()) return;
        const Run r = runCli({"normals", "--depth", big, "-o", dir + "/big-n.exr"}, dir, limits);
        checkRefusal(r, {big, "out of memory", "8192x8192"});
        if (QTest::currentTestFailed()) return;
        QVERIFY2(!r.err.contains("std::bad_alloc"), qPrintable(r.err));
        QVERIFY(!QFileInfo::exists(dir + "/big-n.exr"));
    }

    // Finding 6: damaged PNGs added libpng's own "libpng error: ..." line after Relievo's.
    void damagedPngGivesOnlyRelievosLine_data() {
        QTest::addColumn<int>("damage");
        QTest::newRow("cut in half") << 0;
        QTest::newRow("a flipped byte in the image data") << 1;
    }
    void damagedPngGivesOnlyRelievosLine() {
        QFETCH(int, damage);
        const QString dir = freshDir();
        const QString path = dir + "/damaged.png";
        writeImage(path.toStdString(), noiseImage(64, 64, 3), {PixelFormat::UInt8, {}});
        QByteArray bytes = readAll(path);
        QVERIFY(bytes.size() > 2000);
        if (damage == 0) bytes.truncate(bytes.size() / 2);
        else bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x5a);
        writeBytes(path, bytes);
        const Run r = runCli({"normals", "--depth", path, "-o", dir + "/n.png"}, dir);
        checkRefusal(r, {path, "damaged|truncated"});
        if (QTest::currentTestFailed()) return;
        QVERIFY2(!r.err.contains("libpng"), qPrintable(r.context()));
        QCOMPARE(r.err.count('\n'), 1);
    }
};

QTEST_GUILESS_MAIN(CliIo)
#include "tst_cli_io.moc"
