// Horizon maps: analytic slopes (flat, a step, a box), the fast generator against the dense
// brute force, tiling wraps, shadows from the map against exact ray casts, cancellation, bad
// input, and the file/cache (a damaged entry is recomputed with a message).
#include "core/relief/HorizonMap.hpp"
#include "core/relief/HeightField.hpp"
#include "core/Error.hpp"

#include <QtTest>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

using namespace relievo;
namespace fs = std::filesystem;

namespace {

// A smooth random relief: a sum of a few sinusoids (tiles when `tiling`), plus bumps.
Image wavy(int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    struct Wave { int fx, fy; double a, ph; };
    std::vector<Wave> waves;
    for (int n = 0; n < 6; ++n) waves.push_back({int(1 + U(rng) * 4), int(U(rng) * 4), 0.08 * U(rng), 6.28 * U(rng)});
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double u = (x + 0.5) / w, v = (y + 0.5) / h;
            double d = 0.5;
            for (const Wave& q : waves) d += q.a * std::sin(2 * std::numbers::pi * (q.fx * u + q.fy * v) + q.ph);
            img.at(x, y) = float(std::clamp(d, 0.0, 1.0));
        }
    return img;
}

struct CancelAfter : Progress {
    mutable int calls = 0;
    int limit;
    double last = 0;
    explicit CancelAfter(int n) : limit(n) {}
    void report(double f) override { last = f; }
    bool cancelled() const override { return ++calls > limit; }
};

}  // namespace

class TestHorizonMap : public QObject {
    Q_OBJECT
private slots:
    void flatIsZero() {
        const Image flat(16, 12, 1, 0.4f);
        for (bool tiling : {false, true}) {
            HorizonMapOptions o;
            o.tiling = tiling;
            const HorizonMap m = computeHorizonMap(flat, o);
            QCOMPARE(m.sectors(), 16);
            for (float v : m.slopes.pixels) QCOMPARE(v, 0.0f);
        }
    }

