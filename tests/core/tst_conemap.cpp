// Cone maps: the fast generator equals the brute force; cone stepping with either map, filtered
// as the shader filters it, never passes the exact first intersection; relaxed >= conservative;
// cancellation and the cache.
#include "core/cones/ConeMap.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/relief/HeightField.hpp"
#include "core/relief/RoughMaps.hpp"
#include "core/relief/ReliefSearch.hpp"

#include <QtTest>

#include <atomic>
#include <chrono>
#include <limits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

using namespace relievo;

namespace {

Image randomMap(int w, int h, std::uint32_t seed, bool spiky = false) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h, 1);
    for (float& v : img.pixels) v = spiky ? (u(rng) < 0.08f ? u(rng) * 0.2f : 0.8f + 0.2f * u(rng)) : u(rng);
    return img;
}

Image analytic(int n, int kind) {
    Image img(n, n, 1);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double u = (i + 0.5) / n - 0.5, v = (j + 0.5) / n - 0.5;
            double d;
            if (kind == 0) d = 2.0 * std::max(std::fabs(u), std::fabs(v));                 // pyramid
            else if (kind == 1) d = u * u + v * v < 0.1 ? 0.9 - 8.0 * (u * u + v * v) : 0.1;  // dome in a floor
            else d = u < 0 ? 0.2 : 0.8;                                                      // step
            img.at(i, j) = float(std::clamp(d, 0.0, 1.0));
        }
    return img;
}

double maxDifference(const Image& a, const Image& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) m = std::max(m, double(std::fabs(a.pixels[i] - b.pixels[i])));
    return m;
}

// Asks to cancel from its `cancelAt`-th poll of cancelled() on, and counts what happens after.
class CountingProgress : public Progress {
public:
    explicit CountingProgress(long cancelAt = std::numeric_limits<long>::max()) : cancelAt_(cancelAt) {}
    void report(double) override {
        ++reports;
        if (requested_) ++reportsAfterCancel;
    }
    bool cancelled() const override {
        const long n = ++polls;
        if (n < cancelAt_ && !requested_) return false;
        requested_ = true;
        ++pollsAfterCancel;  // this poll and every later one see the request
        return true;
    }
    mutable std::atomic<long> polls{0}, pollsAfterCancel{0};
    std::atomic<long> reports{0}, reportsAfterCancel{0};

private:
    long cancelAt_;
    mutable std::atomic<bool> requested_{false};
};

}  // namespace

class TestConeMap : public QObject {
    Q_OBJECT

private slots:
    void fastEqualsBruteForce_data() {
        QTest::addColumn<int>("w");
        QTest::addColumn<int>("h");
        QTest::addColumn<int>("source");  // -1..-3 analytic, else random seed
        const int sizes[][2] = {{1, 1}, {1, 7}, {7, 1}, {7, 7}, {16, 9}, {9, 16}, {13, 13}};
        for (auto& s : sizes) QTest::addRow("random %dx%d", s[0], s[1]) << s[0] << s[1] << s[0] * 31 + s[1];
        QTest::addRow("spiky 24x24") << 24 << 24 << 1000;
        QTest::addRow("pyramid 20x20") << 20 << 20 << -1;
        QTest::addRow("dome 20x20") << 20 << 20 << -2;
        QTest::addRow("step 20x20") << 20 << 20 << -3;
    }
    void fastEqualsBruteForce() {
        QFETCH(int, w);
        QFETCH(int, h);
        QFETCH(int, source);
        const Image depth = source < 0 ? analytic(w, -source - 1) : randomMap(w, h, std::uint32_t(source), source == 1000);
        for (ConeKind kind : {ConeKind::Relaxed, ConeKind::Conservative})
            for (bool tiling : {false, true}) {
                ConeMapOptions o;
                o.kind = kind;
                o.tiling = tiling;
                const Image fast = computeConeMap(depth, o), brute = computeConeMapBruteForce(depth, o);
                QCOMPARE(fast.width, depth.width);
                QVERIFY2(maxDifference(fast, brute) <= 1e-6,
                         qPrintable(QString("%1 tiling=%2: %3").arg(coneKindName(kind)).arg(tiling).arg(maxDifference(fast, brute))));
                for (float c : fast.pixels) QVERIFY(c >= 0.0f && c <= 1.0f);
            }
    }

