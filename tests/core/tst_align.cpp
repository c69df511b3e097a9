// Two views → one probe (docs/ALGORITHMS.md §6 "Two views"): the rotation from point pairs,
// resampling a lat-long map through a rotation, automatic alignment by features and RANSAC, the
// blend and the automatic mask, and the errors for bad inputs. Every map is synthetic: a
// texture-rich HDR environment defined on the sphere, view B = the environment turned by a known
// rotation.
#include "core/probe/Align.hpp"
#include "core/Error.hpp"
#include "core/Progress.hpp"
#include "core/lighting/Probe.hpp"

#include "ErrorMessages.hpp"

#include <QtTest>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

glm::dmat3 rotX(double deg) {
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    return glm::transpose(glm::dmat3(1, 0, 0, 0, c, -s, 0, s, c));  // rows written, glm is column-major
}
glm::dmat3 rotY(double deg) {
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    return glm::transpose(glm::dmat3(c, 0, s, 0, 1, 0, -s, 0, c));
}
glm::dmat3 rotZ(double deg) {
    const double c = std::cos(deg * kDeg), s = std::sin(deg * kDeg);
    return glm::transpose(glm::dmat3(c, -s, 0, s, c, 0, 0, 0, 1));
}

// The known rotation of the tests: yaw 90° about z with a few degrees of pitch and roll.
glm::dmat3 trueRotation() { return rotZ(90.0) * rotY(4.0) * rotX(-3.0); }

// Angle of the rotation r1 · r2ᵀ, degrees.
double rotationError(const glm::dmat3& r1, const glm::dmat3& r2) {
    const glm::dmat3 d = r1 * glm::transpose(r2);
    const double c = std::clamp((d[0][0] + d[1][1] + d[2][2] - 1.0) / 2.0, -1.0, 1.0);
    return std::acos(c) / kDeg;
}

glm::dvec2 pixelOf(const glm::dvec3& w, int width, int height) {
    const double theta = std::acos(std::clamp(w.z, -1.0, 1.0));
    const double phi = std::atan2(w.y, -w.x);
    return {(phi / (2.0 * kPi) + 0.5) * width, theta / kPi * height};
}

glm::dvec3 randomDirection(std::mt19937& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    glm::dvec3 v;
    do v = {g(rng), g(rng), g(rng)};
    while (glm::length(v) < 1e-6);
    return glm::normalize(v);
}

// A texture-rich HDR environment on the sphere: a sky-to-ground gradient and many coloured caps
// of radius 1.5° to 9°, each with an off-centre inner spot (so that features have an orientation),
// a tenth of them bright (HDR, up to 40).
struct Environment {
    struct Cap {
        glm::dvec3 centre, spot;
        double cosRadius, cosSpot;
        glm::dvec3 colour, spotColour;
    };
    std::vector<Cap> caps;

    Environment() {
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (int k = 0; k < 700; ++k) {
            Cap c;
            c.centre = randomDirection(rng);
            const double radius = (1.5 + 7.5 * u(rng) * u(rng)) * kDeg;
            c.cosRadius = std::cos(radius);
            // The spot: a cap of 0.4 × the radius, centred 0.45 × the radius away.
            glm::dvec3 t = glm::normalize(glm::cross(c.centre, randomDirection(rng)));
            c.spot = glm::normalize(c.centre + std::tan(0.45 * radius) * t);
            c.cosSpot = std::cos(0.4 * radius);
            const double bright = u(rng) < 0.1 ? 5.0 + 35.0 * u(rng) : 0.1 + 1.5 * u(rng);
            c.colour = bright * glm::dvec3(0.2 + 0.8 * u(rng), 0.2 + 0.8 * u(rng), 0.2 + 0.8 * u(rng));
            c.spotColour = glm::dvec3(u(rng), u(rng), u(rng)) * (0.05 + 2.0 * u(rng));
            caps.push_back(c);
        }
    }

    glm::dvec3 operator()(const glm::dvec3& w) const {
        glm::dvec3 v = w.z > 0.0 ? glm::dvec3(0.3, 0.45, 0.8) * (0.4 + 0.6 * w.z) : glm::dvec3(0.25, 0.2, 0.15) * (1.0 + w.z);
        for (const Cap& c : caps)  // later caps cover earlier ones
            if (glm::dot(w, c.centre) > c.cosRadius) v = glm::dot(w, c.spot) > c.cosSpot ? c.spotColour : c.colour;
        return v;
    }

