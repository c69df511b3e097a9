// Median cut (ALGORITHMS.md §5), probes (ALGORITHMS.md §1), light sets and SH9, against integrals and references.
#include "ErrorMessages.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/lighting/Probe.hpp"

#include <QtTest>

#include <glm/geometric.hpp>

#include <cmath>
#include <random>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

Image uniformProbe(int h, float value = 1.0f) { return Image(2 * h, h, 3, value); }

Image onePixelSun(int h, int sx, int sy, float sun = 1e5f) {
    Image p = uniformProbe(h, 0.05f);
    for (int c = 0; c < 3; ++c) p.at(sx, sy, c) = sun;
    return p;
}

double relErr(const glm::dvec3& a, const glm::dvec3& b) {
    return std::max({std::fabs(a.x - b.x) / std::fabs(b.x), std::fabs(a.y - b.y) / std::fabs(b.y), std::fabs(a.z - b.z) / std::fabs(b.z)});
}

double lum(const glm::dvec3& c) { return 0.2125 * c.x + 0.7154 * c.y + 0.0721 * c.z; }

// Irradiance on a surface with normal (0,0,1) in the probe frame from a light set.
glm::dvec3 irradianceUp(const LightSet& s) {
    glm::dvec3 e(0.0);
    for (const auto& l : s.lights) e += l.power * std::max(0.0, l.direction.z);
    return e;
}


// The rules of ALGORITHMS.md §5.2 over a full-resolution summed-area table of e = Y·Ω in double
// precision, every cut scanned: an independent statement of the regions, fast enough for probes
// far too big for medianCutReference (which sums every candidate cut directly).
std::vector<CutRegion> fullTableCut(const Image& p, int n) {
    const int W = p.width, H = p.height;
    std::vector<double> t(std::size_t(W + 1) * (H + 1), 0.0);
    auto at = [&](int x, int y) -> double& { return t[std::size_t(y) * (W + 1) + x]; };
    for (int y = 0; y < H; ++y) {
        const double w = pixelSolidAngle(y, W, H);
        double row = 0.0;
        for (int x = 0; x < W; ++x) {
            row += (0.2125 * p.at(x, y, 0) + 0.7154 * p.at(x, y, 1) + 0.0721 * p.at(x, y, 2)) * w;
            at(x + 1, y + 1) = at(x + 1, y) + row;
        }
    }
    auto energy = [&](const CutRegion& r) { return at(r.x1, r.y1) - at(r.x0, r.y1) - at(r.x1, r.y0) + at(r.x0, r.y0); };
    const double tol = 1e-11 * at(W, H);
    auto canSplit = [](const CutRegion& r) { return r.width() > 1 || r.height() > 1; };
    auto split = [&](const CutRegion& r) {
        bool alongX = r.width() * std::sin(M_PI * 0.5 * (r.y0 + r.y1) / H) >= r.height();
        if (r.width() < 2) alongX = false;
        if (r.height() < 2) alongX = true;
        const int lo = alongX ? r.x0 : r.y0, hi = alongX ? r.x1 : r.y1;
        const double total = energy(r);
        auto diff = [&](int k) {
            CutRegion a = r;
            (alongX ? a.x1 : a.y1) = k;
            return std::fabs(energy(a) - (total - energy(a)));
        };
        double m = INFINITY;
        for (int k = lo + 1; k < hi; ++k) m = std::min(m, diff(k));
        int best = lo + 1;
        while (best < hi - 1 && diff(best) > m + tol) ++best;
        CutRegion a = r, b = r;
        (alongX ? a.x1 : a.y1) = best;
        (alongX ? b.x0 : b.y0) = best;
        return std::pair{a, b};
    };
    auto mostEnergetic = [&](const std::vector<CutRegion>& rs) {
        double e = -INFINITY;
        for (const CutRegion& r : rs)
            if (canSplit(r)) e = std::max(e, energy(r));
        for (int i = 0; i < int(rs.size()); ++i)
            if (canSplit(rs[i]) && energy(rs[i]) >= e - tol) return i;
        return -1;
    };
    auto splitAt = [&](std::vector<CutRegion>& rs, int i) {
        const auto [a, b] = split(rs[i]);
        rs[i] = a;
        rs.insert(rs.begin() + i + 1, b);
    };
    std::vector<CutRegion> regions{{0, 0, W, H}};
    for (int round = 0; (2 << round) <= n; ++round) {
        std::vector<CutRegion> next;
        int blocked = 0;
        for (const CutRegion& r : regions) {
            if (!canSplit(r)) {
                next.push_back(r), ++blocked;
                continue;
            }
            const auto [a, b] = split(r);
            next.push_back(a), next.push_back(b);
        }
        for (int i = 0; i < blocked; ++i)
            if (const int j = mostEnergetic(next); j >= 0) splitAt(next, j);
        regions = std::move(next);
    }
    while (int(regions.size()) < n)
        if (const int j = mostEnergetic(regions); j >= 0) splitAt(regions, j);
        else break;
    return regions;
}

