// relievo-cli on bad input: every refusal must exit normally with a non-zero code, print one
// "relievo-cli: error:" line naming the file or option and the problem, and leave no output
// (neither the file nor a temporary) behind. Fixtures are written at run time.
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include "HandMadePng.hpp"

#include <QtTest>

#include <QByteArray>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryDir>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

using namespace relievo;

namespace {

constexpr int kTimeoutMs = 60000;
const QString kErrorPrefix = QStringLiteral("relievo-cli: error:");


void writeBytes(const QString& path, const QByteArray& bytes) {
    QFile f(path);
    QVERIFY2(f.open(QIODevice::WriteOnly | QIODevice::Truncate), qPrintable(path));
    QCOMPARE(f.write(bytes), qint64(bytes.size()));
}

// Grey values with detail everywhere, so a PNG of them does not compress to a few bytes and
// cutting it in half lands inside the pixel data.
Image noiseImage(int width, int height, int channels, unsigned seed) {
    Image img(width, height, channels);
    std::minstd_rand rng(seed);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float v = float(rng() % 256u) / 255.0f;
            for (int c = 0; c < channels; ++c) img.at(x, y, c) = v;  // equal channels: valid grey
        }
    return img;
}

QStringList renderArgs(const QStringList& inputs, const QString& size = QStringLiteral("64x64"),
                       const QString& output = QStringLiteral("@DIR@/out.png")) {
    return QStringList{"render"} + inputs + QStringList{"--size", size, "-o", output};
}

struct Run {
    QStringList args;  // as run, @DIR@ replaced
    int exitCode = -1;
    QProcess::ExitStatus exitStatus = QProcess::CrashExit;
    QString out, err;
};

}  // namespace

class CliErrors : public QObject {
    Q_OBJECT

    QTemporaryDir m_tmp;
    QString m_fix;   // fixtures, read-only for the runs
    int m_runs = 0;  // numbers each run's own output folder

    QString fixture(const QString& name) const { return m_fix + "/" + name; }

    // Runs the CLI with `args` after replacing @DIR@ with a fresh, empty folder for this run.
    Run runCli(QStringList args, QString& dir) {
        dir = m_tmp.filePath(QStringLiteral("run-%1").arg(++m_runs));
        if (!QDir().mkpath(dir)) qFatal("cannot create %s", qPrintable(dir));
        for (QString& a : args) a.replace(QLatin1String("@DIR@"), dir);
        QProcess p;
        QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
        // The positive control renders; without a display it needs Mesa's software rasteriser.
        if (!env.contains("GALLIUM_DRIVER")) env.insert("GALLIUM_DRIVER", "llvmpipe");
        p.setProcessEnvironment(env);
        p.setWorkingDirectory(dir);
        p.start(QStringLiteral(RELIEVO_CLI), args);
        Run r;
        r.args = args;
        if (!p.waitForStarted(kTimeoutMs)) {
            r.err = QStringLiteral("could not start: ") + p.errorString();
            return r;
        }
        if (!p.waitForFinished(kTimeoutMs)) {
            p.kill();
            p.waitForFinished(5000);
            r.err = QStringLiteral("no exit within the timeout; stderr so far: ") +
                    QString::fromLocal8Bit(p.readAllStandardError());
            return r;
        }
        r.exitCode = p.exitCode();
        r.exitStatus = p.exitStatus();
        r.out = QString::fromLocal8Bit(p.readAllStandardOutput());
        r.err = QString::fromLocal8Bit(p.readAllStandardError());
        return r;
    }

    static QStringList leftovers(const QString& dir) {
        return QDir(dir).entryList(QDir::AllEntries | QDir::Hidden | QDir::System | QDir::NoDotAndDotDot);
    }

