// HDR merge of bracketed exposures (docs/ALGORITHMS.md §6.1): a synthetic capture of
// a known linear scene through a known camera response, written as 8-bit files and read back;
// response recovery, the merge against the known radiance, the clip mask, exact linear (EXR)
// merges, response files, MTB alignment, EXIF exposure times and the errors for bad inputs.
#include "core/probe/Hdr.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"

#include <QTemporaryDir>
#include "ErrorMessages.hpp"

#include <QtTest>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int W = 96, H = 64;
constexpr int kExposures = 7;
constexpr int sunX = 70, sunY = 20, sunR = 3;

std::string filePath(const QTemporaryDir& dir, const std::string& name) { return dir.filePath(QString::fromStdString(name)).toStdString(); }

double exposureTime(int j) { return std::ldexp(1.0, j - 5); }  // 1/32 .. 2 s, 1-stop steps

bool inSun(int x, int y) { return (x - sunX) * (x - sunX) + (y - sunY) * (y - sunY) <= sunR * sunR; }

// The scene: 5 stops left to right, tinted per channel, a gentle vertical wave, a sun of 10^4.
double radiance(int x, int y, int c) {
    if (inSun(x, y)) return 1e4;
    static const double tint[3] = {1.0, 0.8, 0.6};
    return 0.04 * std::pow(2.0, 5.0 * x / (W - 1)) * tint[c] * (0.85 + 0.15 * std::sin(2 * kPi * y / H));
}

// The camera: u = x^(1/2.2), then an S-curve S(u) = u − a·sin(2πu)/(2π), a = 0.3 (monotonic).
constexpr double kS = 0.3;
double sCurve(double u) { return u - kS * std::sin(2 * kPi * u) / (2 * kPi); }
double response(double x) { return sCurve(std::pow(std::clamp(x, 0.0, 1.0), 1.0 / 2.2)); }
// f⁻¹(Z/255): the exposure x that gives code Z (bisection on the monotonic S-curve).
double inverseResponse(double z) {
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (sCurve(mid) < z ? lo : hi) = mid;
    }
    return std::pow(0.5 * (lo + hi), 2.2);
}

// A scene exposed for t seconds as 8-bit code values / 255: noise of 0.5 codes, clipped at the
// sensor's full well.
template <class F>
Image captureScene(F sceneRadiance, double t, std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, 0.5);
    Image im(W, H, 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c) {
                const double et = sceneRadiance(x, y, c) * t;
                const double n = noise(rng);
                const double z = et >= 1.0 ? 255.0 : std::clamp(std::round(255.0 * response(et) + n), 0.0, 255.0);
                im.at(x, y, c) = float(z / 255.0);
            }
    return im;
}

Image capture(int j, std::mt19937& rng) { return captureScene(radiance, exposureTime(j), rng); }

struct Series {
    std::vector<std::string> paths;
    std::vector<ExposureImage> exposures;
};

Series writeSeries(const QTemporaryDir& dir) {
    Series s;
    std::mt19937 rng(12345);
    for (int j = 0; j < kExposures; ++j) {
        const std::string p = filePath(dir, "exp" + std::to_string(j) + ".png");
        writeImage(p, capture(j, rng), WriteOptions(PixelFormat::UInt8));
        s.paths.push_back(p);
        s.exposures.push_back(readExposure(p, exposureTime(j)));
    }
    return s;
}

// An 8-bit JPEG (or TIFF) with ExposureTime, FNumber and ISO in its EXIF, written by OpenImageIO.
void writeWithExif(const std::string& path, const Image& im, float seconds) {
    auto out = OIIO::ImageOutput::create(path);
    QVERIFY(out);
    OIIO::ImageSpec spec(im.width, im.height, im.channels, OIIO::TypeDesc::UINT8);
    spec.attribute("ExposureTime", seconds);
    spec.attribute("FNumber", 8.0f);
    spec.attribute("Exif:ISOSpeedRatings", 200);
    spec.attribute("Make", "Relievo");
    spec.attribute("Model", "Synthetic");
    spec.attribute("CompressionQuality", 95);
    QVERIFY(out->open(path, spec));
    QVERIFY(out->write_image(OIIO::TypeDesc::FLOAT, im.pixels.data()));
    QVERIFY(out->close());
}