// A sky with texture: the procedural sky (sun included) times noise, a dark ground with bright
// patches, and a few hot pixels.
Image texturedSky(int w, int h, unsigned seed) {
    Image p = makeSkyProbe(w, h);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float n = 0.5f + u(rng);
            for (int c = 0; c < 3; ++c) {
                float& v = p.at(x, y, c);
                v = y > h / 2 ? 0.05f * n * (((x / 37 + y / 23) % 5 == 0) ? 20.0f : 1.0f) : v * n;
            }
        }
    for (int i = 0; i < 40; ++i) {
        const int x = int(u(rng) * w), y = int(u(rng) * h);
        for (int c = 0; c < 3; ++c) p.at(x, y, c) = 500.0f * u(rng);
    }
    return p;
}

bool sameRegions(const std::vector<CutRegion>& a, const std::vector<CutRegion>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].x0 != b[i].x0 || a[i].y0 != b[i].y0 || a[i].x1 != b[i].x1 || a[i].y1 != b[i].y1) return false;
    return true;
}

}  // namespace

class TestMedianCut : public QObject {
    Q_OBJECT

private slots:
    // The demo sky's sun disc (0.27° radius, about 1.5 pixels of the 1024 x 512 sky) brings the
    // same power wherever it lies: sunRadiance × 2π(1 − cos r), within 0.5%, over 200 positions.
    // Counting pixels by their centres made it jump by ±10% as the sun moved by 0.2°.
    void sunPowerIsTheDiscsWhereverItLies() {
        const int h = demoSkyHeight, w = 2 * h;
        const SkyParameters defaults;
        const double radius = defaults.sunRadiusDegrees * M_PI / 180.0;
        const double analytic = defaults.sunRadiance * 2.0 * M_PI * (1.0 - std::cos(radius));
        std::mt19937 rng(2024);
        std::uniform_real_distribution<double> azimuth(-180.0, 180.0), jitter(0.0, 1.0);
        double lo = 1e300, hi = 0.0, worstAngle = 0.0;
        for (int i = 0; i < 200; ++i) {
            SkyParameters p;
            p.sunAzimuth = azimuth(rng);
            p.sunElevation = 1.0 + 88.0 * (i + jitter(rng)) / 200.0;
            const Image with = makeSkyProbe(w, h, p);
            p.sunRadiance = 0.0;
            const Image without = makeSkyProbe(w, h, p);
            const glm::dvec3 sun = probeDirection(w * (p.sunAzimuth / 360.0 + 0.5), h * (0.5 - p.sunElevation / 180.0), w, h);
            // Power per channel, and where it comes from (its power-weighted mean direction).
            glm::dvec3 power(0.0), centroid(0.0);
            for (int y = 0; y < h; ++y) {
                const double omega = pixelSolidAngle(y, w, h);
                for (int x = 0; x < w; ++x) {
                    if (with.at(x, y, 0) == without.at(x, y, 0) && with.at(x, y, 1) == without.at(x, y, 1) &&
                        with.at(x, y, 2) == without.at(x, y, 2))
                        continue;
                    for (int c = 0; c < 3; ++c) power[c] += (double(with.at(x, y, c)) - without.at(x, y, c)) * omega;
                    centroid += (double(with.at(x, y, 0)) - without.at(x, y, 0)) * omega * probeDirection(x + 0.5, y + 0.5, w, h);
                }
            }
            for (int c = 0; c < 3; ++c)
                QVERIFY2(std::fabs(power[c] / analytic - 1.0) <= 0.005,
                         qPrintable(QString("sun at az %1 el %2: power %3, the disc's %4")
                                        .arg(p.sunAzimuth).arg(p.sunElevation).arg(power[c]).arg(analytic)));
            lo = std::min(lo, power.x), hi = std::max(hi, power.x);
            const double angle = std::acos(std::clamp(glm::dot(glm::normalize(centroid), sun), -1.0, 1.0));
            worstAngle = std::max(worstAngle, angle);
            QVERIFY2(angle <= 0.5 * M_PI / h, qPrintable(QString("sun at az %1 el %2: its power lies %3 deg away")
                                                             .arg(p.sunAzimuth).arg(p.sunElevation).arg(angle * 180 / M_PI)));
        }
        qInfo("sun power over 200 positions: %.5f .. %.5f (disc %.5f); centroid within %.4f deg", lo, hi, analytic,
              worstAngle * 180.0 / M_PI);
        QVERIFY(hi / lo - 1.0 <= 0.005);
    }