    // The three checks every refusal must pass. Each entry of `mustContain` is required in the
    // error line (case-insensitive); an entry may list alternatives separated by '|'.
    void checkRefused(const QStringList& args, const QString& output, const QStringList& mustContain) {
        QString dir;
        const Run r = runCli(args, dir);
        const QString context = "relievo-cli " + r.args.join(' ') + "\nstderr:\n" + r.err;

        // (a) a normal exit with a failure code: never a crash, a signal or a hang.
        QVERIFY2(r.exitStatus == QProcess::NormalExit, qPrintable("crashed or killed: " + context));
        QVERIFY2(r.exitCode != 0, qPrintable("exit code 0: " + context));

        // (b) exactly one error line, and it says what and why.
        QStringList errorLines;
        for (const QString& line : r.err.split('\n'))
            if (line.startsWith(kErrorPrefix)) errorLines << line;
        QVERIFY2(errorLines.size() == 1,
                 qPrintable(QStringLiteral("%1 error lines: ").arg(errorLines.size()) + context));
        const QString& line = errorLines.front();
        for (QString wanted : mustContain) {
            wanted.replace(QLatin1String("@DIR@"), dir);
            bool found = false;
            for (const QString& alternative : wanted.split('|'))
                found = found || line.contains(alternative, Qt::CaseInsensitive);
            QVERIFY2(found, qPrintable("error line lacks '" + wanted + "': " + line));
        }

        // (c) nothing written: not the output, not a temporary, not a folder on the way to it.
        QString outPath = output;
        outPath.replace(QLatin1String("@DIR@"), dir);
        QVERIFY2(!QFileInfo::exists(outPath), qPrintable("output exists: " + outPath));
        const QStringList left = leftovers(dir);
        QVERIFY2(left.isEmpty(), qPrintable("left in the output folder: " + left.join(", ")));
    }

    void addRow(const char* tag, const QStringList& args, const QStringList& mustContain,
                const QString& output = QStringLiteral("@DIR@/out.png")) {
        QTest::newRow(tag) << args << output << mustContain;
    }

    static void addColumns() {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("output");
        QTest::addColumn<QStringList>("mustContain");
    }

private slots:
    void initTestCase() {
        QVERIFY2(QFileInfo(QStringLiteral(RELIEVO_CLI)).isExecutable(), RELIEVO_CLI);
        QVERIFY(m_tmp.isValid());
        // Known value from the PNG specification's IEND chunk: the CRC loop is right.
        QCOMPARE(testing::pngCrc32("IEND"), 0xAE426082u);

        m_fix = m_tmp.filePath("fixtures");
        QVERIFY(QDir().mkpath(m_fix));
        const auto path = [this](const char* name) { return fixture(name).toStdString(); };
        const WriteOptions png8{PixelFormat::UInt8, {}};

        writeImage(path("depth32.png"), noiseImage(32, 32, 1, 1), png8);
        writeImage(path("depth64.png"), noiseImage(64, 64, 1, 2), png8);
        writeImage(path("colour64x32.png"), noiseImage(64, 32, 3, 3), png8);

        // 2: a valid PNG cut to half its bytes.
        writeImage(path("truncated.png"), noiseImage(64, 64, 1, 4), png8);
        {
            QFile f(fixture("truncated.png"));
            const qint64 full = f.size();
            QVERIFY2(full > 1000, "the PNG must be large enough that half of it ends inside the pixel data");
            QVERIFY(f.resize(full / 2));
        }
        // 3: zero bytes.
        writeBytes(fixture("empty.png"), {});
        // 4: a folder with an image's name.
        QVERIFY(QDir().mkpath(fixture("folder.png")));
        // 5: zero width. libpng refuses this IHDR itself; the same header as PGM reaches the
        // CLI's own zero-size check.
        writeBytes(fixture("zero-width.png"), testing::pngDeclaring(0, 64));
        writeBytes(fixture("zero-width.pgm"), QByteArray("P5\n0 64\n255\n"));
        // 6: a float depth with three NaN pixels; in reading order (5, 2) comes first.
        {
            Image nan(16, 16, 1, 0.5f);
            const float q = std::numeric_limits<float>::quiet_NaN();
            nan.at(7, 9) = q;
            nan.at(5, 2) = q;
            nan.at(0, 15) = q;
            writeImage(path("nan.exr"), nan, {PixelFormat::Float, {"Y"}});
        }
        // 7: 100000 x 100000 declared; decoding it would need 10 GB.
        writeBytes(fixture("huge.png"), testing::pngDeclaring(100000, 100000));
        // 9: three channels that are not grey.
        {
            Image rgb = noiseImage(32, 32, 3, 5);
            for (int y = 0; y < 32; ++y)
                for (int x = 0; x < 32; ++x) rgb.at(x, y, 1) = 1.0f - rgb.at(x, y, 0);
            writeImage(path("colour-as-depth.png"), rgb, png8);
        }
        // albedo: a consistent triple at 16x16, and images of other sizes.
        const WriteOptions png16{PixelFormat::UInt16, {}};
        writeImage(path("flash16.png"), Image(16, 16, 3, 0.8f), png16);
        writeImage(path("noflash16.png"), Image(16, 16, 3, 0.2f), png16);
        writeImage(path("calibration16.png"), Image(16, 16, 3, 0.9f), png16);
        writeImage(path("noflash16x8.png"), Image(16, 8, 3, 0.2f), png16);
        writeImage(path("calibration8.png"), Image(8, 8, 3, 0.9f), png16);
    }