double percentile(std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

// A JSON array's values, comma-separated.
void appendValue(std::string& list, int index, const std::string& value) {
    if (index) list += ',';
    list += value;
}

class RecordProgress final : public Progress {
public:
    void report(double f) override { fractions.push_back(f); }
    bool cancelled() const override { return false; }
    std::vector<double> fractions;
};

class CancelAtOnce final : public Progress {
public:
    void report(double) override {}
    bool cancelled() const override { return true; }
};

}  // namespace

class TestHdr : public QObject {
    Q_OBJECT
private slots:
    void recoveredResponseMatchesCamera();
    void mergeMatchesRadiance();
    void linearFloatMergeIsExact();
    void responseRoundTripAndDamage();
    void alignRecoversShift();
    void exifExposureTime();
    void badInputs();
};

void TestHdr::recoveredResponseMatchesCamera() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Series s = writeSeries(dir);
    const ResponseCurve r = recoverResponse(s.exposures, 10.0, 100);
    for (int c = 0; c < 3; ++c) {
        QCOMPARE(r.g[c].size(), std::size_t(256));
        // Codes 20..245 within 2%; the darkest codes 10..19, where the log curve bends most and
        // the hat weight is small (so the smoothness term pulls hardest), within 3%.
        double maxErr = 0, maxDark = 0;
        int worst = -1;
        const double known128 = inverseResponse(128 / 255.0), rec128 = std::exp(double(r.g[c][128]));
        for (int z = 10; z <= 245; ++z) {
            const double known = inverseResponse(z / 255.0) / known128;
            const double rec = std::exp(double(r.g[c][z])) / rec128;
            const double err = std::abs(rec / known - 1.0);
            if (z < 20) maxDark = std::max(maxDark, err);
            else if (err > maxErr) maxErr = err, worst = z;
        }
        std::printf("response channel %d: max relative error %.4f at code %d (codes 20..245), %.4f (codes 10..19)\n", c,
                    maxErr, worst, maxDark);
        QVERIFY2(maxErr < 0.02, qPrintable(QString("channel %1: %2 at code %3").arg(c).arg(maxErr).arg(worst)));
        QVERIFY2(maxDark < 0.03, qPrintable(QString("channel %1: %2 in codes 10..19").arg(c).arg(maxDark)));
        for (int z = 1; z < 256; ++z) QVERIFY(r.g[c][z] >= r.g[c][z - 1]);
    }
}

void TestHdr::mergeMatchesRadiance() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Series s = writeSeries(dir);
    const ResponseCurve r = recoverResponse(s.exposures);
    const MergeResult m = mergeExposures(s.exposures, &r);
    QCOMPARE(m.hdr.width, W);
    QCOMPARE(m.hdr.height, H);
    QCOMPARE(m.hdr.channels, 3);
    QCOMPARE(m.clipMask.channels, 1);
    // The curve fixes g(128) = 0: radiance up to one global scale, taken as the median ratio.
    std::vector<double> ratios;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            if (!inSun(x, y))
                for (int c = 0; c < 3; ++c) ratios.push_back(m.hdr.at(x, y, c) / radiance(x, y, c));
    const double scale = percentile(ratios, 0.5);
    std::vector<double> errors;
    for (double q : ratios) errors.push_back(std::abs(q / scale - 1.0));
    const double med = percentile(errors, 0.5), p99 = percentile(errors, 0.99), worst = percentile(errors, 1.0);
    std::printf("merge with recovered response: relative error median %.4f, 99th %.4f, max %.4f\n", med, p99, worst);
    QVERIFY2(med < 0.02, qPrintable(QString::number(med)));
    QVERIFY2(p99 < 0.05, qPrintable(QString::number(p99)));
    // Ratios between pixels: across the 5-stop gradient and between channels.
    const int y = 40;
    const double across = (m.hdr.at(90, y, 1) / m.hdr.at(5, y, 1)) / (radiance(90, y, 1) / radiance(5, y, 1));
    const double tint = (m.hdr.at(48, y, 2) / m.hdr.at(48, y, 0)) / 0.6;
    std::printf("ratio checks: across the gradient %.4f, blue/red %.4f (1 = exact)\n", across, tint);
    QVERIFY2(std::abs(across - 1.0) < 0.03, qPrintable(QString::number(across)));
    QVERIFY2(std::abs(tint - 1.0) < 0.03, qPrintable(QString::number(tint)));
    // The clip mask: exactly the sun, which is saturated in every exposure.
    std::size_t sun = 0;
    for (int yy = 0; yy < H; ++yy)
        for (int x = 0; x < W; ++x) {
            QCOMPARE(m.clipMask.at(x, yy), inSun(x, yy) ? 1.0f : 0.0f);
            sun += inSun(x, yy) ? 1 : 0;
        }
    QCOMPARE(m.clippedPixels, sun);
    QCOMPARE(m.warnings.size(), std::size_t(1));
    // The sun takes the shortest exposure's value through the curve: exp(g(255))/Δt_min.
    QCOMPARE(m.hdr.at(sunX, sunY, 0), float(std::exp(double(r.g[0][255]) - std::log(exposureTime(0)))));
    // Linear merge of the same codes (no curve) is not the radiance: the S-curve and gamma remain.
    const MergeResult lin = mergeExposures(s.exposures, nullptr);
    QCOMPARE(lin.clippedPixels, sun);
    QCOMPARE(lin.hdr.at(sunX, sunY, 1), float(1.0 / exposureTime(0)));
    // Progress: non-decreasing from 0 to 1; cancellation.
    RecordProgress record;
    mergeExposures(s.exposures, &r, &record);
    QVERIFY(record.fractions.size() >= 2);
    QCOMPARE(record.fractions.front(), 0.0);
    QCOMPARE(record.fractions.back(), 1.0);
    QVERIFY(std::is_sorted(record.fractions.begin(), record.fractions.end()));
    CancelAtOnce cancel;
    bool cancelled = false;
    try {
        mergeExposures(s.exposures, &r, &cancel);
    } catch (const Cancelled&) {
        cancelled = true;
    }
    QVERIFY(cancelled);
}