    // A sun partly below the horizon loses the hidden part, and a sun below it has no power.
    void sunBelowTheHorizonIsHidden() {
        const int h = 256, w = 512;
        SkyParameters p;
        const double radius = p.sunRadiusDegrees * M_PI / 180.0;
        const double disc = p.sunRadiance * 2.0 * M_PI * (1.0 - std::cos(radius));
        auto sunPower = [&](double elevation) {
            SkyParameters q = p;
            q.sunElevation = elevation;
            const glm::dvec3 with = probeIntegral(makeSkyProbe(w, h, q));
            q.sunRadiance = 0.0;
            return with.x - probeIntegral(makeSkyProbe(w, h, q)).x;
        };
        QVERIFY(std::fabs(sunPower(-1.0)) <= 1e-6 * disc);
        // Centre on the horizon: half the disc shows (the horizon is a pixel boundary).
        QVERIFY2(std::fabs(sunPower(0.0) / disc - 0.5) <= 0.02, qPrintable(QString::number(sunPower(0.0) / disc)));
        QVERIFY(std::fabs(sunPower(p.sunRadiusDegrees + 0.01) / disc - 1.0) <= 0.005);
        // Straight overhead the disc holds the pole and spans every column of the first rows.
        QVERIFY(std::fabs(sunPower(90.0) / disc - 1.0) <= 0.005);
    }

    void energyEqualsTheIntegral() {
        const Image sky = makeSkyProbe(256, 128);
        const glm::dvec3 integral = probeIntegral(sky);
        for (int n : {1, 2, 3, 5, 16, 100, 128, 255, 1024, 4096}) {
            const MedianCutResult r = medianCut(sky, n);
            QCOMPARE(int(r.lights.lights.size()), n);
            QVERIFY2(relErr(r.lights.totalPower(), integral) <= 1e-6, qPrintable(QString("n = %1").arg(n)));
        }
    }

    void exactlyNLightsWithAOnePixelSun() {
        const Image p = onePixelSun(32, 40, 9);  // 2048 pixels
        for (int n = 1; n <= 300; ++n) QCOMPARE(int(medianCut(p, n).lights.lights.size()), n);
        for (int n : {511, 512, 513, 1000, 2047, 2048}) QCOMPARE(int(medianCut(p, n).lights.lights.size()), n);
        QVERIFY(contains(errorFrom([&] { medianCut(p, 2049); }), "at least as many pixels"));
    }

