// Albedo from a flash / no-flash pair (ALGORITHMS.md §2): (If - Id) / Ic per pixel and channel,
// clamped to [0,1], with errors that name both images when their sizes differ.
#include "core/image/Albedo.hpp"
#include "core/Error.hpp"

#include "ErrorMessages.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>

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

QTEST_APPLESS_MAIN(TestAlbedo)
#include "tst_albedo.moc"