void TestHdr::linearFloatMergeIsExact() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    std::vector<ExposureImage> ex;
    for (int j = 0; j < kExposures; ++j) {
        Image im(W, H, 3);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c) im.at(x, y, c) = float(std::min(1.0, radiance(x, y, c) * exposureTime(j)));
        const std::string p = filePath(dir, "lin" + std::to_string(j) + ".exr");
        writeImage(p, im, WriteOptions(PixelFormat::Float));
        ex.push_back(readExposure(p, exposureTime(j)));
        QVERIFY(ex.back().linear);
        QVERIFY(ex.back().isFloat);
    }
    const MergeResult m = mergeExposures(ex, nullptr);
    double maxErr = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c) {
                if (inSun(x, y)) {
                    QCOMPARE(m.hdr.at(x, y, c), float(1.0 / exposureTime(0)));  // clipped: shortest exposure, 1/Δt
                    QCOMPARE(m.clipMask.at(x, y), 1.0f);
                    continue;
                }
                maxErr = std::max(maxErr, std::abs(m.hdr.at(x, y, c) / radiance(x, y, c) - 1.0));
                QCOMPARE(m.clipMask.at(x, y), 0.0f);
            }
    std::printf("linear float merge: max relative error %.2e\n", maxErr);
    QVERIFY2(maxErr < 1e-5, qPrintable(QString::number(maxErr)));
    // A channel black in every exposure takes the longest exposure's value, 0, unflagged.
    std::vector<ExposureImage> dark = {ex[0], ex[1]};
    for (auto& e : dark) e.image.at(0, 0, 0) = 0.0f;
    const MergeResult d = mergeExposures(dark, nullptr);
    QCOMPARE(d.hdr.at(0, 0, 0), 0.0f);
    QCOMPARE(d.clipMask.at(0, 0), 0.0f);
    QCOMPARE(d.clippedPixels, m.clippedPixels);  // the sun only
    // Black in the short exposure, saturated in the long one (no weight anywhere): the shortest
    // saturated exposure's value, 1/Δt₁, flagged.
    std::vector<ExposureImage> mixed = {ex[0], ex[1]};
    mixed[0].image.at(1, 0, 2) = 0.0f;
    mixed[1].image.at(1, 0, 2) = 1.0f;
    const MergeResult mx = mergeExposures(mixed, nullptr);
    QCOMPARE(mx.hdr.at(1, 0, 2), float(1.0 / exposureTime(1)));
    QCOMPARE(mx.clipMask.at(1, 0), 1.0f);
}