    void fastEqualsReference() {
        std::mt19937 rng(4);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image p(128, 64, 3);
        for (float& v : p.pixels) v = u(rng) * u(rng) * 4.0f;
        for (int n : {1, 2, 7, 32, 100, 256}) {
            const MedianCutResult a = medianCut(p, n), b = medianCutReference(p, n);
            QCOMPARE(a.regions.size(), b.regions.size());
            for (std::size_t i = 0; i < a.regions.size(); ++i) {
                QCOMPARE(a.regions[i].x0, b.regions[i].x0);
                QCOMPARE(a.regions[i].y0, b.regions[i].y0);
                QCOMPARE(a.regions[i].x1, b.regions[i].x1);
                QCOMPARE(a.regions[i].y1, b.regions[i].y1);
                QVERIFY(relErr(a.lights.lights[i].power, b.lights.lights[i].power) < 1e-9);
                QVERIFY(glm::length(a.lights.lights[i].direction - b.lights.lights[i].direction) < 1e-9);
            }
        }
    }

    // The fast path sums whole bands of rows from a small table and the rest of each region's rows
    // directly: on probes of many bands (heights that are and are not a multiple of the band) it
    // cuts exactly the regions of the rules, and each light is its region's direct sum.
    void bandTableGivesTheRegionsOfTheRules() {
        const Image mid = texturedSky(200, 100, 3);  // 100 rows: six bands and 4 rows
        for (int n : {3, 64, 256}) {
            const MedianCutResult a = medianCut(mid, n), b = medianCutReference(mid, n);
            QVERIFY2(sameRegions(a.regions, b.regions), qPrintable(QString("200x100, n = %1").arg(n)));
            for (std::size_t i = 0; i < a.regions.size(); ++i) {
                QCOMPARE(a.lights.lights[i].power.x, b.lights.lights[i].power.x);  // the same sums: bit-identical
                QCOMPARE(a.lights.lights[i].direction.z, b.lights.lights[i].direction.z);
            }
        }
        for (const auto& [w, h] : {std::pair{1024, 512}, std::pair{1000, 500}}) {
            const Image big = texturedSky(w, h, 11);
            for (int n : {37, 1000, 1024}) {
                const MedianCutResult a = medianCut(big, n);
                QVERIFY2(sameRegions(a.regions, fullTableCut(big, n)), qPrintable(QString("%1x%2, n = %3").arg(w).arg(h).arg(n)));
                // Every pixel in exactly one region; power = the region's Σ RGB·Ω summed row by row.
                std::size_t area = 0;
                for (std::size_t i = 0; i < a.regions.size(); ++i) {
                    const CutRegion& r = a.regions[i];
                    area += std::size_t(r.width()) * r.height();
                    double g = 0.0;
                    for (int y = r.y0; y < r.y1; ++y) {
                        const double sa = pixelSolidAngle(y, w, h);
                        for (int x = r.x0; x < r.x1; ++x) g += big.at(x, y, 1) * sa;
                    }
                    QVERIFY(a.lights.lights[i].power.y == g);
                }
                QCOMPARE(area, std::size_t(w) * h);
            }
        }
    }

