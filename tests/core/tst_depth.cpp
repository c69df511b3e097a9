// Depth map loading (ALGORITHMS.md §1): value scaling per file type, clamping / normalising, channel
// selection, and the errors a person sees for bad input. Every file is written at run time
// with known values and read back through loadDepthMap.
#include "core/image/DepthMap.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include "ErrorMessages.hpp"

#include <QtTest>
#include <QtCore/qfloat16.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

std::string filePath(const QTemporaryDir& dir, const char* name) { return dir.filePath(name).toStdString(); }

// A 1-channel image from a generator g(x, y).
template <class G>
Image grey(int w, int h, G g) {
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.at(x, y) = float(g(x, y));
    return img;
}

}  // namespace

class TestDepth : public QObject {
    Q_OBJECT

private slots:
    void integerScaling_data();
    void integerScaling();
    void floatAsStored();
    void halfAsStored();
    void outOfRangeIsClampedWithWarning();
    void normaliseRescalesToUnitRange();
    void normaliseConstantIsFlat();
    void invert();
    void greyAlphaUsesChannelZero_data();
    void greyAlphaUsesChannelZero();
    void rgbGreyAccepted_data();
    void rgbGreyAccepted();
    void rgbColourRejected();
    void explicitChannel();
    void explicitChannelFromFileNames();
    void unknownChannelRejected();
    void nonFiniteValuesRejected();
    void singlePixel();
    void sizeLimit();
    void unreadableFilesNameTheFile();
};

void TestDepth::integerScaling_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<int>("format");
    QTest::addColumn<int>("maxCode");
    QTest::newRow("8-bit PNG") << "d8.png" << int(PixelFormat::UInt8) << 255;
    QTest::newRow("16-bit PNG") << "d16.png" << int(PixelFormat::UInt16) << 65535;
    QTest::newRow("8-bit TIFF") << "d8.tif" << int(PixelFormat::UInt8) << 255;
    QTest::newRow("16-bit TIFF") << "d16.tif" << int(PixelFormat::UInt16) << 65535;
}

void TestDepth::integerScaling() {
    // Integer codes k must load as k / (2^bits - 1): 0 -> 0, the largest code -> exactly 1,
    // and nothing divided by 2^bits (which would never reach 1).
    QFETCH(QString, name);
    QFETCH(int, format);
    QFETCH(int, maxCode);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const int W = 32, H = 16;
    std::vector<int> codes(W * H);
    std::mt19937 rng(17);
    std::uniform_int_distribution<int> any(0, maxCode);
    for (int i = 0; i < W * H; ++i) codes[i] = i < 256 && maxCode == 255 ? i : any(rng);
    // The extremes and the middle, always present.
    codes[0] = 0, codes[1] = maxCode, codes[2] = maxCode / 2, codes[3] = maxCode / 2 + 1, codes[4] = 1,
    codes[5] = maxCode - 1;
    const Image img = grey(W, H, [&](int x, int y) { return double(codes[y * W + x]) / maxCode; });
    const std::string path = dir.filePath(name).toStdString();
    writeImage(path, img, {PixelFormat(format), {}});
    const DepthMap dm = loadDepthMap(path);
    QCOMPARE(dm.info.bitsPerChannel, maxCode == 255 ? 8 : 16);
    QVERIFY(!dm.info.isFloat);
    QCOMPARE(dm.depth.channels, 1);
    QVERIFY(dm.warnings.empty());
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double want = double(codes[y * W + x]) / maxCode;
            // Exact up to the float rounding of the reader's conversion (it multiplies by
            // 1/255 in float, one ulp off at some codes). The tolerance is relative, so it
            // separates /255 from /256 and /65535 from /65536 (relative 4e-3 and 1.5e-5) at
            // every code, the smallest included.
            QVERIFY2(std::fabs(dm.depth.at(x, y) - want) <= 2.0 * std::numeric_limits<float>::epsilon() * want,
                     qPrintable(QStringLiteral("code %1 loaded as %2").arg(codes[y * W + x]).arg(dm.depth.at(x, y), 0, 'g', 9)));
        }
    QCOMPARE(dm.depth.at(0, 0), 0.0f);
    QCOMPARE(dm.depth.at(1, 0), 1.0f);
}