    void relaxedIsNeverNarrowerThanConservative() {
        for (int seed = 1; seed <= 6; ++seed)
            for (bool tiling : {false, true}) {
                const Image depth = seed <= 3 ? randomMap(20 + seed, 17, std::uint32_t(seed)) : analytic(24, seed - 4);
                ConeMapOptions r, c;
                r.tiling = c.tiling = tiling;
                c.kind = ConeKind::Conservative;
                const Image relaxed = computeConeMap(depth, r), conservative = computeConeMap(depth, c);
                for (std::size_t i = 0; i < relaxed.pixels.size(); ++i) QVERIFY(relaxed.pixels[i] >= conservative.pixels[i]);
            }
    }

    void flatMapGetsTheCap() {
        Image flat(12, 8, 1, 0.4f);
        ConeMapOptions o;
        o.maxRatio = 0.75;
        for (float c : computeConeMap(flat, o).pixels) QCOMPARE(c, 0.75f);
    }

    // One high texel (depth 0) on a floor (depth 1): the conservative cone four texels away
    // along x has its narrowest direction toward the peak itself: the bump around the peak is
    // h = (1 − |a|)(1 − |b|) high at offset (a, b), seen from (4 − a, b) texels away, and
    // (4 − a)/(1 − a) grows with a; so c = 4/W. The stored value is a lower bound, here within 1%.
    void analyticConservativeRatio() {
        const int W = 15, p = 10, row = 7;
        Image depth(W, W, 1, 1.0f);
        depth.at(p, row) = 0.0f;
        ConeMapOptions o;
        o.kind = ConeKind::Conservative;
        const Image c = computeConeMap(depth, o);
        const double expected = 4.0 / W;
        QVERIFY2(c.at(p - 4, row) <= expected + 1e-7 && c.at(p - 4, row) >= 0.99 * expected,
                 qPrintable(QString("c = %1, expected %2").arg(c.at(p - 4, row)).arg(expected)));
        // A corner texel: the peak is sqrt(10² + 7²) texels away.
        const double corner = std::min(1.0, std::hypot(p, row) / W);
        QVERIFY2(c.at(0, 0) <= corner + 1e-7 && c.at(0, 0) >= 0.99 * corner,
                 qPrintable(QString("c = %1, expected %2").arg(c.at(0, 0)).arg(corner)));
        // The peak's own cone: nothing is higher.
        QCOMPARE(c.at(p, row), 1.0f);
    }