    // Exact ties, which the fast path's bisection and rounding must not decide: zero-energy lines
    // (every cut of a plateau is equally even, the lowest wins) and uniform regions of odd size.
    void tiesTakeTheLowerIndex() {
        Image plateau(8, 4, 3, 0.0f);
        for (int c = 0; c < 3; ++c) plateau.at(0, 1, c) = 1.0f, plateau.at(7, 1, c) = 2.0f;
        QCOMPARE(medianCut(plateau, 2).regions[0].x1, 1);
        QCOMPARE(medianCutReference(plateau, 2).regions[0].x1, 1);
        Image sun(256, 128, 3, 0.0f);  // a sky-only probe: black below, one bright pixel
        for (int c = 0; c < 3; ++c) sun.at(100, 30, c) = 1e5f;
        const Image uniform33 = uniformProbe(33);
        for (const Image* p : {static_cast<const Image*>(&plateau), static_cast<const Image*>(&sun), &uniform33})
            for (int n : {2, 3, 5, 7, 32}) {
                const MedianCutResult a = medianCut(*p, n), b = medianCutReference(*p, n);
                for (std::size_t i = 0; i < a.regions.size(); ++i)
                    QVERIFY2(a.regions[i].x0 == b.regions[i].x0 && a.regions[i].x1 == b.regions[i].x1 &&
                                 a.regions[i].y0 == b.regions[i].y0 && a.regions[i].y1 == b.regions[i].y1,
                             qPrintable(QString("%1x%2, n = %3, region %4").arg(p->width).arg(p->height).arg(n).arg(i)));
            }
        // 66 x 33, three lights: the halves tie, the first splits, at column 16 of 33 (not 17).
        QCOMPARE(medianCut(uniform33, 3).regions[0].x1, 16);
        QCOMPARE(medianCutReference(uniform33, 3).regions[0].x1, 16);
    }

    // After k full rounds, regions 2i and 2i+1 are the halves of one split: that split must
    // divide the energy as evenly as any cut of the parent along that axis could.
    void eachSplitIsTheMostEvenCut() {
        std::mt19937 rng(9);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        Image p(64, 32, 3);
        for (float& v : p.pixels) v = u(rng) * 3.0f;
        auto energy = [&](int x0, int y0, int x1, int y1) {
            double e = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    e += (0.2125 * p.at(x, y, 0) + 0.7154 * p.at(x, y, 1) + 0.0721 * p.at(x, y, 2)) * pixelSolidAngle(y, 64, 32);
            return e;
        };
        for (int n : {2, 4, 8, 16, 64}) {
            const MedianCutResult r = medianCutReference(p, n);
            for (std::size_t i = 0; i + 1 < r.regions.size(); i += 2) {
                const CutRegion &a = r.regions[i], &b = r.regions[i + 1];
                const bool alongX = a.x1 == b.x0;
                QVERIFY(alongX ? (a.y0 == b.y0 && a.y1 == b.y1) : (a.y1 == b.y0 && a.x0 == b.x0 && a.x1 == b.x1));
                const CutRegion parent{a.x0, a.y0, b.x1, b.y1};
                const double total = energy(parent.x0, parent.y0, parent.x1, parent.y1);
                const double chosen = std::fabs(2 * energy(a.x0, a.y0, a.x1, a.y1) - total);
                const int lo = alongX ? parent.x0 : parent.y0, hi = alongX ? parent.x1 : parent.y1;
                for (int k = lo + 1; k < hi; ++k) {
                    const double left = alongX ? energy(parent.x0, parent.y0, k, parent.y1) : energy(parent.x0, parent.y0, parent.x1, k);
                    QVERIFY(chosen <= std::fabs(2 * left - total) + 1e-12);
                }
                // Longest dimension: width in pixels x cos(latitude at the centre) against height.
                const double cosLat = std::sin(M_PI * 0.5 * (parent.y0 + parent.y1) / 32.0);
                QCOMPARE(alongX, parent.width() * cosLat >= parent.height());
            }
        }
    }