void TestDepth::floatAsStored() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img = grey(13, 7, [&](int, int) { return u(rng); });
    img.at(0, 0) = 0.0f, img.at(1, 0) = 1.0f, img.at(2, 0) = 1e-7f, img.at(3, 0) = std::nextafter(1.0f, 0.0f);
    const std::string path = filePath(dir, "d.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    const DepthMap dm = loadDepthMap(path);
    QVERIFY(dm.info.isFloat);
    QVERIFY(dm.warnings.empty());
    QVERIFY(dm.depth.pixels == img.pixels);  // bit for bit: float files are used as stored
    QCOMPARE(dm.rawMin, 0.0);
    QCOMPARE(dm.rawMax, 1.0);
}

void TestDepth::halfAsStored() {
    // A half EXR holds the half-rounded values; those are what must come back.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Image img = grey(9, 9, [&](int, int) { return u(rng); });
    const std::string path = filePath(dir, "half.exr");
    writeImage(path, img, {PixelFormat::Half, {}});
    const DepthMap dm = loadDepthMap(path);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) QCOMPARE(dm.depth.pixels[i], float(qfloat16(img.pixels[i])));
}

void TestDepth::outOfRangeIsClampedWithWarning() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(4, 3, 1, 0.5f);
    img.at(1, 0) = -0.25f;
    img.at(2, 2) = 1.5f;
    img.at(3, 1) = 1.0f;  // in range: not counted
    const std::string path = filePath(dir, "outside.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    const DepthMap dm = loadDepthMap(path);
    QCOMPARE(dm.depth.at(1, 0), 0.0f);
    QCOMPARE(dm.depth.at(2, 2), 1.0f);
    QCOMPARE(dm.depth.at(3, 1), 1.0f);
    QCOMPARE(dm.depth.at(0, 0), 0.5f);
    QCOMPARE(dm.rawMin, -0.25);
    QCOMPARE(dm.rawMax, 1.5);
    QCOMPARE(int(dm.warnings.size()), 1);
    QVERIFY2(dm.warnings[0].find(path) != std::string::npos, dm.warnings[0].c_str());
    QVERIFY2(dm.warnings[0].find("2 depth values") != std::string::npos, dm.warnings[0].c_str());
}

void TestDepth::normaliseRescalesToUnitRange() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    // In range but not spanning it, and out of range on both sides: both map min..max to 0..1.
    for (auto [lo, hi] : {std::pair{0.2, 0.7}, std::pair{-1.0, 3.0}}) {
        const Image img = grey(8, 5, [&](int x, int y) { return lo + (hi - lo) * double(x + 8 * y) / 39.0; });
        const std::string path = filePath(dir, "n.exr");
        DepthOptions opt;
        opt.normalise = true;
        writeImage(path, img, {PixelFormat::Float, {}});
        const DepthMap dm = loadDepthMap(path, opt);
        QVERIFY(dm.warnings.empty());  // rescaled, so nothing was clamped
        QCOMPARE(dm.depth.at(0, 0), 0.0f);
        QCOMPARE(dm.depth.at(7, 4), 1.0f);
        QCOMPARE(*std::min_element(dm.depth.pixels.begin(), dm.depth.pixels.end()), 0.0f);
        QCOMPARE(*std::max_element(dm.depth.pixels.begin(), dm.depth.pixels.end()), 1.0f);
        const double rawLo = img.at(0, 0), rawHi = img.at(7, 4);
        QCOMPARE(dm.rawMin, rawLo);
        QCOMPARE(dm.rawMax, rawHi);
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            QVERIFY(std::fabs(dm.depth.pixels[i] - (img.pixels[i] - rawLo) / (rawHi - rawLo)) <= 1e-6);
    }
}