void TestHdr::responseRoundTripAndDamage() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ResponseCurve r;
    r.camera = "Test Camera";
    for (int c = 0; c < 3; ++c)
        for (int z = 0; z < 256; ++z) r.g[c].push_back(float(std::log(inverseResponse(std::max(z, 1) / 255.0)) + 0.1 * c));
    const std::string p = filePath(dir, "camera.response.json");
    saveResponse(r, p);
    const ResponseCurve back = loadResponse(p);
    QCOMPARE(back.camera, r.camera);
    for (int c = 0; c < 3; ++c) QVERIFY(back.g[c] == r.g[c]);

    auto writeText = [&](const std::string& name, const std::string& text) {
        const std::string f = filePath(dir, name);
        std::ofstream(f) << text;
        return f;
    };
    const std::string truncated = writeText("truncated.json", R"({"format": "relievo-response", "version": 1, "g": {"r": [0, 1,)");
    auto e = errorFrom([&] { loadResponse(truncated); });
    QVERIFY2(contains(e, truncated) && contains(e, "damaged"), e ? e->c_str() : "no error");

    const std::string other = writeText("other.json", R"({"lights": []})");
    e = errorFrom([&] { loadResponse(other); });
    QVERIFY2(contains(e, other), e ? e->c_str() : "no error");

    std::string shortCurve = R"({"format": "relievo-response", "version": 1, "g": {"r": [0, 1], "g": [0, 1], "b": [0, 1]}})";
    const std::string sizes = writeText("sizes.json", shortCurve);
    e = errorFrom([&] { loadResponse(sizes); });
    QVERIFY2(contains(e, sizes) && contains(e, "256"), e ? e->c_str() : "no error");

    auto curveText = [](const std::string& rValues) {
        std::string inc;
        for (int z = 0; z < 256; ++z) appendValue(inc, z, std::to_string(z * 0.01));
        return R"({"format": "relievo-response", "version": 1, "g": {"r": [)" + rValues + R"(], "g": [)" + inc +
               R"(], "b": [)" + inc + "]}}";
    };
    std::string dec;
    for (int z = 0; z < 256; ++z) appendValue(dec, z, std::to_string(z == 100 ? 0.0 : z * 0.01));
    const std::string decreasing = writeText("decreasing.json", curveText(dec));
    e = errorFrom([&] { loadResponse(decreasing); });
    QVERIFY2(contains(e, decreasing) && contains(e, "decreases at code 100"), e ? e->c_str() : "no error");

    std::string withNull;
    for (int z = 0; z < 256; ++z) appendValue(withNull, z, z == 7 ? std::string("null") : std::to_string(z * 0.01));
    const std::string notNumber = writeText("null.json", curveText(withNull));
    e = errorFrom([&] { loadResponse(notNumber); });
    QVERIFY2(contains(e, notNumber) && contains(e, "not a number"), e ? e->c_str() : "no error");

    std::string huge;
    for (int z = 0; z < 256; ++z) appendValue(huge, z, z == 255 ? std::string("1e999") : std::to_string(z * 0.01));
    const std::string infinite = writeText("inf.json", curveText(huge));
    e = errorFrom([&] { loadResponse(infinite); });
    QVERIFY2(contains(e, infinite), e ? e->c_str() : "no error");

    e = errorFrom([&] { loadResponse(filePath(dir, "missing.json")); });
    QVERIFY2(contains(e, "missing.json"), e ? e->c_str() : "no error");
}