    // A wall: depth 0.8 for u < 0.5, 0.2 beyond (x ≥ W/2). From the texel centre at distance
    // r0 from the last low texel's neighbour, the bilinear ramp between centres x = W/2−½ and
    // W/2+½ (texels) rises 0.6 over one texel; the steepest slope toward +u is the full rise seen
    // at the top of the ramp: 0.6 / dist(p, ramp top).
    void stepGivesHeightOverDistance() {
        const int W = 32, H = 8;
        Image img(W, H, 1);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) img.at(x, y) = x < W / 2 ? 0.8f : 0.2f;
        HorizonMapOptions o;
        o.sectors = 4;  // 0: +u, 1: +v, 2: −u, 3: −v
        const HorizonMap fast = computeHorizonMap(img, o), brute = computeHorizonMapBruteForce(img, o);
        for (int x = 0; x < W / 2; ++x) {
            // texel centres in texels: x + ½; the ramp top at W/2 + ½.
            const double dist = (W / 2 + 0.5 - (x + 0.5)) / W;  // plane widths
            const double want = 0.6 / dist;
            QVERIFY2(std::fabs(brute.slopes.at(x, 3, 0) - want) <= 1e-5 * want, qPrintable(QString::number(x)));
            QVERIFY2(std::fabs(fast.slopes.at(x, 3, 0) - want) <= 1e-5 * want, qPrintable(QString::number(x)));
            QCOMPARE(fast.slopes.at(x, 3, 1), 0.0f);  // along the wall nothing rises
            QCOMPARE(fast.slopes.at(x, 3, 2), 0.0f);  // away from it nothing rises
        }
        for (int x = W / 2; x < W; ++x)
            for (int j = 0; j < 4; ++j) QCOMPARE(fast.slopes.at(x, 3, j), 0.0f);  // on top
    }

    // A box (a single raised texel block) on a floor: the slope toward it from a floor texel is
    // its height over the distance to the nearest point of its top (the bilinear rim).
    void boxGivesHeightOverDistance() {
        const int W = 40;
        Image img(W, W, 1, 0.9f);
        for (int y = 18; y < 22; ++y)
            for (int x = 18; x < 22; ++x) img.at(x, y) = 0.3f;
        HorizonMapOptions o;
        o.sectors = 8;
        const HorizonMap fast = computeHorizonMap(img, o);
        // From (x, 20) west of the box toward +u: top starts at texel centre 18.
        for (int x = 2; x < 16; ++x) {
            const double want = 0.6 / ((18 - x) / double(W));
            QVERIFY2(std::fabs(fast.slopes.at(x, 20, 0) - want) <= 1e-4 * want, qPrintable(QString::number(x)));
        }
    }

    // The fast generator against the dense brute force, on smooth and rough maps, both edges.
    void fastMatchesBruteForce() {
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> U(0.0f, 1.0f);
        Image rough(24, 20, 1);
        for (float& v : rough.pixels) v = U(rng);
        Image rough160(160, 24, 1);
        for (float& v : rough160.pixels) v = 0.3f + 0.4f * U(rng);
        // 160 wide: most of each profile in the far field (steps of r/64).
        // White noise in the far field (rough160) is the hard case: a one-texel peak at distance r
        // is seen within r/128 of its top, so its tolerance is wider (stated in ALGORITHMS.md §11).
        for (const Image& img : {wavy(48, 40, 3), rough, wavy(160, 24, 9), rough160}) {
            const bool farNoise = &img == &rough160 || (img.width == 160 && img.pixels == rough160.pixels);
            for (bool tiling : {false, true}) {
                if (farNoise && tiling) continue;  // one edge mode is enough for the slow brute force
                HorizonMapOptions o;
                o.tiling = tiling;
                const HorizonMap fast = computeHorizonMap(img, o), brute = computeHorizonMapBruteForce(img, o);
                // As horizon elevations: what decides visibility. At depth scale 1 (13× the demo's
                // 0.075: errors at their largest) on average, and at the demo's scale at worst.
                double worst = 0, sum = 0;
                for (std::size_t i = 0; i < fast.slopes.pixels.size(); ++i) {
                    const double b = brute.slopes.pixels[i], f = fast.slopes.pixels[i];
                    sum += std::fabs(std::atan(f) - std::atan(b));
                    worst = std::max(worst, std::fabs(std::atan(0.075 * f) - std::atan(0.075 * b)));
                }
                const double meanDeg = sum / fast.slopes.pixels.size() * 180 / std::numbers::pi;
                const double worstDeg = worst * 180 / std::numbers::pi;
                qInfo("%dx%d tiling %d: mean |Δ elevation| %.4f° at scale 1, worst %.3f° at scale 0.075", img.width, img.height,
                      int(tiling), meanDeg, worstDeg);
                QVERIFY2(meanDeg < (farNoise ? 0.2 : 0.1), qPrintable(QString::number(meanDeg)));
                QVERIFY2(worstDeg < (farNoise ? 2.0 : 0.5), qPrintable(QString::number(worstDeg)));
            }
        }
    }

    // Tiling wraps: a ridge at the left edge is seen from the right edge looking +u.
    void tilingWraps() {
        const int W = 32;
        Image img(W, 4, 1, 0.9f);
        for (int y = 0; y < 4; ++y) img.at(0, y) = 0.1f;
        HorizonMapOptions o;
        o.sectors = 4;
        o.tiling = true;
        const HorizonMap wrap = computeHorizonMap(img, o);
        const double want = 0.8 / (2.0 / W);  // from texel W−2 to texel 0 (+W): two texels
        QVERIFY(std::fabs(wrap.slopes.at(W - 2, 1, 0) - want) <= 1e-4 * want);
        o.tiling = false;
        const HorizonMap clamp = computeHorizonMap(img, o);
        QCOMPARE(clamp.slopes.at(W - 2, 1, 0), 0.0f);  // clamped: nothing beyond the edge rises
        QVERIFY(clamp.slopes.at(W - 2, 1, 2) > 0.0f);  // it sees the ridge the other way
    }

    // Shadows from the map agree with exact ray casts (HeightField::firstHit) toward each light.
    void shadowsMatchRayCasts() {
        const Image img = wavy(64, 64, 11);
        HorizonMapOptions o;
        const HorizonMap m = computeHorizonMap(img, o);
        const HeightField hf(img, false);
        const double s = 0.2;
        int agree = 0, total = 0;
        for (double el : {15.0, 30.0, 50.0})
            for (double az = 0; az < 360; az += 37) {
                const double phi = az * std::numbers::pi / 180, e = el * std::numbers::pi / 180;
                const double Lx = std::cos(e) * std::cos(phi), Ly = std::cos(e) * std::sin(phi), Lz = std::sin(e);
                for (int y = 4; y < 60; y += 3)
                    for (int x = 4; x < 60; x += 3) {
                        const double u = (x + 0.5) / 64, v = (64 - 1 - y + 0.5) / 64, t = img.at(x, y);
                        // The ray from the light down to (u, v, t): entry at depth 0.
                        ReliefRay ray;
                        ray.du = -Lx * s / Lz;
                        ray.dv = -Ly * s / Lz;
                        ray.u0 = u - t * ray.du;
                        ray.v0 = v - t * ray.dv;
                        const RayHit hit = hf.firstHit(ray);
                        if (ray.u0 < 0 || ray.u0 > 1 || ray.v0 < 0 || ray.v0 > 1) continue;
                        const bool litExact = hit.t > t - 1e-4;
                        const bool litMap = Lz / std::hypot(Lx, Ly) > s * horizonSlopeAt(m, false, u, v, phi);
                        agree += litExact == litMap;
                        ++total;
                    }
            }
        qInfo("horizon-map visibility agrees with exact ray casts at %d of %d points", agree, total);
        QVERIFY(total > 1000);
        QVERIFY2(agree >= 0.97 * total, qPrintable(QString::number(double(agree) / total)));
    }

    void cancels() {
        const Image img = wavy(64, 64, 5);
        CancelAfter p(5);
        QVERIFY_THROWS_EXCEPTION(Cancelled, computeHorizonMap(img, {}, &p));
        struct Count : Progress {
            double last = -1;
            bool rising = true;
            void report(double f) override { rising = rising && f >= last; last = f; }
            bool cancelled() const override { return false; }
        } c;
        computeHorizonMap(img, {}, &c);
        QVERIFY(c.rising);
        QCOMPARE(c.last, 1.0);
    }

    void badInput() {
        HorizonMapOptions o;
        QVERIFY_THROWS_EXCEPTION(Error, computeHorizonMap(Image(), o));
        QVERIFY_THROWS_EXCEPTION(Error, computeHorizonMap(Image(4, 4, 3), o));
        o.sectors = 6;
        try {
            computeHorizonMap(Image(4, 4, 1), o);
            QFAIL("no error");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("multiple of 4"));
        }
        o.sectors = 8;
        Image nan(4, 4, 1);
        nan.at(1, 1) = std::nanf("");
        QVERIFY_THROWS_EXCEPTION(Error, computeHorizonMap(nan, o));
    }

    void fileAndCache() {
        QTemporaryDir dir;
        const std::string folder = dir.path().toStdString();
        const Image img = wavy(20, 16, 2);
        HorizonMapOptions o;
        o.sectors = 8;
        bool cached = true;
        std::string msg;
        const HorizonMap a = horizonMapFor(img, o, folder, nullptr, &cached, &msg);
        QVERIFY(!cached);
        const HorizonMap b = horizonMapFor(img, o, folder, nullptr, &cached, &msg);
        QVERIFY(cached);
        QVERIFY(a.slopes.pixels == b.slopes.pixels);
        // Damage the entry: flip a data byte.
        std::string path;
        for (const auto& e : fs::directory_iterator(folder)) path = e.path().string();
        {
            std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
            f.seekp(100);
            f.put('\x7f');
        }
        try {
            readHorizonMapFile(path);
            QFAIL("a damaged file was read");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("checksum"));
            QVERIFY(QString(e.what()).contains(QString::fromStdString(fs::path(path).filename().string())));
        }
        const HorizonMap c = horizonMapFor(img, o, folder, nullptr, &cached, &msg);
        QVERIFY(!cached);
        QVERIFY(QString::fromStdString(msg).contains("recomputed"));
        QVERIFY(c.slopes.pixels == a.slopes.pixels);
        // Not a horizon map at all; truncated.
        const std::string other = folder + "/other.rhz";
        std::ofstream(other) << "hello";
        QVERIFY_THROWS_EXCEPTION(Error, readHorizonMapFile(other));
        fs::resize_file(path, 80);
        try {
            readHorizonMapFile(path);
            QFAIL("a truncated file was read");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("truncated"));
        }
    }
};

QTEST_APPLESS_MAIN(TestHorizonMap)
#include "tst_horizonmap.moc"