void TestDepth::normaliseConstantIsFlat() {
    // A constant map has no range to rescale; it becomes the flat top surface, with a warning.
    const Image img(5, 5, 1, 0.4f);
    DepthOptions opt;
    opt.normalise = true;
    const DepthMap dm = depthFromImage(img, "flat-input", opt);
    for (float v : dm.depth.pixels) QCOMPARE(v, 0.0f);
    QCOMPARE(int(dm.warnings.size()), 1);
    QVERIFY(dm.warnings[0].find("flat-input") != std::string::npos);
}

void TestDepth::invert() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image img = grey(6, 4, [](int x, int y) { return 0.1 + 0.03 * x + 0.1 * y; });
    const std::string path = filePath(dir, "inv.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    DepthOptions opt;
    opt.invert = true;
    const DepthMap dm = loadDepthMap(path, opt);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) QCOMPARE(dm.depth.pixels[i], 1.0f - img.pixels[i]);
    // Invert applies to the normalised values: the highest raw value becomes depth 0.
    opt.normalise = true;
    const DepthMap both = loadDepthMap(path, opt);
    QCOMPARE(both.depth.at(0, 0), 1.0f);
    QCOMPARE(both.depth.at(5, 3), 0.0f);
}

void TestDepth::greyAlphaUsesChannelZero_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<int>("format");
    QTest::addColumn<double>("tolerance");
    QTest::newRow("EXR Y+A") << "ga.exr" << int(PixelFormat::Float) << 0.0;
    // PNG stores straight alpha: the grey value is the depth whatever the alpha is.
    QTest::newRow("16-bit PNG grey+alpha") << "ga.png" << int(PixelFormat::UInt16) << 1e-5;
}

void TestDepth::greyAlphaUsesChannelZero() {
    QFETCH(QString, name);
    QFETCH(int, format);
    QFETCH(double, tolerance);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(6, 4, 2);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x) {
            img.at(x, y, 0) = float(0.05 + 0.15 * x + 0.01 * y);
            img.at(x, y, 1) = float(y == 0 ? 1.0 : 1.0 - 0.3 * y);  // alpha 1, 0.7, 0.4, 0.1
        }
    const std::string path = dir.filePath(name).toStdString();
    writeImage(path, img, {PixelFormat(format), {}});
    const DepthMap dm = loadDepthMap(path);
    QCOMPARE(dm.info.channels, 2);
    QCOMPARE(dm.depth.channels, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x)
            QVERIFY2(std::fabs(dm.depth.at(x, y) - img.at(x, y, 0)) <= tolerance,
                     qPrintable(QStringLiteral("(%1,%2): grey %3 alpha %4 loaded as depth %5")
                                    .arg(x)
                                    .arg(y)
                                    .arg(img.at(x, y, 0))
                                    .arg(img.at(x, y, 1))
                                    .arg(dm.depth.at(x, y))));
}

void TestDepth::rgbGreyAccepted_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<int>("format");
    QTest::addColumn<int>("channels");
    QTest::newRow("8-bit RGB PNG") << "rgb.png" << int(PixelFormat::UInt8) << 3;
    QTest::newRow("float RGB EXR") << "rgb.exr" << int(PixelFormat::Float) << 3;
    QTest::newRow("float RGBA EXR") << "rgba.exr" << int(PixelFormat::Float) << 4;
}

void TestDepth::rgbGreyAccepted() {
    QFETCH(QString, name);
    QFETCH(int, format);
    QFETCH(int, channels);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(7, 3, channels);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 7; ++x) {
            const float v = float(x * 3 + y) / 20.0f;
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = v;
            if (channels == 4) img.at(x, y, 3) = 1.0f;
        }
    const std::string path = dir.filePath(name).toStdString();
    writeImage(path, img, {PixelFormat(format), {}});
    const DepthMap dm = loadDepthMap(path);
    QCOMPARE(dm.depth.channels, 1);
    const double tol = format == int(PixelFormat::UInt8) ? 0.5 / 255.0 + 1e-7 : 0.0;
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 7; ++x) QVERIFY(std::fabs(dm.depth.at(x, y) - img.at(x, y, 0)) <= tol);
}