void TestHdr::alignRecoversShift() {
    // A textured scene (MTB needs edges in both directions): 6×6-pixel blocks of random
    // radiance over 4 stops, three exposures 2 stops apart.
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> stops(0.0, 4.0);
    std::vector<double> blocks(std::size_t((W / 6 + 1) * (H / 6 + 1)));
    for (double& b : blocks) b = 0.05 * std::pow(2.0, stops(rng));
    auto textured = [&](int x, int y, int c) { return blocks[std::size_t((y / 6) * (W / 6 + 1) + x / 6)] * (1.0 - 0.1 * c); };
    std::vector<ExposureImage> ex;
    for (int j = 0; j < 3; ++j) {
        ExposureImage e;
        e.image = captureScene(textured, 0.5 * std::ldexp(1.0, 2 * j), rng);
        e.exposure.path = "textured" + std::to_string(j);
        e.exposure.seconds = 0.5 * std::ldexp(1.0, 2 * j);
        ex.push_back(e);
    }
    const Image original = ex[2].image;
    // Exposure 2's content moved by (3, −2): image(x, y) = original(x − 3, y + 2).
    Image moved(W, H, 3);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int c = 0; c < 3; ++c) {
                const int sx = std::clamp(x - 3, 0, W - 1), sy = std::clamp(y + 2, 0, H - 1);
                moved.at(x, y, c) = original.at(sx, sy, c);
            }
    ex[2].image = moved;
    const auto shifts = alignExposures(ex, 4);
    QCOMPARE(shifts.size(), std::size_t(3));
    std::printf("MTB shifts: (%d, %d) (%d, %d) (%d, %d)\n", shifts[0].first, shifts[0].second, shifts[1].first,
                shifts[1].second, shifts[2].first, shifts[2].second);
    QCOMPARE(shifts[1], std::make_pair(0, 0));  // the middle exposure is the reference
    QCOMPARE(shifts[0], std::make_pair(0, 0));
    QCOMPARE(shifts[2], std::make_pair(-3, 2));  // moves the content back
    for (int y = 4; y < H - 4; ++y)
        for (int x = 4; x < W - 4; ++x) QCOMPARE(ex[2].image.at(x, y, 1), original.at(x, y, 1));
    QCOMPARE(ex[2].image.at(W - 1, 0, 0), 0.0f);  // uncovered border: 0 (weight 0 in the merge)
}

void TestHdr::exifExposureTime() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    std::mt19937 rng(7);
    // JPEG at 1/60 s. (OpenImageIO 2.4's JPEG writer stores 1/2, 1/16 ... as a rational that
    // reads back as infinity; readExposure takes a non-finite EXIF time as missing.)
    const std::string jpg = filePath(dir, "bracket.jpg");
    writeWithExif(jpg, capture(3, rng), 1.0f / 60.0f);
    const ExposureImage e = readExposure(jpg);
    QVERIFY(e.exposure.fromExif);
    QVERIFY2(std::abs(e.exposure.seconds * 60.0 - 1.0) < 1e-3, qPrintable(QString::number(e.exposure.seconds)));
    QCOMPARE(e.exposure.fNumber, 8.0);
    QCOMPARE(e.exposure.iso, 200.0);
    QCOMPARE(e.exposure.camera, std::string("Relievo Synthetic"));
    QCOMPARE(e.bitsPerChannel, 8);
    QVERIFY(!e.linear);
    QCOMPARE(e.image.channels, 3);
    std::printf("EXIF (JPEG): %g s, f/%g, ISO %g, camera '%s'\n", e.exposure.seconds, e.exposure.fNumber, e.exposure.iso,
                e.exposure.camera.c_str());
    // 8-bit TIFF at 1/16 s, exactly.
    const std::string tif = filePath(dir, "bracket.tif");
    writeWithExif(tif, capture(2, rng), 1.0f / 16.0f);
    const ExposureImage t = readExposure(tif);
    QVERIFY(t.exposure.fromExif);
    QCOMPARE(t.exposure.seconds, 1.0 / 16.0);
    // A time given by the caller wins over EXIF.
    const ExposureImage given = readExposure(jpg, 0.25);
    QCOMPARE(given.exposure.seconds, 0.25);
    QVERIFY(!given.exposure.fromExif);
}