    // The map of this environment seen through r: pixel direction ω shows env(r·ω). 2×2 samples.
    Image render(int width, int height, const glm::dmat3& r) const {
        Image img(width, height, 3);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) {
                glm::dvec3 sum(0.0);
                for (int j = 0; j < 2; ++j)
                    for (int i = 0; i < 2; ++i)
                        sum += (*this)(r * probeDirection(x + 0.25 + 0.5 * i, y + 0.25 + 0.5 * j, width, height));
                for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(sum[c] / 4.0);
            }
        return img;
    }
};

constexpr int kW = 512, kH = 256;

const Image& viewA() {
    static const Image a = Environment().render(kW, kH, glm::dmat3(1.0));
    return a;
}
// B(ω) = A(r·ω): the convention of Align.hpp.
const Image& viewB() {
    static const Image b = Environment().render(kW, kH, trueRotation());
    return b;
}

// Pairs for features at random directions of B, projected exactly into both maps.
std::vector<PointPair> exactPairs(int n, int width, int height, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<PointPair> pairs;
    const glm::dmat3 r = trueRotation();
    while (int(pairs.size()) < n) {
        const glm::dvec3 wb = randomDirection(rng);
        if (std::abs(wb.z) > 0.9) continue;  // away from the poles, where a pixel is tiny in angle
        pairs.push_back({pixelOf(r * wb, width, height), pixelOf(wb, width, height)});
    }
    return pairs;
}

double sumSquares(const std::vector<PointPair>& pairs, const glm::dmat3& r, int w, int h) {
    double s = 0.0;
    for (const PointPair& p : pairs) {
        const glm::dvec3 d = probeDirection(p.a.x, p.a.y, w, h) - r * probeDirection(p.b.x, p.b.y, w, h);
        s += glm::dot(d, d);
    }
    return s;
}

double psnr(const Image& x, const Image& y, double peak) {
    double se = 0.0;
    for (std::size_t i = 0; i < x.pixels.size(); ++i) se += double(x.pixels[i] - y.pixels[i]) * (x.pixels[i] - y.pixels[i]);
    return 10.0 * std::log10(peak * peak / (se / double(x.pixels.size())));
}

}  // namespace

class TestAlign : public QObject {
    Q_OBJECT
private slots:
    void twoExactPairs();
    void twoNoisyPairs();
    void leastSquares();
    void badPairs();
    void rotateRoundTrip();
    void automatic();
    void automaticMasked();
    void automaticFails();
    void blend();
    void blendMask();
};

void TestAlign::twoExactPairs() {
    const auto pairs = exactPairs(2, kW, kH, 1);
    const Rotation r = rotationFromPairs(pairs, kW, kH);
    const double err = rotationError(r.r, trueRotation());
    qInfo("two exact pairs (%dx%d): rotation error %.2e deg, residual max %.2e deg", kW, kH, err, r.maxResidualDegrees);
    QVERIFY(err < 0.1);
    QVERIFY(err < 1e-6);
    QVERIFY(r.maxResidualDegrees < 1e-6);
    QCOMPARE(r.inliers, 2);
}

void TestAlign::twoNoisyPairs() {
    // One pixel of noise is 360°/W of azimuth, and two pairs γ apart turn the answer by about
    // noise / sin(γ/2): within 0.1° needs maps ~8k wide and features clicked ~90° apart.
    for (const int w : {2048, 8192}) {
        const int h = w / 2;
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> ang(0.0, 2.0 * kPi);
        double worst = 0.0, sum = 0.0;
        int trials = 0;
        for (std::uint32_t seed = 100; trials < 20; ++seed) {
            auto pairs = exactPairs(2, w, h, seed);
            const double gamma = std::acos(glm::dot(probeDirection(pairs[0].a.x, pairs[0].a.y, w, h),
                                                    probeDirection(pairs[1].a.x, pairs[1].a.y, w, h)));
            if (gamma < 80.0 * kDeg || gamma > 100.0 * kDeg) continue;  // the user clicks features well apart
            for (PointPair& p : pairs) {
                const double t1 = ang(rng), t2 = ang(rng);
                p.a += glm::dvec2(std::cos(t1), std::sin(t1));
                p.b += glm::dvec2(std::cos(t2), std::sin(t2));
            }
            const double e = rotationError(rotationFromPairs(pairs, w, h).r, trueRotation());
            worst = std::max(worst, e), sum += e, ++trials;
        }
        qInfo("two pairs 80-100 deg apart with 1 px noise (%dx%d): rotation error mean %.4f, worst %.4f deg", w, h,
              sum / trials, worst);
        // Scales as 1/W: at 8k the mean is well within 0.1°, the worst of 20 just about.
        QVERIFY(sum / trials < (w == 8192 ? 0.1 : 0.4));
        QVERIFY(worst < (w == 8192 ? 0.15 : 0.6));
    }
}