void TestDepth::rgbColourRejected() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(6, 5, 3, 0.5f);
    img.at(3, 1, 1) = 0.6f;  // first in reading order (row 1 before row 4)
    img.at(0, 4, 2) = 0.1f;
    const std::string path = filePath(dir, "colour.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    const auto e = errorFrom([&] { loadDepthMap(path); });
    QVERIFY2(contains(e, path), e ? e->c_str() : "no error");
    QVERIFY2(contains(e, "2 pixels"), e->c_str());
    QVERIFY2(contains(e, "(3, 1)"), e->c_str());
}

void TestDepth::explicitChannel() {
    // Three different patterns in R, G, B: the named or numbered channel is the one used,
    // and the colour check is skipped because the person chose.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(5, 4, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x) {
            img.at(x, y, 0) = float(x) / 8.0f;
            img.at(x, y, 1) = float(y) / 8.0f;
            img.at(x, y, 2) = float(x + y) / 16.0f;
        }
    const std::string path = filePath(dir, "rgb.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    const std::pair<const char*, int> cases[] = {{"R", 0}, {"G", 1}, {"B", 2}, {"g", 1},
                                                 {"0", 0}, {"1", 1}, {"2", 2}};
    for (auto [name, want] : cases) {
        DepthOptions opt;
        opt.channel = name;
        const DepthMap dm = loadDepthMap(path, opt);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x)
                QVERIFY2(dm.depth.at(x, y) == img.at(x, y, want),
                         qPrintable(QStringLiteral("channel '%1' at (%2,%3)").arg(name).arg(x).arg(y)));
    }
    // Luminance: the Rec. 709 weights on the stored values.
    for (const char* name : {"L", "luminance"}) {
        DepthOptions opt;
        opt.channel = name;
        const DepthMap dm = loadDepthMap(path, opt);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x) {
                const double want = 0.2126 * img.at(x, y, 0) + 0.7152 * img.at(x, y, 1) + 0.0722 * img.at(x, y, 2);
                QVERIFY2(std::fabs(dm.depth.at(x, y) - want) < 1e-6, qPrintable(QStringLiteral("luminance at (%1,%2)").arg(x).arg(y)));
            }
    }
    // A grey image has no luminance to take.
    const std::string grey = filePath(dir, "grey.exr");
    writeImage(grey, Image(3, 3, 1, 0.5f), {PixelFormat::Float, {}});
    DepthOptions opt;
    opt.channel = "L";
    const auto e = errorFrom([&] { loadDepthMap(grey, opt); });
    QVERIFY2(contains(e, grey) && contains(e, "luminance needs R, G and B"), e ? e->c_str() : "no error");
}

void TestDepth::explicitChannelFromFileNames() {
    // EXR channels carry names; a name from the file selects that channel.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(4, 4, 2);
    for (int i = 0; i < 16; ++i) img.pixels[2 * i] = 0.25f, img.pixels[2 * i + 1] = float(i) / 15.0f;
    const std::string path = filePath(dir, "named.exr");
    writeImage(path, img, {PixelFormat::Float, {"depth", "height"}});
    DepthOptions opt;
    opt.channel = "height";
    const DepthMap dm = loadDepthMap(path, opt);
    QCOMPARE(dm.info.channelNames.size(), std::size_t(2));
    QCOMPARE(dm.info.channelNames[1], std::string("height"));
    for (int i = 0; i < 16; ++i) QCOMPARE(dm.depth.pixels[i], float(i) / 15.0f);
    opt.channel = "depth";
    for (float v : loadDepthMap(path, opt).depth.pixels) QCOMPARE(v, 0.25f);
    // A channel named L is that channel, not the luminance.
    Image lab(4, 4, 3);
    for (int i = 0; i < 16; ++i) lab.pixels[3 * i] = float(i) / 15.0f, lab.pixels[3 * i + 1] = 0.5f, lab.pixels[3 * i + 2] = 0.75f;
    const std::string labPath = filePath(dir, "lab.exr");
    writeImage(labPath, lab, {PixelFormat::Float, {"L", "a", "b"}});
    opt.channel = "L";
    const DepthMap l = loadDepthMap(labPath, opt);
    for (int i = 0; i < 16; ++i) QCOMPARE(l.depth.pixels[i], float(i) / 15.0f);
}

