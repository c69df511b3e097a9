// Albedo from a flash / no-flash pair (ALGORITHMS.md §2): (If - Id) / Ic per pixel and channel,
// clamped to [0,1], with errors that name both images when their sizes differ.
#include "core/image/Albedo.hpp"
#include "core/Error.hpp"
#include "core/image/ColorMap.hpp"

#include "ErrorMessages.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include <QTemporaryDir>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

Image randomImage(int w, int h, int c, float lo, float hi, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(lo, hi);
    Image img(w, h, c);
    for (float& v : img.pixels) v = u(rng);
    return img;
}

}  // namespace

class TestAlbedo : public QObject {
    Q_OBJECT

private slots:
    void perPixelPerChannelClamped();
    void singleChannelCalibrationBroadcasts();
    void nonPositiveCalibrationGivesZeroAndIsCounted();
    void sizeMismatchNamesBothImages();
    void channelMismatchNamesTheImages();
    void albedoThroughSixteenBitPngReadsBackAsComputed();
    void albedoThroughExrIsExact();
    void integerInputsAreLinearised_data();
    void integerInputsAreLinearised();
    void fileThatSaysLinearIsTakenAsLinear();
    void alphaIsNeverEncoded();
};

void TestAlbedo::perPixelPerChannelClamped() {
    std::mt19937 rng(3);
    // Ranges chosen so that all three cases occur: in range, negative (flash darker than
    // daylight: noise) clamped to 0, and above 1 (calibration too dark) clamped to 1.
    const Image flash = randomImage(9, 5, 3, 0.0f, 2.0f, rng);
    const Image noFlash = randomImage(9, 5, 3, 0.0f, 0.6f, rng);
    const Image cal = randomImage(9, 5, 3, 0.2f, 2.0f, rng);
    const AlbedoResult r = albedoFromFlash(flash, noFlash, cal);
    QCOMPARE(r.albedo.width, 9);
    QCOMPARE(r.albedo.height, 5);
    QCOMPARE(r.albedo.channels, 3);
    QCOMPARE(r.undefinedPixels, std::size_t(0));
    int low = 0, high = 0, mid = 0;
    for (std::size_t i = 0; i < flash.pixels.size(); ++i) {
        const double raw = (double(flash.pixels[i]) - noFlash.pixels[i]) / cal.pixels[i];
        const double want = std::clamp(raw, 0.0, 1.0);
        QVERIFY2(std::fabs(r.albedo.pixels[i] - want) <= 1e-6,
                 qPrintable(QStringLiteral("value %1: %2 vs %3").arg(i).arg(r.albedo.pixels[i]).arg(want)));
        (raw < 0.0 ? low : raw > 1.0 ? high : mid)++;
    }
    QVERIFY(low > 0 && high > 0 && mid > 0);  // every branch of the clamp was exercised
}

void TestAlbedo::singleChannelCalibrationBroadcasts() {
    // A grey calibration target measured in one channel divides every colour channel.
    std::mt19937 rng(4);
    const Image flash = randomImage(6, 4, 3, 0.5f, 1.0f, rng);
    const Image noFlash = randomImage(6, 4, 3, 0.0f, 0.4f, rng);
    const Image cal = randomImage(6, 4, 1, 0.7f, 1.5f, rng);
    const AlbedoResult r = albedoFromFlash(flash, noFlash, cal);
    QCOMPARE(r.albedo.channels, 3);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 6; ++x)
            for (int c = 0; c < 3; ++c) {
                const double want =
                    std::clamp((double(flash.at(x, y, c)) - noFlash.at(x, y, c)) / cal.at(x, y, 0), 0.0, 1.0);
                QVERIFY(std::fabs(r.albedo.at(x, y, c) - want) <= 1e-6);
            }
}

void TestAlbedo::nonPositiveCalibrationGivesZeroAndIsCounted() {
    // No calibration light means no albedo: 0, never a division by zero, counted per pixel.
    Image flash(4, 3, 3, 0.8f), noFlash(4, 3, 3, 0.2f), cal(4, 3, 3, 1.0f);
    cal.at(0, 0, 0) = 0.0f;                                          // one channel of pixel (0,0)
    cal.at(2, 1, 0) = cal.at(2, 1, 1) = cal.at(2, 1, 2) = -0.5f;     // all of pixel (2,1)
    cal.at(3, 2, 1) = std::numeric_limits<float>::quiet_NaN();      // not a usable value either
    const AlbedoResult r = albedoFromFlash(flash, noFlash, cal);
    QCOMPARE(r.undefinedPixels, std::size_t(3));
    QCOMPARE(r.albedo.at(0, 0, 0), 0.0f);
    QVERIFY(std::fabs(r.albedo.at(0, 0, 1) - 0.6f) <= 1e-6);  // the other channels are still defined
    for (int c = 0; c < 3; ++c) QCOMPARE(r.albedo.at(2, 1, c), 0.0f);
    QCOMPARE(r.albedo.at(3, 2, 1), 0.0f);
    QVERIFY(std::fabs(r.albedo.at(1, 1, 2) - 0.6f) <= 1e-6);
    // A one-channel calibration at 0 kills the whole pixel, once.
    Image grey(4, 3, 1, 1.0f);
    grey.at(1, 2) = 0.0f;
    const AlbedoResult g = albedoFromFlash(flash, noFlash, grey);
    QCOMPARE(g.undefinedPixels, std::size_t(1));
    for (int c = 0; c < 3; ++c) QCOMPARE(g.albedo.at(1, 2, c), 0.0f);
}