void TestAlign::leastSquares() {
    const int w = 4096, h = 2048;
    auto pairs = exactPairs(25, w, h, 11);
    std::mt19937 rng(5);
    std::normal_distribution<double> g(0.0, 1.5);
    for (PointPair& p : pairs) p.a += glm::dvec2(g(rng), g(rng)), p.b += glm::dvec2(g(rng), g(rng));
    const Rotation r = rotationFromPairs(pairs, w, h);
    const double err = rotationError(r.r, trueRotation());
    qInfo("25 pairs with 1.5 px noise (%dx%d): rotation error %.4f deg, residual rms %.4f max %.4f deg", w, h, err,
          r.rmsResidualDegrees, r.maxResidualDegrees);
    QVERIFY(err < 0.1);
    QCOMPARE(r.inliers, 25);
    QVERIFY(r.rmsResidualDegrees > 0.0 && r.rmsResidualDegrees <= r.maxResidualDegrees && r.maxResidualDegrees < 0.5);
    // A proper rotation...
    QVERIFY(std::abs(glm::determinant(r.r) - 1.0) < 1e-12);
    // ...and the least-squares one: every small turn about any axis increases Σ |ω_a − r ω_b|².
    const double best = sumSquares(pairs, r.r, w, h);
    for (const glm::dmat3& turn : {rotX(0.005), rotX(-0.005), rotY(0.005), rotY(-0.005), rotZ(0.005), rotZ(-0.005)}) {
        QVERIFY(sumSquares(pairs, turn * r.r, w, h) > best);
        QVERIFY(sumSquares(pairs, r.r * turn, w, h) > best);
    }
    QVERIFY(sumSquares(pairs, trueRotation(), w, h) > best);
}

void TestAlign::badPairs() {
    auto pairs = exactPairs(2, kW, kH, 1);
    auto e = errorFrom([&] { rotationFromPairs({pairs[0]}, kW, kH); });
    QVERIFY2(contains(e, "at least 2 point pairs") && contains(e, "got 1"), e ? e->c_str() : "no error");
    e = errorFrom([&] { rotationFromPairs({}, kW, kH); });
    QVERIFY2(contains(e, "got 0"), e ? e->c_str() : "no error");
    // Coincident: the same point twice in A.
    e = errorFrom([&] { rotationFromPairs({pairs[0], {pairs[0].a, pairs[1].b}}, kW, kH); });
    QVERIFY2(contains(e, "degenerate") && contains(e, "in A"), e ? e->c_str() : "no error");
    // Antipodal in B: (x, y) and (x ± W/2, H − y).
    const glm::dvec2 b0 = pairs[0].b, anti(std::fmod(b0.x + kW / 2.0, double(kW)), kH - b0.y);
    e = errorFrom([&] { rotationFromPairs({pairs[0], {pairs[1].a, anti}}, kW, kH); });
    QVERIFY2(contains(e, "degenerate") && contains(e, "in B"), e ? e->c_str() : "no error");
    // Outside the image, or not a number.
    e = errorFrom([&] { rotationFromPairs({pairs[0], {{kW + 3.0, 10.0}, pairs[1].b}}, kW, kH); });
    QVERIFY2(contains(e, "point pair 2") && contains(e, "outside") && contains(e, "512×256"), e ? e->c_str() : "no error");
    e = errorFrom([&] { rotationFromPairs({pairs[0], {pairs[1].a, {10.0, std::nan("")}}}, kW, kH); });
    QVERIFY2(contains(e, "point pair 2") && contains(e, "in B"), e ? e->c_str() : "no error");
    e = errorFrom([&] { rotationFromPairs(pairs, 0, kH); });
    QVERIFY2(contains(e, "0×256"), e ? e->c_str() : "no error");
    // The edges themselves are inside.
    QVERIFY(!errorFrom([&] { rotationFromPairs({{{0.0, 40.0}, {0.0, 40.0}}, {{double(kW), 200.0}, {double(kW), 200.0}}}, kW, kH); }));
}