void TestDepth::unknownChannelRejected() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string path = filePath(dir, "rgb.exr");
    writeImage(path, Image(3, 3, 3, 0.5f), {PixelFormat::Float, {}});
    for (const char* name : {"Z", "3", "A", "depth"}) {
        DepthOptions opt;
        opt.channel = name;
        const auto e = errorFrom([&] { loadDepthMap(path, opt); });
        QVERIFY2(contains(e, path) && contains(e, std::string("'") + name + "'"),
                 qPrintable(QStringLiteral("channel %1: %2").arg(name).arg(e ? e->c_str() : "no error")));
    }
}

void TestDepth::nonFiniteValuesRejected() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    Image img(8, 6, 1, 0.5f);
    img.at(5, 1) = std::numeric_limits<float>::quiet_NaN();  // first in reading order
    img.at(3, 2) = std::numeric_limits<float>::quiet_NaN();
    img.at(0, 4) = std::numeric_limits<float>::infinity();
    const std::string path = filePath(dir, "nan.exr");
    writeImage(path, img, {PixelFormat::Float, {}});
    const auto e = errorFrom([&] { loadDepthMap(path); });
    QVERIFY2(contains(e, path), e ? e->c_str() : "no error");
    QVERIFY2(contains(e, "3 depth values"), e->c_str());
    QVERIFY2(contains(e, "first at pixel (5, 1)"), e->c_str());
}

void TestDepth::singlePixel() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string path = filePath(dir, "one.png");
    writeImage(path, Image(1, 1, 1, 128.0f / 255.0f), {PixelFormat::UInt8, {}});
    const DepthMap dm = loadDepthMap(path);
    QCOMPARE(dm.depth.width, 1);
    QCOMPARE(dm.depth.height, 1);
    QVERIFY(std::fabs(dm.depth.at(0, 0) - 128.0 / 255.0) <= 2.0 * std::numeric_limits<float>::epsilon());
}

void TestDepth::sizeLimit() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    DepthOptions opt;
    opt.limits.maxDimension = 32;
    for (auto [w, h] : {std::pair{40, 10}, std::pair{10, 40}}) {
        const std::string path = filePath(dir, w > h ? "wide.png" : "tall.png");
        writeImage(path, Image(w, h, 1, 0.5f), {PixelFormat::UInt8, {}});
        const auto e = errorFrom([&] { loadDepthMap(path, opt); });
        QVERIFY2(contains(e, path) && contains(e, "32"), e ? e->c_str() : "no error");
    }
    // Exactly at the limit is allowed.
    const std::string path = filePath(dir, "limit.png");
    writeImage(path, Image(32, 32, 1, 0.5f), {PixelFormat::UInt8, {}});
    QCOMPARE(loadDepthMap(path, opt).depth.width, 32);
}

void TestDepth::unreadableFilesNameTheFile() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string missing = filePath(dir, "missing.png");
    const std::string empty = filePath(dir, "empty.png");
    const std::string text = filePath(dir, "text.png");
    const std::string folder = filePath(dir, "folder.png");
    {
        QFile f(QString::fromStdString(empty));
        QVERIFY(f.open(QIODevice::WriteOnly));
    }
    {
        QFile f(QString::fromStdString(text));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.write("this is not an image\n");
    }
    QVERIFY(QDir().mkdir(QString::fromStdString(folder)));
    for (const std::string& p : {missing, empty, text, folder}) {
        const auto e = errorFrom([&] { loadDepthMap(p); });
        QVERIFY2(contains(e, p), qPrintable(QString::fromStdString(p + ": " + (e ? *e : "no error"))));
    }
    QVERIFY(contains(errorFrom([&] { loadDepthMap(missing); }), "not found"));
    QVERIFY(contains(errorFrom([&] { loadDepthMap(empty); }), "empty"));
    QVERIFY(contains(errorFrom([&] { loadDepthMap(folder); }), "folder"));
}

QTEST_APPLESS_MAIN(TestDepth)
#include "tst_depth.moc"