    // Positive controls: the fixtures and the command lines the refusals build on do work, so
    // each refusal below fails for its stated reason.
    void acceptsValidInput_data() {
        QTest::addColumn<QStringList>("args");
        QTest::addColumn<QString>("output");
        QTest::addColumn<int>("width");
        QTest::newRow("render") << renderArgs({"--depth", fixture("depth32.png")}) << "out.png" << 64;
        QTest::newRow("render with colour")
            << renderArgs({"--depth", fixture("depth64.png"), "--color", fixture("depth64.png")}) << "out.png" << 64;
        QTest::newRow("normals") << QStringList{"normals", "--depth", fixture("depth32.png"), "-o", "@DIR@/normals.png"}
                                 << "normals.png" << 32;
        QTest::newRow("albedo") << QStringList{"albedo", "--flash", fixture("flash16.png"), "--noflash",
                                               fixture("noflash16.png"), "--calibration", fixture("calibration16.png"),
                                               "-o", "@DIR@/albedo.exr"}
                                << "albedo.exr" << 16;
    }
    void acceptsValidInput() {
        QFETCH(QStringList, args);
        QFETCH(QString, output);
        QFETCH(int, width);
        QString dir;
        const Run r = runCli(args, dir);
        const QString context = "relievo-cli " + r.args.join(' ') + "\nstderr:\n" + r.err;
        QVERIFY2(r.exitStatus == QProcess::NormalExit, qPrintable(context));
        QVERIFY2(r.exitCode == 0, qPrintable(QStringLiteral("exit code %1: ").arg(r.exitCode) + context));
        QVERIFY2(!r.err.contains(kErrorPrefix), qPrintable(context));
        QVERIFY2(r.out.contains("wrote"), qPrintable(r.out));
        // Only the finished file: the temporary it was written through has been renamed.
        QCOMPARE(leftovers(dir), QStringList{output});
        const ImageInfo info = probeImage((dir + "/" + output).toStdString());
        QCOMPARE(info.width, width);
    }

    // Inputs 1-9: depth (and colour) files that cannot be used.
    void renderRefusesBadFile_data() {
        addColumns();
        const QString absent = fixture("absent.png");
        addRow("missing depth", renderArgs({"--depth", absent}), {absent, "not found"});
        addRow("truncated PNG", renderArgs({"--depth", fixture("truncated.png")}),
               {fixture("truncated.png"), "truncated|damaged"});
        addRow("empty file", renderArgs({"--depth", fixture("empty.png")}), {fixture("empty.png"), "empty"});
        addRow("folder as depth", renderArgs({"--depth", fixture("folder.png")}), {fixture("folder.png"), "folder"});
        // libpng refuses a zero width while opening; then the file must still be named.
        addRow("zero width PNG", renderArgs({"--depth", fixture("zero-width.png")}),
               {fixture("zero-width.png"), "zero size|not a readable image"});
        addRow("zero width PGM", renderArgs({"--depth", fixture("zero-width.pgm")}),
               {fixture("zero-width.pgm"), "zero size", "0x64"});
        addRow("NaN depth", renderArgs({"--depth", fixture("nan.exr")}),
               {fixture("nan.exr"), "NaN", "3 depth values", "first at pixel (5, 2)"});
        addRow("oversized header", renderArgs({"--depth", fixture("huge.png")}),
               {fixture("huge.png"), "size limit", "100000x100000"});
        addRow("oversized header, lower --max-size", renderArgs({"--depth", fixture("depth64.png"), "--max-size", "32"}),
               {fixture("depth64.png"), "size limit"});
        addRow("colour aspect differs", renderArgs({"--depth", fixture("depth64.png"), "--color", fixture("colour64x32.png")}),
               {fixture("colour64x32.png"), "aspect", "64x32"});
        addRow("depth channels differ", renderArgs({"--depth", fixture("colour-as-depth.png")}),
               {fixture("colour-as-depth.png"), "channels differ", "--channel"});
        addRow("missing colour", renderArgs({"--depth", fixture("depth64.png"), "--color", absent}), {absent, "not found"});
    }
    void renderRefusesBadFile() {
        QFETCH(QStringList, args);
        QFETCH(QString, output);
        QFETCH(QStringList, mustContain);
        checkRefused(args, output, mustContain);
    }

