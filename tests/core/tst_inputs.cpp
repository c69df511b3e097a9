// The input gate (core/io/InputFile), the all-or-nothing output set (core/io/OutputSet), the
// pixel budget (core/image/ImageIO) and the light-set loaders' number checks (issue 9).
#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"
#include "core/lighting/LightSet.hpp"

#include <OpenImageIO/imageio.h>

#include <QtTest>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>

#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <sys/stat.h>

using namespace relievo;

namespace {

std::string errorFrom(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void writeText(const std::string& path, const std::string& text) {
    QFile f(QString::fromStdString(path));
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(text.data(), qint64(text.size()));
}

std::string readText(const std::string& path) {
    QFile f(QString::fromStdString(path));
    return f.open(QIODevice::ReadOnly) ? f.readAll().toStdString() : std::string("<missing>");
}

// A 16x16 RGB half-float EXR, tiled 64x64 when `tiled`, written by OpenImageIO itself.
void writeSmallExr(const std::string& path, bool tiled) {
    OIIO::ImageSpec spec(16, 16, 3, OIIO::TypeDesc::HALF);
    if (tiled) {
        spec.tile_width = 64;
        spec.tile_height = 64;
    }
    auto out = OIIO::ImageOutput::create(path);
    QVERIFY(out && out->open(path, spec));
    std::vector<float> pixels(16 * 16 * 3, 0.25f);
    QVERIFY(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    QVERIFY(out->close());
}

QByteArray readBytes(const std::string& path) {
    QFile f(QString::fromStdString(path));
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

void writeBytes(const std::string& path, const QByteArray& bytes) {
    QFile f(QString::fromStdString(path));
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(bytes);
}

// Overwrites the value of attribute `name` (whose type is `type`) at `at` bytes into it.
QByteArray patchAttribute(QByteArray bytes, const char* name, const char* type, int at, std::initializer_list<qint32> values) {
    const QByteArray key = QByteArray(name) + '\0' + QByteArray(type) + '\0';
    const qsizetype i = bytes.indexOf(key);
    if (i < 0) return {};
    qsizetype p = i + key.size() + 4 + at;
    for (qint32 v : values) {
        for (int b = 0; b < 4; ++b) bytes[p + b] = char((quint32(v) >> (8 * b)) & 0xffu);
        p += 4;
    }
    return bytes;
}

QStringList hiddenFiles(const QString& dir) { return QDir(dir).entryList(QDir::Files | QDir::Hidden | QDir::System); }

}  // namespace

class TestInputs : public QObject {
    Q_OBJECT

private slots:
    void quotedPathShowsTheWholePath() {
        QCOMPARE(quotedPath("a/b.png"), std::string("'a/b.png'"));
        const std::string withNul = std::string("folder/a") + '\0' + "b.png";
        QCOMPARE(quotedPath(withNul), std::string("'folder/a\\0b.png'"));
        QCOMPARE(quotedPath("x\ny\t\\"), std::string("'x\\ny\\t\\\\'"));
        QCOMPARE(quotedPath("\x01"), std::string("'\\x01'"));
    }

    void gateRefusesWhatIsNotARegularFile() {
        QTemporaryDir dir;
        const std::string folder = dir.filePath("folder.json").toStdString();
        QVERIFY(QDir().mkpath(QString::fromStdString(folder)));
        const std::string fifo = dir.filePath("pipe.json").toStdString();
        QCOMPARE(::mkfifo(fifo.c_str(), 0600), 0);
        const std::string empty = dir.filePath("empty.json").toStdString();
        writeText(empty, "");
        const std::string big = dir.filePath("big.json").toStdString();
        writeText(big, std::string(2000, ' '));

        QVERIFY(contains(errorFrom([&] { checkInputFile(folder, 1000, "light set"); }), "'" + folder + "': is a folder, not a light set file"));
        // Refused from stat alone: reading would block for ever with no writer.
        QVERIFY(contains(errorFrom([&] { readInputFile(fifo, 1000, "light set"); }), "'" + fifo + "': is a named pipe"));
        QVERIFY(contains(errorFrom([&] { checkInputFile(empty, 1000); }), "empty"));
        QVERIFY(contains(errorFrom([&] { checkInputFile(big, 1000, "project"); }), "more than a project file can plausibly be"));
        QVERIFY(contains(errorFrom([&] { checkInputFile(dir.filePath("absent").toStdString(), 1000); }), "not found"));
        const std::string withNul = dir.filePath("a").toStdString() + '\0' + "b";
        const std::string nulError = errorFrom([&] { checkInputFile(withNul, 1000); });
        QVERIFY2(contains(nulError, quotedPath(withNul)) && contains(nulError, "NUL"), nulError.c_str());
        QCOMPARE(readInputFile(big, 2000), std::string(2000, ' '));
    }

    void lightSetLoadersCheckEveryNumber() {
        QTemporaryDir dir;
        const std::string exr = dir.filePath("l.exr").toStdString(), json = dir.filePath("l.json").toStdString();
        for (float bad : {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
            Image img(2, 2, 3, 0.0f);
            img.at(0, 0, 2) = img.at(1, 0, 2) = 1.0f;
            img.at(0, 1, 0) = img.at(1, 1, 0) = 1.0f;
            img.at(1, 0, 1) = bad;
            writeImage(exr, img, {PixelFormat::Float, {"R", "G", "B"}});
            const std::string e = errorFrom([&] { loadLightSetExr(exr); });
            QVERIFY2(contains(e, "'" + exr + "': light 1 has a non-finite direction"), e.c_str());
        }
        {
            Image img(1, 2, 3, 0.0f);
            img.at(0, 0, 0) = 0.7f;  // length 0.7: not a unit vector
            img.at(0, 1, 0) = 1.0f;
            writeImage(exr, img, {PixelFormat::Float, {"R", "G", "B"}});
            QVERIFY(contains(errorFrom([&] { loadLightSetExr(exr); }), "unit vectors"));
        }
        {
            Image img(3, 3, 3, 0.0f);  // not n x 2: refused from the header
            writeImage(exr, img, {PixelFormat::Float, {"R", "G", "B"}});
            QVERIFY(contains(errorFrom([&] { loadLightSetExr(exr); }), "n x 2"));
        }
        const std::string light = R"({"direction": [0, 0, 1], "power": [1, 1, 1]})";
        writeText(json, R"({"format": 1.0, "lights": [)" + light + "]}");
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "'format' must be a whole number"));
        writeText(json, R"({"format": 18446744073709551617, "lights": [)" + light + "]}");  // 2^64 + 1
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "'format' must be a whole number"));
        writeText(json, R"({"format": 1, "lights": [{"direction": [0, 0, 1], "power": [1, 1e39, 1]}]})");
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "light 0 has a power that does not fit"));
        writeText(json, R"({"format": 1, "lights": [)" + light + ", 5]}");
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "light 1: each light must be an object"));
        writeText(json, R"({"format": 1, "lights": [)" + light + "]}");
        QCOMPARE(loadLightSetJson(json).lights.size(), std::size_t(1));
    }

    void pixelBudgetFromTheHeader() {
        QTemporaryDir dir;
        const std::string path = dir.filePath("i.png").toStdString();
        writeImage(path, Image(64, 32, 3, 0.5f), {PixelFormat::UInt8, {}});
        ImageLimits limits;
        limits.maxPixels = 64 * 32 - 1;
        const std::string e = errorFrom([&] { readImage(path, nullptr, limits); });
        QVERIFY2(contains(e, "'" + path + "': image is 64x32 with 3 channels") && contains(e, "pixel budget of 2047 pixels"), e.c_str());
        limits.maxPixels = 64 * 32;
        QCOMPARE(readImage(path, nullptr, limits).width, 64);
        // Values count too: 4 channels per pixel at most within the budget.
        const std::string wide = dir.filePath("w.exr").toStdString();
        writeImage(wide, Image(8, 8, 6, 0.5f), {PixelFormat::Float, {}});
        limits.maxPixels = 64;
        QVERIFY(contains(errorFrom([&] { probeImage(wide, limits); }), "pixel budget"));
        limits.maxPixels = 96;
        QCOMPARE(probeImage(wide, limits).channels, 6);
        QCOMPARE(pixelBudget(), defaultMaxImagePixels);
    }

    // A damaged header declares buffer sizes that OpenEXR would allocate (and clear) while opening
    // the file: they are held to the limits first (the fuzzer's finding: 60000x60000 tiles).
    void exrHeaderSizesAreCheckedBeforeOpening() {
        QTemporaryDir dir;
        const std::string good = dir.filePath("good.exr").toStdString();
        writeSmallExr(good, true);
        QCOMPARE(readImage(good).width, 16);
        const QByteArray bytes = readBytes(good);
        const std::string bad = dir.filePath("bad.exr").toStdString();
        auto refusal = [&](const QByteArray& damaged) {
            writeBytes(bad, damaged);
            return errorFrom([&] { probeImage(bad); });
        };
        std::string e = refusal(patchAttribute(bytes, "tiles", "tiledesc", 0, {60000, 60000}));
        QVERIFY2(contains(e, "'" + bad + "': damaged OpenEXR header (tiles of 60000x60000 pixels in a 16x16 image)"), e.c_str());
        // Tiles larger than a small image are fine up to 1024 a side.
        writeBytes(bad, patchAttribute(bytes, "tiles", "tiledesc", 0, {1024, 1024}));
        QCOMPARE(probeImage(bad).width, 16);
        e = refusal(patchAttribute(bytes, "tiles", "tiledesc", 0, {0, 64}));
        QVERIFY2(contains(e, "tiles of 0x64 pixels"), e.c_str());
        e = refusal(patchAttribute(bytes, "dataWindow", "box2i", 0, {0, 0, 1 << 30, 15}));
        QVERIFY2(contains(e, "'" + bad + "': image is 1073741825x16") && contains(e, "over the size limit"), e.c_str());
        e = refusal(patchAttribute(bytes, "dataWindow", "box2i", 0, {0, 0, 9999, 9999}));
        QVERIFY2(contains(e, "over the pixel budget"), e.c_str());
        e = refusal(patchAttribute(bytes, "dataWindow", "box2i", 0, {5, 0, 4, 15}));
        QVERIFY2(contains(e, "data window (5,0)-(4,15) is empty"), e.c_str());
        // An attribute that declares more bytes than the file has.
        e = refusal(patchAttribute(bytes, "compression", "compression", -4, {1 << 30}));
        QVERIFY2(contains(e, "attribute 'compression' (1073741824 bytes) runs past the end of the file"), e.c_str());
        // A channel sampled every 0 pixels; the header cut short.
        const qsizetype channels = bytes.indexOf(QByteArray("channels\0chlist\0", 16));
        QVERIFY(channels > 0);
        QByteArray zeroSampling = bytes;
        const qsizetype firstChannel = channels + 16 + 4;  // after the size
        const qsizetype sampling = firstChannel + 2 + 4 + 4;  // "B\0", pixel type, pLinear + reserved
        std::memset(zeroSampling.data() + sampling, 0, 4);
        e = refusal(zeroSampling);
        QVERIFY2(contains(e, "channel 0 has sampling 0x1"), e.c_str());
        e = refusal(bytes.left(channels + 10));
        QVERIFY2(contains(e, "damaged or truncated OpenEXR header") && contains(e, "runs past the end of the file"), e.c_str());
        // Scan-line files pass the same check.
        const std::string lines = dir.filePath("lines.exr").toStdString();
        writeSmallExr(lines, false);
        QCOMPARE(readImage(lines).channels, 3);
    }

    void outputSetIsAllOrNothing() {
        QTemporaryDir tmp;
        const QString dir = tmp.path();
        const std::string a = (dir + "/a.txt").toStdString(), b = (dir + "/b.txt").toStdString();
        writeText(a, "old a");
        {
            OutputSet set;
            set.add(a);
            set.add(b);
            set.write(a, [](const std::string& t) { writeFileAtomically(t, "new a"); });
            const std::string e = errorFrom([&] {
                set.write(b, [](const std::string& t) { throw Error(quotedPath(t) + ": writing failed (disk full)"); });
            });
            QCOMPARE(e, "'" + b + "': writing failed (disk full)");  // the target named, not the temporary
            QVERIFY(contains(errorFrom([&] { set.commit(); }), "not written"));
        }
        QCOMPARE(readText(a), std::string("old a"));
        QVERIFY(!QFile::exists(QString::fromStdString(b)));
        QCOMPARE(hiddenFiles(dir), QStringList{"a.txt"});
        {
            OutputSet set;
            set.addAndWrite(a, [](const std::string& t) { writeFileAtomically(t, "new a"); });
            set.addAndWrite(b, [](const std::string& t) { writeFileAtomically(t, "new b"); });
            set.commit();
        }
        QCOMPARE(readText(a), std::string("new a"));
        QCOMPARE(readText(b), std::string("new b"));
        QCOMPARE(hiddenFiles(dir), (QStringList{"a.txt", "b.txt"}));
        OutputSet twice;
        twice.add(a);
        QVERIFY(contains(errorFrom([&] { twice.add(dir.toStdString() + "/./a.txt"); }), "two outputs"));
        QVERIFY(contains(errorFrom([&] { twice.add(dir.toStdString() + "/missing/c.txt"); }), "does not exist"));
    }

    // Temporaries are short, so a name at the file system's limit still works.
    void longNamesWrite() {
        QTemporaryDir tmp;
        const std::string text = (tmp.path() + "/" + QString(251, 't') + ".txt").toStdString();
        writeFileAtomically(text, "x");
        QCOMPARE(readText(text), std::string("x"));
        const std::string image = (tmp.path() + "/" + QString(251, 'i') + ".exr").toStdString();
        writeImage(image, Image(4, 4, 1, 0.25f));
        QCOMPARE(probeImage(image).width, 4);
        const std::string temporary = temporaryPathFor(image);
        QVERIFY(temporary.size() < std::size_t(tmp.path().size()) + 40);
        QVERIFY(temporary.size() >= 4 && temporary.compare(temporary.size() - 4, 4, ".exr") == 0);
        QCOMPARE(hiddenFiles(tmp.path()).size(), 2);
    }
};

QTEST_APPLESS_MAIN(TestInputs)
#include "tst_inputs.moc"