void TestHdr::badInputs() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string a = filePath(dir, "a.png"), b = filePath(dir, "b.png"), small = filePath(dir, "small.png"),
                      grey = filePath(dir, "grey.png"), f = filePath(dir, "f.exr");
    writeImage(a, Image(32, 24, 3, 0.5f), WriteOptions(PixelFormat::UInt8));
    writeImage(b, Image(32, 24, 3, 0.25f), WriteOptions(PixelFormat::UInt8));
    writeImage(small, Image(16, 16, 3, 0.5f), WriteOptions(PixelFormat::UInt8));
    writeImage(grey, Image(32, 24, 1, 0.5f), WriteOptions(PixelFormat::UInt8));
    writeImage(f, Image(32, 24, 3, 0.5f), WriteOptions(PixelFormat::Float));

    // No EXIF and no time given.
    auto e = errorFrom([&] { readExposure(a); });
    QVERIFY2(contains(e, a) && contains(e, "no exposure time in its EXIF; give the times"), e ? e->c_str() : "no error");
    // Non-positive times.
    e = errorFrom([&] { readExposure(a, 0.0); });
    QVERIFY2(contains(e, a) && contains(e, "not positive"), e ? e->c_str() : "no error");
    e = errorFrom([&] { readExposure(a, -0.5); });
    QVERIFY2(contains(e, a) && contains(e, "not positive"), e ? e->c_str() : "no error");
    // Grey is expanded to RGB.
    const ExposureImage g = readExposure(grey, 0.1);
    QCOMPARE(g.image.channels, 3);
    QCOMPARE(g.image.at(3, 3, 2), g.image.at(3, 3, 0));

    const ExposureImage ea = readExposure(a, 0.1), eb = readExposure(b, 0.2);
    // Fewer than 2 exposures.
    e = errorFrom([&] { mergeExposures({ea}); });
    QVERIFY2(contains(e, a) && contains(e, "at least 2"), e ? e->c_str() : "no error");
    e = errorFrom([&] { mergeExposures({}); });
    QVERIFY2(contains(e, "at least 2"), e ? e->c_str() : "no error");
    // Mismatched sizes: both files and sizes.
    e = errorFrom([&] { mergeExposures({ea, readExposure(small, 0.4)}); });
    QVERIFY2(contains(e, a) && contains(e, small) && contains(e, "16×16") && contains(e, "32×24"), e ? e->c_str() : "no error");
    // Identical times.
    e = errorFrom([&] { mergeExposures({ea, readExposure(b, 0.1)}); });
    QVERIFY2(contains(e, a) && contains(e, b) && contains(e, "same exposure time"), e ? e->c_str() : "no error");
    // Channels that cannot be used.
    ExposureImage twoChannels = eb;
    twoChannels.image = Image(32, 24, 2, 0.5f);
    e = errorFrom([&] { mergeExposures({ea, twoChannels}); });
    QVERIFY2(contains(e, b) && contains(e, "2 channels"), e ? e->c_str() : "no error");
    const std::string five = filePath(dir, "five.exr");
    writeImage(five, Image(8, 8, 5, 0.5f), WriteOptions(PixelFormat::Float));
    e = errorFrom([&] { readExposure(five, 0.1); });
    QVERIFY2(contains(e, five) && contains(e, "5 channels"), e ? e->c_str() : "no error");
    // Mixing 8-bit with float.
    const ExposureImage ef = readExposure(f, 0.4);
    e = errorFrom([&] { mergeExposures({ea, ef}); });
    QVERIFY2(contains(e, a) && contains(e, f) && contains(e, "mix"), e ? e->c_str() : "no error");
    // Mixing 8-bit with 16-bit.
    const std::string sixteen = filePath(dir, "sixteen.png");
    writeImage(sixteen, Image(32, 24, 3, 0.5f), WriteOptions(PixelFormat::UInt16));
    const ExposureImage e16 = readExposure(sixteen, 0.4);
    QCOMPARE(e16.bitsPerChannel, 16);
    e = errorFrom([&] { mergeExposures({ea, e16}); });
    QVERIFY2(contains(e, a) && contains(e, sixteen) && contains(e, "16-bit"), e ? e->c_str() : "no error");
    // Non-positive time set by a caller.
    ExposureImage zero = eb;
    zero.exposure.seconds = 0;
    e = errorFrom([&] { mergeExposures({ea, zero}); });
    QVERIFY2(contains(e, b) && contains(e, "not positive"), e ? e->c_str() : "no error");
    // A response needs 8-bit inputs; recovery too.
    ResponseCurve r;
    for (int c = 0; c < 3; ++c)
        for (int z = 0; z < 256; ++z) r.g[c].push_back(float(z) / 255.0f);
    const ExposureImage ef2 = readExposure(f, 0.8);
    e = errorFrom([&] { mergeExposures({ef, ef2}, &r); });
    QVERIFY2(contains(e, f) && contains(e, "8-bit"), e ? e->c_str() : "no error");
    e = errorFrom([&] { recoverResponse({ef, ef2}); });
    QVERIFY2(contains(e, f) && contains(e, "8-bit"), e ? e->c_str() : "no error");
    // A valid pair merges.
    QVERIFY(!errorFrom([&] { mergeExposures({ea, eb}, &r); }));
}

QTEST_APPLESS_MAIN(TestHdr)
#include "tst_hdr.moc"