void TestAlbedo::sizeMismatchNamesBothImages() {
    const Image a(4, 3, 3, 0.5f), wider(5, 3, 3, 0.5f), taller(4, 6, 3, 0.5f), calTall(4, 6, 1, 1.0f);
    auto e = errorFrom([&] { albedoFromFlash(a, wider, a, "flash.exr", "daylight.exr", "white.exr"); });
    QVERIFY2(contains(e, "flash.exr") && contains(e, "daylight.exr") && contains(e, "5x3") && contains(e, "4x3"),
             e ? e->c_str() : "no error");
    e = errorFrom([&] { albedoFromFlash(a, taller, a, "flash.exr", "daylight.exr", "white.exr"); });
    QVERIFY2(contains(e, "flash.exr") && contains(e, "daylight.exr") && contains(e, "4x6"), e ? e->c_str() : "no error");
    e = errorFrom([&] { albedoFromFlash(a, a, calTall, "flash.exr", "daylight.exr", "white.exr"); });
    QVERIFY2(contains(e, "white.exr") && contains(e, "flash.exr") && contains(e, "4x6"), e ? e->c_str() : "no error");
}

void TestAlbedo::channelMismatchNamesTheImages() {
    const Image rgb(4, 3, 3, 0.5f), grey(4, 3, 1, 0.5f), two(4, 3, 2, 1.0f);
    auto e = errorFrom([&] { albedoFromFlash(rgb, grey, rgb, "f.exr", "d.exr", "c.exr"); });
    QVERIFY2(contains(e, "f.exr") && contains(e, "d.exr"), e ? e->c_str() : "no error");
    e = errorFrom([&] { albedoFromFlash(rgb, rgb, two, "f.exr", "d.exr", "c.exr"); });
    QVERIFY2(contains(e, "c.exr"), e ? e->c_str() : "no error");
}

namespace {

// A ramp of linear albedos 0..1 with 0.5 exactly at pixel (5, 0), in three distinct channels.
Image albedoRamp() {
    Image a(11, 3, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 11; ++x) {
            a.at(x, y, 0) = float(x) / 10.0f;
            a.at(x, y, 1) = y == 0 ? float(x) / 10.0f : 0.5f;
            a.at(x, y, 2) = y == 2 ? 1.0f - float(x) / 10.0f : float(x) / 10.0f;
        }
    return a;
}

}  // namespace

// The studio loads a colour map as sRGB when the file is integer: an albedo written to a 16-bit
// PNG must come back as the albedo (the old writer stored linear values: 0.5 came back 0.214).
void TestAlbedo::albedoThroughSixteenBitPngReadsBackAsComputed() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("albedo.png").toStdString();
    const Image a = albedoRamp();
    saveAlbedo(path, a);
    const ImageInfo info = probeImage(path);
    QCOMPARE(info.bitsPerChannel, 16);
    QVERIFY(!info.isFloat);
    const ColorMap cm = loadColorMap(path);
    QCOMPARE(cm.noDataPixels, std::size_t(0));
    double worst = 0.0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::fabs(cm.rgba.at(x, y, c) - a.at(x, y, c))));
    qInfo("16-bit PNG round trip: largest error %.2e; 0.5 reads back as %.6f", worst, double(cm.rgba.at(5, 0, 0)));
    QVERIFY(std::fabs(cm.rgba.at(5, 0, 0) - 0.5f) <= 1.0f / 255.0f);
    QVERIFY(worst <= 1.0 / 255.0);
    // The file holds sRGB-encoded values (what any viewer shows), not the linear ones.
    const Image raw = readImage(path);
    QVERIFY(std::fabs(raw.at(5, 0, 0) - linearToSrgb(0.5f)) <= 1.0f / 65535.0f);
}

void TestAlbedo::albedoThroughExrIsExact() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("albedo.exr").toStdString();
    Image a = albedoRamp();
    a.at(3, 1, 2) = 0.123456789f;  // not representable in half: the file must hold floats
    saveAlbedo(path, a);
    const ColorMap cm = loadColorMap(path);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c) QCOMPARE(cm.rgba.at(x, y, c), a.at(x, y, c));
    QCOMPARE(readImage(path).pixels, a.pixels);
}