void TestAlign::rotateRoundTrip() {
    const Image& e = viewA();
    const glm::dmat3 r = trueRotation();
    // Rotating A by rᵀ gives B (B(ω) = A(r ω)); compare with the analytic B.
    const auto t0 = std::chrono::steady_clock::now();
    const Image b = rotateLatLong(e, glm::transpose(r));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const Image back = rotateLatLong(b, r);
    float peak = 0.0f;
    for (float v : e.pixels) peak = std::max(peak, v);
    // Bilinear resampling blurs the caps' hard edges: PSNR against the peak (HDR, 40).
    const double pB = psnr(b, viewB(), peak), pBack = psnr(back, e, peak);
    // The same through an LDR view (values clamped to 1), what a person looks at.
    Image e1 = e, back1 = back;
    for (float& v : e1.pixels) v = std::min(v, 1.0f);
    for (float& v : back1.pixels) v = std::min(v, 1.0f);
    const double pLdr = psnr(back1, e1, 1.0);
    qInfo("rotateLatLong %dx%d 2x2: %.1f ms; PSNR vs analytic B %.1f dB, round trip %.1f dB (peak %.0f), %.1f dB clamped to 1",
          kW, kH, ms, pB, pBack, double(peak), pLdr);
    QVERIFY(pB > 35.0);
    QVERIFY(pBack > 32.0);
    QVERIFY(pLdr > 17.0);
    // A smooth environment (broad lobes, no hard edges) survives the round trip almost unchanged.
    Image smooth(kW, kH, 3);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const glm::dvec3 w = probeDirection(x + 0.5, y + 0.5, kW, kH);
            smooth.at(x, y, 0) = float(0.5 + 0.4 * w.z + 2.0 * std::exp(8.0 * (glm::dot(w, glm::normalize(glm::dvec3(1, 1, 0.3))) - 1.0)));
            smooth.at(x, y, 1) = float(0.5 + 0.3 * w.x * w.y);
            smooth.at(x, y, 2) = float(0.4 + 0.3 * w.y + std::exp(4.0 * (glm::dot(w, glm::dvec3(-1, 0, 0)) - 1.0)));
        }
    float smoothPeak = 0.0f;
    for (float v : smooth.pixels) smoothPeak = std::max(smoothPeak, v);
    const double pSmooth = psnr(rotateLatLong(rotateLatLong(smooth, glm::transpose(r)), r), smooth, smoothPeak);
    qInfo("round trip of a smooth environment: PSNR %.1f dB", pSmooth);
    QVERIFY(pSmooth > 45.0);
    // The identity with 1×1 samples reproduces the map (pixel centres map onto themselves).
    const Image same = rotateLatLong(e, glm::dmat3(1.0), 1);
    double worst = 0.0;
    for (std::size_t i = 0; i < e.pixels.size(); ++i) worst = std::max(worst, double(std::abs(same.pixels[i] - e.pixels[i])));
    QVERIFY2(worst < 1e-3, std::to_string(worst).c_str());
    // A yaw by exactly one pixel column is a shift (R_z(β) maps φ to φ − β, so out(φ) = B(φ + β)),
    // wrapping at the seam.
    const Image shifted = rotateLatLong(e, rotZ(360.0 / kW), 1);
    double shiftErr = 0.0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            shiftErr = std::max(shiftErr, double(std::abs(shifted.at(x, y, 1) - e.at((x + 1) % kW, y, 1))));
    QVERIFY2(shiftErr < 1e-3, std::to_string(shiftErr).c_str());
    // Not a rotation, bad supersampling.
    auto err = errorFrom([&] { rotateLatLong(e, glm::dmat3(2.0)); });
    QVERIFY2(contains(err, "not a rotation"), err ? err->c_str() : "no error");
    err = errorFrom([&] { rotateLatLong(e, glm::dmat3(1.0, 0, 0, 0, 1, 0, 0, 0, -1)); });
    QVERIFY2(contains(err, "not a rotation"), err ? err->c_str() : "no error");
    err = errorFrom([&] { rotateLatLong(e, r, 0); });
    QVERIFY2(contains(err, "supersampling 0"), err ? err->c_str() : "no error");
    err = errorFrom([&] { rotateLatLong(Image(), r); });
    QVERIFY2(contains(err, "empty"), err ? err->c_str() : "no error");
}