    // The stored cones against their definitions evaluated by dense sampling (apex at the texel
    // centre; relaxed: points falling away from the apex itself): never wider than a sample
    // shows (they are lower bounds), and on average at least 0.75 of it, on crops of the demo
    // wall and of the two rough maps.
    void conesAreAsWideAsTheirDefinitions_data() {
        QTest::addColumn<int>("map");
        QTest::addColumn<int>("kind");
        for (int m : {0, 1, 2})
            for (int k : {0, 1}) QTest::addRow("%s %s", m == 0 ? "demo wall" : m == 1 ? "rock" : "cracks", k ? "conservative" : "relaxed") << m << k;
    }
    void conesAreAsWideAsTheirDefinitions() {
        QFETCH(int, map);
        QFETCH(int, kind);
        const int n = 40;
        const Image full = map == 0 ? makeDemoScene(384).depth : makeRoughMap(map == 1 ? RoughMap::Rock : RoughMap::Cracks, 256);
        Image depth(n, n, 1);
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) depth.at(x, y) = full.at(x + 17, y + 29);
        ConeMapOptions o;
        o.kind = kind ? ConeKind::Conservative : ConeKind::Relaxed;
        const Image stored = computeConeMap(depth, o), sampled = sampleConeDefinition(depth, o, 6);
        double sumStored = 0, sumSampled = 0;
        for (std::size_t i = 0; i < stored.pixels.size(); ++i) {
            sumStored += stored.pixels[i], sumSampled += sampled.pixels[i];
            QVERIFY2(stored.pixels[i] <= sampled.pixels[i] + 1e-6, qPrintable(QString("texel %1: %2 > sampled %3").arg(i).arg(stored.pixels[i]).arg(sampled.pixels[i])));
        }
        const double ratio = sumStored / sumSampled;
        qInfo("mean stored %.4f, mean sampled definition %.4f: %.3f of it", sumStored / stored.pixels.size(),
              sumSampled / stored.pixels.size(), ratio);
        QVERIFY(ratio >= 0.75);
        QVERIFY(ratio <= 1.0 + 1e-6);
    }

    // ALGORITHMS.md §4: tracing with the cone map never skips the exact first intersection: every
    // position the cone loop reaches above the surface (cone steps and probes) is at or before
    // the exact hit, and the step that lands inside brackets it. 100 000 random rays in all
    // (EL 5–90°, depth scales 0.02–0.3) over random and spiky maps, tiling or not.
    void coneSteppingNeverPassesTheFirstHit_data() {
        QTest::addColumn<int>("kind");
        QTest::addColumn<bool>("spiky");
        QTest::addColumn<bool>("tiling");
        for (int k : {0, 1})
            for (bool spiky : {false, true})
                for (bool tiling : {false, true})
                    QTest::addRow("%s %s%s", k ? "conservative" : "relaxed", spiky ? "spiky" : "random", tiling ? " tiling" : "")
                        << k << spiky << tiling;
    }
    void coneSteppingNeverPassesTheFirstHit() {
        QFETCH(int, kind);
        QFETCH(bool, spiky);
        QFETCH(bool, tiling);
        std::mt19937 rng(99 + kind * 7 + spiky * 3 + tiling);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        int rays = 0, inside = 0, probes = 0, steps = 0;
        for (int map = 0; map < 4; ++map) {
            const Image depth = randomMap(spiky ? 32 : 12 + map, spiky ? 24 : 10 + map, std::uint32_t(map * 13 + kind), spiky);
            ConeMapOptions o;
            o.kind = kind ? ConeKind::Conservative : ConeKind::Relaxed;
            o.tiling = tiling;
            const HeightField field(depth, tiling), cones(computeConeMap(depth, o), tiling);
            ReliefSearch search(field, nullptr, &cones);
            search.setRelaxedCones(kind == 0);
            StepCounts counts;
            counts.cone = 64;  // many steps: every one of them must be safe
            for (int r = 0; r < 3125; ++r) {
                const double az = u(rng) * 2 * M_PI, el = (5.0 + 85.0 * u(rng)) * M_PI / 180.0;
                const double s = 0.02 + 0.28 * u(rng);
                const double reach = s / std::tan(el);
                ReliefRay ray{u(rng), u(rng), reach * std::cos(az), reach * std::sin(az) / field.aspect()};
                const RayHit exact = field.firstHit(ray);
                ConeTrace trace;
                double a, b;
                search.coneSteps(ray, counts, a, b, &trace);
                ++rays;
                const std::size_t above = trace.landedInside && !trace.positions.empty() ? trace.positions.size() - 1 : trace.positions.size();
                for (std::size_t i = 0; i < above; ++i) {
                    QVERIFY2(trace.positions[i] <= exact.t + 1e-9,
                             qPrintable(QString("ray %1 %2 %3 at t=%4 passed the first hit %5").arg(r).arg(trace.probes[i] ? "probe" : "step").arg(i).arg(trace.positions[i]).arg(exact.t)));
                    probes += trace.probes[i], ++steps;
                }
                if (trace.landedInside) {
                    ++inside;
                    QVERIFY2(trace.bracketStart <= exact.t + 1e-9 && exact.t <= trace.bracketEnd + 1e-9,
                             qPrintable(QString("ray %1: bracket [%2, %3] misses the first hit %4").arg(r).arg(trace.bracketStart).arg(trace.bracketEnd).arg(exact.t)));
                }
            }
        }
        qInfo("%d rays, %d landed inside within 64 steps; %d of %d positions above the surface were probes", rays, inside, probes, steps);
        QVERIFY(inside > rays * 9 / 10);
    }

    // Cancelling is measured in work, not milliseconds: a full run polls cancelled() at least
    // once per 64 texels of cone search (so a cancel is seen within that much work per thread),
    // and a cancel requested at any poll stops the job within one more poll per worker, with no
    // progress reported after it and no cache entry left behind.
    void cancelStopsWithinBoundedWorkAndLeavesNoCacheEntry() {
        const int w = 300, h = 170, threads = 2;
        const Image depth = randomMap(w, h, 5);
        ConeMapOptions o;
        o.threads = threads;
        CountingProgress full;
        QTemporaryDir fullDir;
        ConeCache fullCache(fullDir.path().toStdString());
        coneMapFor(depth, o, &fullCache, &full);
        const long polls = full.polls, searchPolls = long(h) * ((w + 63) / 64);
        qInfo("a full %dx%d run polls %ld times and reports %ld times", w, h, polls, full.reports.load());
        QVERIFY(polls >= searchPolls);
        QVERIFY(full.reports >= h);  // a report per row
        QCOMPARE(full.reportsAfterCancel.load(), 0L);
        QVERIFY(!std::filesystem::is_empty(fullDir.path().toStdString()));

        for (long at : {1L, 2L, polls / 10, polls / 3, polls / 2, polls - searchPolls / 2, polls - 2, polls}) {
            QTemporaryDir dir;
            ConeCache cache(dir.path().toStdString());
            CountingProgress progress(at);
            bool threwCancelled = false;
            try {
                coneMapFor(depth, o, &cache, &progress);
            } catch (const Cancelled&) {
                threwCancelled = true;
            }
            qInfo("cancel at poll %ld of %ld: %ld more polls, %ld reports after it", at, polls,
                  progress.pollsAfterCancel.load() - 1, progress.reportsAfterCancel.load());
            QVERIFY2(threwCancelled, qPrintable(QString("cancel at poll %1").arg(at)));
            QVERIFY(progress.pollsAfterCancel >= 1);
            QVERIFY2(progress.pollsAfterCancel <= 2 * threads + 1,
                     qPrintable(QString("cancel at poll %1: %2 polls saw it").arg(at).arg(progress.pollsAfterCancel.load())));
            QCOMPARE(progress.reportsAfterCancel.load(), 0L);
            QVERIFY(std::filesystem::is_empty(dir.path().toStdString()));
        }
    }

    void cacheReusesAndRecomputesDamagedEntries() {
        QTemporaryDir dir;
        ConeCache cache(dir.path().toStdString());
        const Image depth = randomMap(40, 30, 8);
        ConeMapOptions o;
        bool fromCache = true;
        const Image first = coneMapFor(depth, o, &cache, nullptr, &fromCache);
        QVERIFY(!fromCache);
        const std::string path = cache.pathFor(cache.key(depth, o));
        QVERIFY(std::filesystem::exists(path));
        const Image second = coneMapFor(depth, o, &cache, nullptr, &fromCache);
        QVERIFY(fromCache);
        QCOMPARE(maxDifference(first, second), 0.0);

        // Damage the entry: truncate it. It must be recomputed, never trusted.
        std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
        const Image third = coneMapFor(depth, o, &cache, nullptr, &fromCache);
        QVERIFY(!fromCache);
        QCOMPARE(maxDifference(first, third), 0.0);

        // A valid file of another depth map under this key (a collision or a copied file).
        const Image other = randomMap(40, 30, 9);
        const std::string otherPath = cache.pathFor(cache.key(other, o));
        coneMapFor(other, o, &cache);
        std::filesystem::copy_file(otherPath, path, std::filesystem::copy_options::overwrite_existing);
        const Image fourth = coneMapFor(depth, o, &cache, nullptr, &fromCache);
        QVERIFY(!fromCache);
        QCOMPARE(maxDifference(first, fourth), 0.0);

        // Different parameters get different entries.
        ConeMapOptions t = o;
        t.tiling = true;
        QVERIFY(cache.key(depth, t) != cache.key(depth, o));
        ConeMapOptions c = o;
        c.kind = ConeKind::Conservative;
        QVERIFY(cache.key(depth, c) != cache.key(depth, o));
    }

    void cacheEvictsTheOldest() {
        QTemporaryDir dir;
        const Image a = randomMap(64, 64, 1), b = randomMap(64, 64, 2);
        ConeMapOptions o;
        ConeCache big(dir.path().toStdString());
        coneMapFor(a, o, &big);
        const std::string pa = big.pathFor(big.key(a, o));
        const auto size = std::filesystem::file_size(pa);
        std::filesystem::last_write_time(pa, std::filesystem::file_time_type::clock::now() - std::chrono::hours(1));
        ConeCache small(dir.path().toStdString(), size + size / 2);  // room for one entry
        coneMapFor(b, o, &small);
        QVERIFY(!std::filesystem::exists(pa));
        QVERIFY(std::filesystem::exists(small.pathFor(small.key(b, o))));
    }

    void fileRoundTripAndEightBitExport() {
        QTemporaryDir dir;
        const Image depth = analytic(32, 1);
        ConeMapFile f;
        f.depth = depth;
        f.cone = computeConeMap(depth, {});
        f.normals = Image(32, 32, 3);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) f.normals.at(x, y, 0) = 0.1f, f.normals.at(x, y, 1) = -0.2f, f.normals.at(x, y, 2) = std::sqrt(1 - 0.05f);
        f.kind = ConeKind::Relaxed;
        f.tiling = true;
        f.sourceHash = hashDepth(depth);
        const std::string path = dir.filePath("cone.exr").toStdString();
        writeConeMapFile(path, f);
        ConeMapFile g = readConeMapFile(path);
        QCOMPARE(g.kind, ConeKind::Relaxed);
        QVERIFY(g.tiling);
        QCOMPARE(g.sourceHash, f.sourceHash);
        QCOMPARE(maxDifference(g.cone, f.cone), 0.0);
        QCOMPARE(maxDifference(g.depth, f.depth), 0.0);
        QVERIFY(std::fabs(g.normals.at(3, 4, 2) - f.normals.at(3, 4, 2)) < 1e-6);
        const Image packed = packConeRelief8(f);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                const double stored = std::round(packed.at(x, y, 2) * 255.0) / 255.0;
                QVERIFY(stored * stored <= f.cone.at(x, y) + 1e-7);                            // never wider
                QVERIFY((stored + 1.0 / 255.0) * (stored + 1.0 / 255.0) > f.cone.at(x, y) - 1e-7);  // but the closest code
            }
        // Not a cone map: a plain EXR is refused with the file's name.
        writeImage(dir.filePath("plain.exr").toStdString(), depth);
        try {
            readConeMapFile(dir.filePath("plain.exr").toStdString());
            QFAIL("a plain EXR was accepted as a cone map");
        } catch (const Error& e) {
            QVERIFY(QString(e.what()).contains("plain.exr"));
        }
    }

    void hashTellsMapsApart() {
        Image a = randomMap(16, 16, 1), b = a;
        QCOMPARE(hashDepth(a), hashDepth(b));
        b.at(5, 5) += 1e-6f;
        QVERIFY(hashDepth(a) != hashDepth(b));
        Image c(16, 8, 1), d(8, 16, 1);
        QVERIFY(hashDepth(c) != hashDepth(d));
    }
};

QTEST_APPLESS_MAIN(TestConeMap)
#include "tst_conemap.moc"