    // Inputs 10-14: options that cannot be used, with a depth map that can.
    void renderRefusesBadOption_data() {
        addColumns();
        const QString depth = fixture("depth32.png");
        addRow("unknown method", renderArgs({"--depth", depth, "--method", "nope"}), {"--method", "unknown method", "nope"});
        addRow("camera not a number", renderArgs({"--depth", depth, "--camera", "30,abc"}), {"--camera", "30,abc"});
        addRow("camera two values", renderArgs({"--depth", depth, "--camera", "1,2"}), {"--camera", "'1,2'"});
        addRow("camera elevation 0", renderArgs({"--depth", depth, "--camera", "30,0,1.6"}), {"--camera", "elevation"});
        addRow("size one number", renderArgs({"--depth", depth}, "800"), {"--size", "'800'"});
        addRow("size zero width", renderArgs({"--depth", depth}, "0x10"), {"--size", "'0x10'"});
        addRow("size not numbers", renderArgs({"--depth", depth}, "axb"), {"--size", "'axb'"});
        addRow("linear negative", renderArgs({"--depth", depth, "--linear", "-1"}), {"--linear", "range"});
        addRow("binary negative", renderArgs({"--depth", depth, "--binary", "-3"}), {"--binary", "range"});
        addRow("binary over the limit", renderArgs({"--depth", depth, "--binary", "31"}), {"--binary", "range"});
        addRow("sh9 without a source", renderArgs({"--depth", depth, "--sh9"}), {"--sh9", "--probe, --sky or --light-set"});
        addRow("output folder missing", renderArgs({"--depth", depth}, "64x64", "@DIR@/missing/dir/out.png"),
               {"@DIR@/missing/dir/out.png", "does not exist"}, "@DIR@/missing/dir/out.png");
    }
    void renderRefusesBadOption() {
        QFETCH(QStringList, args);
        QFETCH(QString, output);
        QFETCH(QStringList, mustContain);
        checkRefused(args, output, mustContain);
    }

    void normalsAndAlbedoRefuseBadInput_data() {
        addColumns();
        const QString absent = fixture("absent.png");
        addRow("normals: missing depth", {"normals", "--depth", absent, "-o", "@DIR@/normals.png"}, {absent, "not found"},
               "@DIR@/normals.png");
        addRow("normals: oversized header", {"normals", "--depth", fixture("huge.png"), "-o", "@DIR@/normals.png"},
               {fixture("huge.png"), "size limit"}, "@DIR@/normals.png");
        addRow("normals: output folder missing",
               {"normals", "--depth", fixture("depth32.png"), "-o", "@DIR@/missing/normals.png"},
               {"@DIR@/missing/normals.png", "does not exist"}, "@DIR@/missing/normals.png");
        const QString flash = fixture("flash16.png"), noflash = fixture("noflash16.png"),
                      calibration = fixture("calibration16.png");
        addRow("albedo: missing flash",
               {"albedo", "--flash", absent, "--noflash", noflash, "--calibration", calibration, "-o", "@DIR@/albedo.exr"},
               {absent, "not found"}, "@DIR@/albedo.exr");
        addRow("albedo: missing calibration",
               {"albedo", "--flash", flash, "--noflash", noflash, "--calibration", absent, "-o", "@DIR@/albedo.exr"},
               {absent, "not found"}, "@DIR@/albedo.exr");
        addRow("albedo: no-flash size differs",
               {"albedo", "--flash", flash, "--noflash", fixture("noflash16x8.png"), "--calibration", calibration, "-o",
                "@DIR@/albedo.exr"},
               {fixture("noflash16x8.png"), "16x8", "same size"}, "@DIR@/albedo.exr");
        addRow("albedo: calibration size differs",
               {"albedo", "--flash", flash, "--noflash", noflash, "--calibration", fixture("calibration8.png"), "-o",
                "@DIR@/albedo.exr"},
               {fixture("calibration8.png"), "8x8", "same size"}, "@DIR@/albedo.exr");
    }
    void normalsAndAlbedoRefuseBadInput() {
        QFETCH(QStringList, args);
        QFETCH(QString, output);
        QFETCH(QStringList, mustContain);
        checkRefused(args, output, mustContain);
    }
};

QTEST_GUILESS_MAIN(CliErrors)
#include "tst_cli_errors.moc"