void TestAlign::automatic() {
    const Image& a = viewA();
    const Image& b = viewB();
    const auto t0 = std::chrono::steady_clock::now();
    const Rotation r = alignAutomatically(a, b);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double err = rotationError(r.r, trueRotation());
    qInfo("automatic (%dx%d, SIFT + RANSAC): rotation error %.3f deg, %d inliers, residual rms %.3f max %.3f deg, %.0f ms", kW,
          kH, err, r.inliers, r.rmsResidualDegrees, r.maxResidualDegrees, ms);
    QVERIFY(err < 0.3);
    QVERIFY(r.inliers >= 30);
    QVERIFY(r.rmsResidualDegrees < 0.5 && r.maxResidualDegrees <= 1.0 + 1e-6);  // inliers lie within 1°
    // Deterministic: the same answer twice.
    const Rotation again = alignAutomatically(a, b);
    QCOMPARE(again.inliers, r.inliers);
    double diff = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) diff = std::max(diff, std::abs(again.r[c][k] - r.r[c][k]));
    QVERIFY2(diff < 1e-12, std::to_string(diff).c_str());
}

void TestAlign::automaticMasked() {
    // Features only where each view is well sampled: here a band of ±50° about the equator.
    Image mask(kW, kH, 1, 0.0f);
    for (int y = kH * 2 / 9; y < kH * 7 / 9; ++y)
        for (int x = 0; x < kW; ++x) mask.at(x, y) = 1.0f;
    AutoAlignOptions o;
    o.maskA = mask;
    o.maskB = mask;
    const Rotation r = alignAutomatically(viewA(), viewB(), o);
    const double err = rotationError(r.r, trueRotation());
    qInfo("automatic with masks: rotation error %.3f deg, %d inliers", err, r.inliers);
    QVERIFY(err < 0.3);
    // A mask of the wrong size.
    o.maskB = Image(kW / 2, kH / 2, 1, 1.0f);
    const auto e = errorFrom([&] { alignAutomatically(viewA(), viewB(), o); });
    QVERIFY2(contains(e, "mask B") && contains(e, "256×128") && contains(e, "512×256"), e ? e->c_str() : "no error");
}

void TestAlign::automaticFails() {
    // Featureless maps: no rotation can be found, the user is told to click pairs.
    const Image flat(kW, kH, 3, 0.5f);
    auto e = errorFrom([&] { alignAutomatically(flat, flat); });
    QVERIFY2(contains(e, "too few matching features (0)") && contains(e, "click two point pairs"), e ? e->c_str() : "no error");
    // Unrelated textures: matches, if any, do not agree on one rotation.
    Image noise(kW, kH, 3);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : noise.pixels) v = u(rng);
    e = errorFrom([&] { alignAutomatically(viewA(), noise); });
    QVERIFY2(contains(e, "too few matching features"), e ? e->c_str() : "no error");
    // Progress is reported in order, and a cancelled job stops.
    struct Recorder : Progress {
        std::vector<double> seen;
        bool stop = false;
        void report(double f) override { seen.push_back(f); }
        bool cancelled() const override { return stop; }
    } rec;
    alignAutomatically(viewA(), viewB(), {}, &rec);
    QVERIFY(rec.seen.size() >= 3 && rec.seen.front() == 0.0 && rec.seen.back() == 1.0);
    QVERIFY(std::is_sorted(rec.seen.begin(), rec.seen.end()));
    rec.stop = true;
    bool cancelled = false;
    try {
        alignAutomatically(viewA(), viewB(), {}, &rec);
    } catch (const Cancelled&) {
        cancelled = true;
    }
    QVERIFY(cancelled);
    // Different sizes.
    e = errorFrom([&] { alignAutomatically(viewA(), Image(256, 128, 3, 1.0f)); });
    QVERIFY2(contains(e, "512×256") && contains(e, "256×128"), e ? e->c_str() : "no error");
}