// Flash and no-flash photographs in 8-bit sRGB (PNG, JPEG) are decoded to linear before the
// difference; the calibration is a linear EXR. albedo = lin(flash) - lin(noflash).
void TestAlbedo::integerInputsAreLinearised_data() {
    QTest::addColumn<QString>("ext");
    QTest::addColumn<double>("tolerance");  // in sRGB code values (JPEG: YCbCr rounding of a flat colour)
    QTest::newRow("png") << QStringLiteral(".png") << 0.0;
    QTest::newRow("jpg") << QStringLiteral(".jpg") << 3.0;
}
void TestAlbedo::integerInputsAreLinearised() {
    QFETCH(QString, ext);
    QFETCH(double, tolerance);
    QTemporaryDir dir;
    auto file = [&](const char* name) { return dir.filePath(QString(name) + ext).toStdString(); };
    const int flashCode[3] = {188, 140, 220}, noFlashCode[3] = {0, 30, 100};
    Image flash(16, 8, 3), noFlash(16, 8, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) {
                flash.at(x, y, c) = float(flashCode[c]) / 255.0f;
                noFlash.at(x, y, c) = float(noFlashCode[c]) / 255.0f;
            }
    writeImage(file("flash"), flash, {PixelFormat::UInt8});
    writeImage(file("noflash"), noFlash, {PixelFormat::UInt8});
    const std::string cal = dir.filePath("white.exr").toStdString(), out = dir.filePath("albedo.exr").toStdString();
    writeImage(cal, Image(16, 8, 3, 1.0f));
    const AlbedoResult r = computeAlbedoFiles(file("flash"), file("noflash"), cal, out);
    QCOMPARE(r.undefinedPixels, std::size_t(0));
    const Image a = readImage(out);
    QCOMPARE(a.width, 16);
    for (int c = 0; c < 3; ++c) {
        auto lin = [](double code) { return double(srgbToLinear(float(std::clamp(code, 0.0, 255.0) / 255.0))); };
        // Bounds over the tolerated code values of both photographs.
        const double lo = lin(flashCode[c] - tolerance) - lin(noFlashCode[c] + tolerance);
        const double hi = lin(flashCode[c] + tolerance) - lin(noFlashCode[c] - tolerance);
        const double linearAsRead = (flashCode[c] - noFlashCode[c]) / 255.0;  // the old, wrong answer
        QVERIFY(linearAsRead > hi + 0.05 || linearAsRead < lo - 0.05);        // the test can tell them apart
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 16; ++x)
                QVERIFY2(a.at(x, y, c) >= lo - 1e-6 && a.at(x, y, c) <= hi + 1e-6,
                         qPrintable(QStringLiteral("channel %1: %2 not in [%3, %4]").arg(c).arg(a.at(x, y, c)).arg(lo).arg(hi)));
    }
    // Read on its own, an sRGB photograph decodes the same way.
    const Image f = readColorImage(file("flash"));
    QVERIFY(std::fabs(f.at(3, 3, 0) - srgbToLinear(188.0f / 255.0f)) <= (tolerance > 0 ? 0.02 : 1e-6));
}

void TestAlbedo::fileThatSaysLinearIsTakenAsLinear() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("linear16.png").toStdString();
    writeImage(path, Image(4, 4, 3, 0.5f), {PixelFormat::UInt16, {}, {{"oiio:ColorSpace", "Linear"}}});
    ImageInfo info;
    const Image img = readColorImage(path, &info);
    QVERIFY(!isSrgbEncoded(info));
    QVERIFY(std::fabs(img.at(1, 1, 1) - 0.5f) <= 1.0f / 65535.0f);
    QVERIFY(std::fabs(loadColorMap(path).rgba.at(2, 2, 0) - 0.5f) <= 1.0f / 65535.0f);
}

void TestAlbedo::alphaIsNeverEncoded() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("rgba.png").toStdString();
    Image img(3, 2, 4, 0.5f);
    writeColorImage(path, img, PixelFormat::UInt16);
    const Image raw = readImage(path);
    QVERIFY(std::fabs(raw.at(1, 1, 0) - linearToSrgb(0.5f)) <= 1.0f / 65535.0f);
    QVERIFY(std::fabs(raw.at(1, 1, 3) - 0.5f) <= 1.0f / 65535.0f);
    const Image back = readColorImage(path);
    for (int c = 0; c < 4; ++c) QVERIFY(std::fabs(back.at(2, 0, c) - 0.5f) <= 1e-4f);
}

QTEST_APPLESS_MAIN(TestAlbedo)
#include "tst_albedo.moc"