    void uniformProbeLightsAndLambertianPlane() {
        const Image white = uniformProbe(256);  // L = 1 everywhere
        const MedianCutResult r = medianCut(white, 128);
        // Spread by solid angle: equal energies (within the grid) and no preferred direction.
        double lo = 1e300, hi = 0;
        glm::dvec3 mean(0.0);
        for (const auto& l : r.lights.lights) {
            lo = std::min(lo, lum(l.power)), hi = std::max(hi, lum(l.power));
            mean += l.direction;
        }
        QVERIFY2(hi / lo < 1.15, qPrintable(QString("powers %1 .. %2").arg(lo).arg(hi)));
        QVERIFY(glm::length(mean / 128.0) < 0.02);
        // A Lambertian plane facing up: radiance (ρ/π)·E = ρ·L, i.e. E = π.
        const glm::dvec3 e = irradianceUp(r.lights);
        QVERIFY2(std::fabs(e.x / M_PI - 1.0) < 0.02, qPrintable(QString("E/pi = %1").arg(e.x / M_PI)));
        const SH9 sh = projectSH9(white);
        for (const glm::dvec3& n : {glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), glm::dvec3(0, -0.6, 0.8)})
            QVERIFY(std::fabs(sh.irradiance(n).y / M_PI - 1.0) < 0.01);
    }

    void onePixelSunGetsItsEnergyNearby() {
        const int sx = 70, sy = 20, h = 64;
        const Image p = onePixelSun(h, sx, sy);
        const glm::dvec3 sunDir = probeDirection(sx + 0.5, sy + 0.5, 2 * h, h);
        const double pixelAngle = M_PI / h * 1.5;  // within about one pixel
        for (int n : {8, 32, 128}) {
            const MedianCutResult r = medianCut(p, n);
            double near = 0, total = 0;
            for (const auto& l : r.lights.lights) {
                total += lum(l.power);
                if (std::acos(std::clamp(glm::dot(l.direction, sunDir), -1.0, 1.0)) <= pixelAngle) near += lum(l.power);
            }
            QVERIFY2(near / total >= 0.99, qPrintable(QString("n=%1: %2").arg(n).arg(near / total)));
        }
    }

    // SH9 of a light set approximates SH9 of the probe it was cut from (same irradiance, ±2%).
    void sh9OfLightsMatchesSh9OfProbe() {
        const Image sky = makeSkyProbe(256, 128);
        const SH9 fromProbe = projectSH9(sky), fromLights = projectSH9(medianCut(sky, 256).lights);
        for (const glm::dvec3& n : {glm::dvec3(0, 0, 1), glm::dvec3(0.6, 0, 0.8), glm::dvec3(0, -1, 0)}) {
            const double a = fromProbe.irradiance(n).y, b = fromLights.irradiance(n).y;
            QVERIFY2(std::fabs(b / a - 1.0) < 0.02, qPrintable(QString("%1 vs %2").arg(a).arg(b)));
        }
    }

    void probeConventionsAndBadInput() {
        QTemporaryDir dir;
        // A marked pixel right of the centre column, above the horizon: the viewer at the centre
        // looks along -x with z up, so it must come out to the right (+y) and up (+z).
        Image img(64, 32, 3, 0.0f);
        for (int c = 0; c < 3; ++c) img.at(40, 8, c) = 100.0f;
        const std::string path = dir.filePath("marked.exr").toStdString();
        writeImage(path, img);
        const Probe p = loadProbe(path);
        const MedianCutResult r = medianCut(p.radiance, 1);
        const glm::dvec3 d = r.lights.lights[0].direction;
        QVERIFY(glm::length(d - probeDirection(40.5, 8.5, 64, 32)) < 1e-9);
        QVERIFY(d.y > 0 && d.z > 0);
        QVERIFY(glm::length(probeDirection(32.0, 16.0, 64, 32) - glm::dvec3(-1, 0, 0)) < 1e-12);  // centre looks along -x

        Image neg(8, 4, 3, 1.0f);
        neg.at(1, 1, 0) = -0.5f;
        const Probe pn = probeFromImage(neg, "neg.exr");
        QCOMPARE(pn.radiance.at(1, 1, 0), 0.0f);
        QVERIFY(!pn.warnings.empty() && QString::fromStdString(pn.warnings[0]).contains("clamped"));
        Image nan(8, 4, 3, 1.0f);
        nan.at(2, 3, 1) = NAN;
        QVERIFY(contains(errorFrom([&] { probeFromImage(nan, "nan.exr"); }), "first at pixel (2, 3)"));
        QVERIFY(contains(errorFrom([&] { probeFromImage(Image(10, 4, 3, 1.0f), "wide.exr"); }), "twice as wide"));
        QVERIFY(contains(errorFrom([&] { probeFromImage(Image(1, 1, 3, 1.0f), "one.exr"); }), "twice as wide"));
        const Probe smallest = probeFromImage(Image(2, 1, 3, 1.0f), "two.exr");
        QCOMPARE(int(medianCut(smallest.radiance, 2).lights.lights.size()), 2);
        // Two pixels of solid angle (2π/2)(π/1)·sin(π/2) each (the discrete weights of ALGORITHMS.md §1).
        QVERIFY(relErr(medianCut(smallest.radiance, 1).lights.totalPower(), glm::dvec3(2 * M_PI * M_PI)) < 1e-9);
    }

    void placementRotationAndPresets() {
        std::mt19937 rng(2);
        std::normal_distribution<double> g;
        for (ProbePlacement placement : {ProbePlacement::Wall, ProbePlacement::Floor})
            for (int i = 0; i < 50; ++i) {
                const glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
                const glm::dvec3 turned = worldToProbe(probeToWorld(d, placement, 90.0), placement, 0.0);
                QVERIFY(glm::length(turned - glm::dvec3(-d.y, d.x, d.z)) < 1e-12);  // 90° about z, counter-clockwise
                QVERIFY(glm::length(worldToProbe(probeToWorld(d, placement, 33.0), placement, 33.0) - d) < 1e-12);
            }
        // Wall: the surface normal looks at the horizon's centre column (-x), +v is up (+z).
        QVERIFY(glm::length(probeToWorld({-1, 0, 0}, ProbePlacement::Wall, 0) - glm::dvec3(0, 0, 1)) < 1e-12);
        QVERIFY(glm::length(probeToWorld({0, 0, 1}, ProbePlacement::Wall, 0) - glm::dvec3(0, 1, 0)) < 1e-12);
        // Floor: the normal looks at the zenith, +v along -x.
        QVERIFY(glm::length(probeToWorld({0, 0, 1}, ProbePlacement::Floor, 0) - glm::dvec3(0, 0, 1)) < 1e-12);
        QVERIFY(glm::length(probeToWorld({-1, 0, 0}, ProbePlacement::Floor, 0) - glm::dvec3(0, 1, 0)) < 1e-12);
    }

    void lightSetFilesRoundTrip() {
        QTemporaryDir dir;
        const MedianCutResult r = medianCut(makeSkyProbe(128, 64), 37);
        LightSet s = r.lights;
        s.probe = "sky.exr";
        const std::string json = dir.filePath("l.json").toStdString(), exr = dir.filePath("l.exr").toStdString();
        saveLightSetJson(s, json);
        const LightSet back = loadLightSetJson(json);
        QCOMPARE(back.lights.size(), s.lights.size());
        for (std::size_t i = 0; i < s.lights.size(); ++i) {
            QCOMPARE(back.lights[i].direction.x, s.lights[i].direction.x);  // 17 digits: exact
            QCOMPARE(back.lights[i].power.z, s.lights[i].power.z);
        }
        saveLightSetExr(s, exr);
        const LightSet img = loadLightSetExr(exr);
        QCOMPARE(img.lights.size(), s.lights.size());
        QVERIFY(glm::length(img.lights[5].direction - s.lights[5].direction) < 1e-6);
        QVERIFY(relErr(img.lights[5].power, s.lights[5].power) < 1e-6);
        QFile f(QString::fromStdString(json));
        QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
        f.write("{\"format\": 1, \"lights\": [{\"direction\": [1, 0");
        f.close();
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "l.json"));
        QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
        f.write("{\"format\": 1, \"lights\": []}");
        f.close();
        QVERIFY(contains(errorFrom([&] { loadLightSetJson(json); }), "no lights"));
        Image bad(1, 2, 3, 0.0f);
        bad.at(0, 0, 2) = 1.0f, bad.at(0, 1, 0) = -5.0f;
        writeImage(exr, bad, {PixelFormat::Float, {"R", "G", "B"}});
        QVERIFY(contains(errorFrom([&] { loadLightSetExr(exr); }), "negative or non-finite power"));
    }
};

QTEST_APPLESS_MAIN(TestMedianCut)
#include "tst_mediancut.moc"