void TestAlign::blend() {
    const int w = 64, h = 32;
    Image a(w, h, 3), b(w, h, 3), c1(w, h, 1), c3(w, h, 3);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : a.pixels) v = 10.0f * u(rng);
    for (float& v : b.pixels) v = 10.0f * u(rng);
    for (float& v : c1.pixels) v = u(rng);
    for (float& v : c3.pixels) v = u(rng);
    const Image out1 = blendProbes(a, b, c1), out3 = blendProbes(a, b, c3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float m1 = c1.at(x, y);
            const float m3 = 0.2125f * c3.at(x, y, 0) + 0.7154f * c3.at(x, y, 1) + 0.0721f * c3.at(x, y, 2);
            for (int c = 0; c < 3; ++c) {
                QCOMPARE(out1.at(x, y, c), a.at(x, y, c) * m1 + b.at(x, y, c) * (1.0f - m1));
                QCOMPARE(out3.at(x, y, c), a.at(x, y, c) * m3 + b.at(x, y, c) * (1.0f - m3));
            }
        }
    // C = 1 gives A, C = 0 gives B exactly.
    QVERIFY(blendProbes(a, b, Image(w, h, 1, 1.0f)).pixels == a.pixels);
    QVERIFY(blendProbes(a, b, Image(w, h, 4, 0.0f)).pixels == b.pixels);
    // Errors name both sizes.
    auto e = errorFrom([&] { blendProbes(a, Image(w, h + 1, 3), c1); });
    QVERIFY2(contains(e, "64×32") && contains(e, "64×33"), e ? e->c_str() : "no error");
    e = errorFrom([&] { blendProbes(a, b, Image(32, 16, 1)); });
    QVERIFY2(contains(e, "mask is 32×16") && contains(e, "64×32"), e ? e->c_str() : "no error");
    e = errorFrom([&] { blendProbes(a, b, Image(w, h, 5)); });
    QVERIFY2(contains(e, "5 channels") && contains(e, "1 to 4"), e ? e->c_str() : "no error");
    e = errorFrom([&] { blendProbes(a, Image(w, h, 4), c1); });
    QVERIFY2(contains(e, "3 channels") && contains(e, "4 channels"), e ? e->c_str() : "no error");
    Image bad = c1;
    bad.at(5, 7) = std::nanf("");
    e = errorFrom([&] { blendProbes(a, b, bad); });
    QVERIFY2(contains(e, "non-finite") && contains(e, "(5, 7)"), e ? e->c_str() : "no error");
}

void TestAlign::blendMask() {
    // View A's camera looks along −x (the centre column); B was taken 90° around, looking along +y.
    const glm::dvec3 fa(-1, 0, 0), fb(0, 1, 0);
    const double rim = 30.0, cam = 12.0;
    const Image c = proposeBlendMask(kW, kH, fa, fb, rim, cam, 20.0);
    QCOMPARE(c.channels, 1);
    int zeros = 0, ones = 0, mixed = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const float v = c.at(x, y);
            QVERIFY(v >= 0.0f && v <= 1.0f);
            const glm::dvec3 w = probeDirection(x + 0.5, y + 0.5, kW, kH);
            const double toRimA = std::acos(std::clamp(glm::dot(w, fa), -1.0, 1.0)) / kDeg;
            const double toRimB = std::acos(std::clamp(glm::dot(w, fb), -1.0, 1.0)) / kDeg;
            if (toRimA < rim || 180.0 - toRimA < cam) {  // A bad: all B
                QCOMPARE(v, 0.0f);
                ++zeros;
            }
            if (toRimB < rim || 180.0 - toRimB < cam) {  // B bad: all A
                QCOMPARE(v, 1.0f);
                ++ones;
            }
            if (v > 0.05f && v < 0.95f) ++mixed;
        }
    qInfo("blend mask: %d pixels all B, %d all A, %d mixed", zeros, ones, mixed);
    QVERIFY(zeros > 1000 && ones > 1000 && mixed > 1000);
    // The mask feeds blendProbes directly.
    QVERIFY(!errorFrom([&] { blendProbes(viewA(), viewB(), c); }));
    auto e = errorFrom([&] { proposeBlendMask(kW, kH, glm::dvec3(0.0), fb); });
    QVERIFY2(contains(e, "camera direction"), e ? e->c_str() : "no error");
    e = errorFrom([&] { proposeBlendMask(0, kH, fa, fb); });
    QVERIFY2(contains(e, "0×256"), e ? e->c_str() : "no error");
}

QTEST_APPLESS_MAIN(TestAlign)
#include "tst_align.moc"
