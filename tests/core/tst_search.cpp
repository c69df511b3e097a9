// The CPU versions of the relief methods (ALGORITHMS.md §3), checked against closed forms on flat and
// planar surfaces, against the exact first hit (HeightField::firstHit) on random smooth
// fields, and on the constructed failure cases the studio must show (binary
// search alone taking a later crossing, linear search skipping a thin wall).
#include "core/relief/HeightField.hpp"
#include "core/relief/Method.hpp"
#include "core/image/NormalMap.hpp"
#include "core/relief/ReliefSearch.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <initializer_list>
#include <set>
#include <string>
#include <utility>
#include <vector>

using namespace relievo;

Q_DECLARE_METATYPE(relievo::Method)

namespace {

// The view ray of ALGORITHMS.md §3 for a tangent-space view direction V (normalised here, V.z < 0):
// p(t) = (u, v, 0) + t (V.x s / -V.z, V.y s / -V.z, 1).
ViewRay viewRay(double u0, double v0, double vx, double vy, double vz, double s) {
    const double l = std::sqrt(vx * vx + vy * vy + vz * vz);
    vx /= l, vy /= l, vz /= l;
    ViewRay r;
    r.ray = {u0, v0, vx * s / -vz, vy * s / -vz};
    r.viewX = vx, r.viewY = vy, r.viewZ = vz;
    return r;
}

// A smooth tiling field: a few low sinusoids around 0.5, within [0.05, 0.95].
Image smoothField(int n, std::mt19937& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi), amp(0.05, 0.15);
    std::uniform_int_distribution<int> freq(-2, 2);
    struct Wave {
        double a, p;
        int fx, fy;
    };
    Wave waves[3];
    for (Wave& w : waves) {
        w = {amp(rng), phase(rng), freq(rng), freq(rng)};
        if (w.fx == 0 && w.fy == 0) w.fx = 1;
    }
    Image d(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double v = 0.5;
            for (const Wave& w : waves)
                v += w.a * std::sin(2.0 * std::numbers::pi * (w.fx * (x + 0.5) + w.fy * (y + 0.5)) / n + w.p);
            d.at(x, y) = float(v);
        }
    return d;
}

// A 64x8 map at depth 1 (the floor) with full-height walls (depth 0) over the given columns;
// every row is the same, so a ray along u sees a 1-D profile.
Image wallMap(std::initializer_list<std::pair<int, int>> walls) {
    Image d(64, 8, 1, 1.0f);
    for (auto [first, last] : walls)
        for (int y = 0; y < 8; ++y)
            for (int x = first; x <= last; ++x) d.at(x, y) = 0.0f;
    return d;
}

// Number of sign changes of f on [a, b], by dense sampling.
int crossings(const HeightField& hf, const ReliefRay& ray, double a, double b, int samples = 2000) {
    int n = 0;
    bool inside = hf.f(ray, a) <= 0.0;
    for (int i = 1; i <= samples; ++i) {
        const bool in = hf.f(ray, a + (b - a) * i / samples) <= 0.0;
        if (in != inside) ++n;
        inside = in;
    }
    return n;
}

// Random rays over random smooth fields (clamped and tiling), with their exact first hits.
struct SmoothCase {
    int field = 0, ray = 0;
    ViewRay view;
    double exact = 0.0;
    QString describe(const StepCounts& steps) const {
        return QStringLiteral("field %1 ray %2 {u0 %3, v0 %4, du %5, dv %6} N=%7 M=%8 K=%9, exact %10")
            .arg(field).arg(ray)
            .arg(view.ray.u0, 0, 'g', 17).arg(view.ray.v0, 0, 'g', 17)
            .arg(view.ray.du, 0, 'g', 17).arg(view.ray.dv, 0, 'g', 17)
            .arg(steps.linear).arg(steps.binary).arg(steps.secant)
            .arg(exact, 0, 'g', 17);
    }
};
struct SmoothCases {
    std::vector<HeightField> fields;
    std::vector<SmoothCase> cases;
    SmoothCases() {
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> uv(0.0, 1.0), angle(0.0, 2.0 * std::numbers::pi), tilt(0.0, 1.3);
        for (int f = 0; f < 20; ++f) fields.emplace_back(smoothField(32, rng), f % 2 == 1);
        for (int f = 0; f < 20; ++f)
            for (int r = 0; r < 60; ++r) {
                const double a = angle(rng), th = tilt(rng);  // view up to 75 degrees from the normal
                SmoothCase c;
                c.field = f, c.ray = r;
                c.view = viewRay(uv(rng), uv(rng), std::sin(th) * std::cos(a), std::sin(th) * std::sin(a),
                                 -std::cos(th), 0.2);
                c.exact = fields[f].firstHit(c.view.ray).t;
                cases.push_back(c);
            }
    }
};
// The seed's counts, coarse ones, and fine ones.
const StepCounts smoothStepSets[] = {StepCounts{}, StepCounts{5, 3, 2, 4}, StepCounts{20, 6, 3, 4}};

// Whether the linear stage's bracket [above, inside] holds the exact first hit and no other
// crossing: then refinement has one root to find, and its precision is well defined.
bool singleCrossingBracket(const HeightField& hf, const ReliefSearch& search, const SmoothCase& c,
                           const StepCounts& steps) {
    double above = 0.0, inside = 0.0;
    search.linear(c.view.ray, steps.linear, above, inside);
    return inside > 0.0 && c.exact >= above && crossings(hf, c.view.ray, above, inside) == 1;
}

}  // namespace

class TestSearch : public QObject {
    Q_OBJECT

private slots:
    void flatDepthClosedForms();
    void slopeParallaxIsExactOnAPlane();
    void neverBeforeTheExactHit();
    void intervalWithinItsResolution();
    void binaryAloneTakesALaterCrossing();
    void linearSkipsAThinWall();
    void methodNamesRoundTrip();
    void stepDefaultsFollowTheSpec();
    void methodUsesTable_data();
    void methodUsesTable();
};

void TestSearch::flatDepthClosedForms() {
    // On a flat surface at depth d, f(t) = d - t exactly, so every method has a closed form.
    const double s = 0.15;
    const StepCounts stepSets[] = {StepCounts{}, StepCounts{7, 5, 3, 3}, StepCounts{32, 12, 1, 1}};
    const double views[][3] = {{0.0, 0.0, -1.0}, {0.6, -0.3, -0.7}, {-2.0, 1.0, -0.4}, {0.1, 3.0, -0.5}};
    for (float df : {0.05f, 0.37f, 0.5f, 0.93f}) {
        const double d = df;
        const HeightField hf(Image(16, 16, 1, df), false);
        const ReliefSearch search(hf);
        for (const StepCounts& steps : stepSets)
            for (const auto& v : views) {
                const ViewRay view = viewRay(0.4, 0.6, v[0], v[1], v[2], s);
                const double cosV = -view.viewZ;
                auto t = [&](Method m) { return search.run(m, view, steps).t; };
                const QString what = QStringLiteral("d=%1 N=%2 M=%3 K=%4 view (%5,%6,%7)")
                                         .arg(d).arg(steps.linear).arg(steps.binary).arg(steps.secant)
                                         .arg(v[0]).arg(v[1]).arg(v[2]);
                // Linear: the first sample i/N at or below the surface (the samples are
                // computed in float, as the shader does, hence the float-rounding tolerance).
                QVERIFY2(std::fabs(t(Method::Linear) - std::ceil(d * steps.linear) / steps.linear) <= 1e-7,
                         qPrintable(what));
                // Bracketing searches: within the width of the last bracket they leave.
                for (Method m : {Method::Binary, Method::Relief, Method::Interval})
                    QVERIFY2(std::fabs(t(m) - d) <= methodResolution(m, steps),
                             qPrintable(what + QStringLiteral(" %1: t=%2").arg(methodName(m).data()).arg(t(m))));
                // f is linear, so one secant step lands on the root.
                QVERIFY2(std::fabs(t(Method::Interval) - d) <= 1e-9, qPrintable(what));
                // One-step methods: plain parallax reads the depth at the entry; offset limiting
                // drops the 1/cos, i.e. t = d cos; iterative parallax with n = +z applies the
                // limited step K times: d - t_k = (d - t_{k-1})(1 - cos), so t_K = d(1-(1-cos)^K);
                // the slope method intersects the (exact, flat) tangent plane: t = d.
                QCOMPARE(t(Method::Parallax), d);
                QVERIFY(std::fabs(t(Method::ParallaxLimited) - d * cosV) <= 1e-12);
                QVERIFY(std::fabs(t(Method::ParallaxIterative) - d * (1.0 - std::pow(1.0 - cosV, steps.iterations))) <=
                        1e-12);
                QVERIFY(std::fabs(t(Method::ParallaxSlope) - d) <= 1e-12);
                QCOMPARE(t(Method::Texture), 0.0);
                QCOMPARE(t(Method::Normal), 0.0);
                // The reported uv is the ray's point at t.
                const SearchResult r = search.run(Method::Relief, view, steps);
                QVERIFY(std::fabs(r.u - (view.ray.u0 + r.t * view.ray.du)) <= 1e-12);
                QVERIFY(std::fabs(r.v - (view.ray.v0 + r.t * view.ray.dv)) <= 1e-12);
            }
    }
}

void TestSearch::slopeParallaxIsExactOnAPlane() {
    // On a tilted plane the tangent plane is the surface, so parallax with slope must land on
    // the exact hit. This ties the Sobel normals' orientation (ALGORITHMS.md §2) to the ray's: with a
    // flipped n.x or n.y the step would go the wrong way.
    const int n = 64;
    const double s = 0.2;
    Image depth(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) depth.at(x, y) = float(0.2 + 0.004 * x + 0.006 * y);  // deeper right and down
    const Image normals = computeNormals(depth, s, false);
    const HeightField hf(depth, false);
    const ReliefSearch search(hf, &normals);
    const double views[][2] = {{0.3, -0.2}, {-0.3, 0.2}, {0.25, 0.25}, {-0.2, -0.3}, {0.0, 0.0}};
    for (const auto& v : views) {
        const ViewRay view = viewRay(0.5, 0.5, v[0], v[1], -1.0, s);
        const double exact = hf.firstHit(view.ray).t;
        const double got = search.run(Method::ParallaxSlope, view, StepCounts{}).t;
        QVERIFY2(std::fabs(got - exact) <= 1e-5,
                 qPrintable(QStringLiteral("view (%1,%2): slope %3, exact %4").arg(v[0]).arg(v[1]).arg(got).arg(exact)));
    }

    // A ridge: two planes meeting along the middle row, deeper toward the top and bottom. The
    // normal must be read where the ray enters (v up: row (1 - v) H): a ray entering the upper
    // half lands on the upper plane, one entering the lower half on the lower plane. Reading
    // the normal map upside down would take the other plane's normal.
    Image ridge(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) ridge.at(x, y) = float(0.2 + 0.008 * std::fabs(y - (n - 1) / 2.0) + 0.002 * x);
    const Image ridgeNormals = computeNormals(ridge, s, false);
    const HeightField ridgeField(ridge, false);
    const ReliefSearch ridgeSearch(ridgeField, &ridgeNormals);
    for (double v0 : {0.8, 0.2})
        for (const auto& v : views) {
            const ViewRay view = viewRay(0.5, v0, v[0], v[1], -1.0, s);
            const double exact = ridgeField.firstHit(view.ray).t;
            const double got = ridgeSearch.run(Method::ParallaxSlope, view, StepCounts{}).t;
            QVERIFY2(std::fabs(got - exact) <= 1e-5, qPrintable(QStringLiteral("ridge, v0 %1 view (%2,%3): slope %4, exact %5")
                                                                    .arg(v0).arg(v[0]).arg(v[1]).arg(got).arg(exact)));
        }
}

void TestSearch::neverBeforeTheExactHit() {
    // Linear search reports a sample inside the solid, so never a t before the exact first
    // hit. Binary and relief keep a bound inside and report the middle of their last bracket,
    // so they never come before it by more than their resolution. When the linear bracket
    // holds exactly one crossing, relief must find it within its resolution.
    const SmoothCases cases;
    int single = 0;
    for (const SmoothCase& c : cases.cases) {
        const HeightField& hf = cases.fields[c.field];
        const ReliefSearch search(hf);
        for (const StepCounts& steps : smoothStepSets) {
            const QString what = c.describe(steps);
            const double lin = search.run(Method::Linear, c.view, steps).t;
            QVERIFY2(lin >= c.exact - 1e-12, qPrintable(what + QStringLiteral(": linear %1").arg(lin)));
            for (Method m : {Method::Binary, Method::Relief}) {
                const double t = search.run(m, c.view, steps).t;
                QVERIFY2(t >= c.exact - methodResolution(m, steps) - 1e-12,
                         qPrintable(what + QStringLiteral(": %1 %2").arg(methodName(m).data()).arg(t)));
            }
            if (singleCrossingBracket(hf, search, c, steps)) {
                ++single;
                const double t = search.run(Method::Relief, c.view, steps).t;
                QVERIFY2(std::fabs(t - c.exact) <= methodResolution(Method::Relief, steps),
                         qPrintable(what + QStringLiteral(": relief %1").arg(t)));
            }
        }
    }
    QVERIFY(single > int(cases.cases.size()));  // most brackets hold one crossing: the check ran
}

void TestSearch::intervalWithinItsResolution() {
    // methodResolution documents the precision a search guarantees on a surface it does not
    // skip, and shadowEpsilon is sized from it. For interval mapping that is (1/N) 2^-K: after
    // the linear stage has bracketed a single crossing, the secant steps must land within it.
    const SmoothCases cases;
    int single = 0, off = 0;
    QString first;
    double worst = 0.0;
    for (const SmoothCase& c : cases.cases) {
        const HeightField& hf = cases.fields[c.field];
        const ReliefSearch search(hf);
        for (const StepCounts& steps : smoothStepSets) {
            if (!singleCrossingBracket(hf, search, c, steps)) continue;
            ++single;
            const double t = search.run(Method::Interval, c.view, steps).t;
            const double res = methodResolution(Method::Interval, steps);
            if (std::fabs(t - c.exact) > res) {
                if (off++ == 0) first = c.describe(steps) + QStringLiteral(": interval %1").arg(t, 0, 'g', 17);
                worst = std::max(worst, std::fabs(t - c.exact) / res);
            }
        }
    }
    QVERIFY(single > int(cases.cases.size()));
    QVERIFY2(off == 0, qPrintable(QStringLiteral("%1 of %2 single-crossing brackets end farther than the "
                                                 "resolution from the exact hit (worst %3 x resolution); first: %4")
                                      .arg(off).arg(single).arg(worst).arg(first)));
}

void TestSearch::binaryAloneTakesALaterCrossing() {
    // Two thin walls. The ray enters the first before t = 0.5 and leaves it again, so it is
    // outside at t = 0.5; binary search over [0, 1] then keeps [0.5, 1] and converges to the
    // second wall, skipping the first intersection (ALGORITHMS.md §3: "unsafe" method).
    const HeightField hf(wallMap({{19, 21}, {42, 44}}), false);
    const ReliefSearch search(hf);
    const ViewRay view = viewRay(0.1, 0.5, 4.0, 0.0, -1.0, 0.2);  // du = 0.8 per unit depth
    QVERIFY(std::fabs(view.ray.du - 0.8) < 1e-12);
    const double exact = hf.firstHit(view.ray).t;
    QVERIFY2(exact > 0.2 && exact < 0.3, qPrintable(QString::number(exact)));  // the first wall's face
    QVERIFY(hf.f(view.ray, 0.5) > 0.0);  // through the first wall and out by t = 0.5
    const StepCounts steps{64, 8, 2, 4};
    const double binary = search.run(Method::Binary, view, steps).t;
    QVERIFY2(binary > exact + 0.1, qPrintable(QStringLiteral("binary %1, exact %2").arg(binary).arg(exact)));
    QVERIFY2(binary > 0.5, qPrintable(QString::number(binary)));
    // It is still a real crossing (the second wall's face), found to its resolution.
    const double res = methodResolution(Method::Binary, steps);
    QVERIFY(crossings(hf, view.ray, binary - res, binary + res) >= 1);
    // Linear steps of 1/64 cannot jump the first wall: relief finds the first hit.
    const double relief = search.run(Method::Relief, view, steps).t;
    QVERIFY2(std::fabs(relief - exact) <= methodResolution(Method::Relief, steps),
             qPrintable(QStringLiteral("relief %1, exact %2").arg(relief).arg(exact)));
}

void TestSearch::linearSkipsAThinWall() {
    // A one-texel spike: the ray is inside it only for t in about [0.462, 0.480], between the
    // linear samples 0.4 and 0.5 of N = 10, so linear search (and relief built on it) misses it
    // and stops on the floor; N = 64 samples t = 30/64 inside it.
    const HeightField hf(wallMap({{30, 30}}), false);
    const ReliefSearch search(hf);
    const ViewRay view = viewRay(0.1, 0.5, 4.0, 0.0, -1.0, 0.2);
    const double exact = hf.firstHit(view.ray).t;
    QVERIFY2(exact > 0.45 && exact < 0.48, qPrintable(QString::number(exact)));
    const StepCounts coarse{10, 8, 2, 4}, fine{64, 8, 2, 4};
    QVERIFY(search.run(Method::Linear, view, coarse).t > exact + 0.3);
    QVERIFY(search.run(Method::Relief, view, coarse).t > exact + 0.3);
    QVERIFY(std::fabs(search.run(Method::Relief, view, fine).t - exact) <= methodResolution(Method::Relief, fine));
}

void TestSearch::methodNamesRoundTrip() {
    std::set<std::string> names;
    std::set<int> seen;
    const std::string list = methodList();
    for (Method m : allMethods) {
        const std::string_view name = methodName(m);
        QVERIFY(!name.empty());
        QVERIFY(name != "unknown");
        const auto parsed = parseMethod(name);
        QVERIFY2(parsed && *parsed == m, std::string(name).c_str());
        names.insert(std::string(name));
        seen.insert(int(m));
        QVERIFY2(list.find(std::string(name)) != std::string::npos, std::string(name).c_str());
    }
    // Every method once, with its own name.
    QCOMPARE(int(names.size()), int(allMethods.size()));
    QCOMPARE(int(seen.size()), int(Method::MaxMip) + 1);  // the last enumerator
    QCOMPARE(std::count(list.begin(), list.end(), ','), std::ptrdiff_t(allMethods.size() - 1));
    for (const char* bad : {"", "Relief", "relief ", "cones", "cone_secant", "parallax_limited"}) QVERIFY2(!parseMethod(bad), bad);
}

void TestSearch::stepDefaultsFollowTheSpec() {
    // ALGORITHMS.md §3: seed defaults: N = 10 linear, M = 8 binary, K = 2 secant, K = 4 iterations.
    const StepCounts s;
    QCOMPARE(s.linear, 10);
    QCOMPARE(s.binary, 8);
    QCOMPARE(s.secant, 2);
    QCOMPARE(s.iterations, 4);
    QCOMPARE(s.cone, 16);  // issue 13: 16 safe cone steps (the seed's 10 were for unsafe cones; ALGORITHMS.md §3.7)
}

void TestSearch::methodUsesTable_data() {
    QTest::addColumn<Method>("method");
    QTest::addColumn<bool>("linear");
    QTest::addColumn<bool>("binary");
    QTest::addColumn<bool>("secant");
    QTest::addColumn<bool>("iterations");
    QTest::addColumn<bool>("searches");
    // ALGORITHMS.md §3: table: which step counts each method reads, and which search along the ray;
    // row names are the documented method names (README).
    QTest::newRow("texture") << Method::Texture << false << false << false << false << false;
    QTest::newRow("normal") << Method::Normal << false << false << false << false << false;
    QTest::newRow("parallax") << Method::Parallax << false << false << false << false << false;
    QTest::newRow("parallax-limited") << Method::ParallaxLimited << false << false << false << false << false;
    QTest::newRow("parallax-slope") << Method::ParallaxSlope << false << false << false << false << false;
    QTest::newRow("parallax-iterative") << Method::ParallaxIterative << false << false << false << true << false;
    QTest::newRow("linear") << Method::Linear << true << false << false << false << true;
    QTest::newRow("binary") << Method::Binary << false << true << false << false << true;
    QTest::newRow("relief") << Method::Relief << true << true << false << false << true;
    QTest::newRow("interval") << Method::Interval << true << false << true << false << true;
    // Cone methods read linear steps for their fallback (cone steps ending above the surface).
    QTest::newRow("cone") << Method::Cone << true << true << false << false << true;
    QTest::newRow("cone-secant") << Method::ConeSecant << true << false << true << false << true;
    QTest::newRow("cone-conservative") << Method::ConeConservative << true << true << false << false << true;
}

void TestSearch::methodUsesTable() {
    QFETCH(Method, method);
    QFETCH(bool, linear);
    QFETCH(bool, binary);
    QFETCH(bool, secant);
    QFETCH(bool, iterations);
    QFETCH(bool, searches);
    // The row names are the names the CLI, project files and README use.
    const std::string_view name = methodName(method);
    QCOMPARE(QString::fromLatin1(name.data(), qsizetype(name.size())), QString::fromLatin1(QTest::currentDataTag()));
    QCOMPARE(parseMethod(QTest::currentDataTag()), std::optional<Method>(method));
    QCOMPARE(methodUses(method, StepKind::Linear), linear);
    QCOMPARE(methodUses(method, StepKind::Binary), binary);
    QCOMPARE(methodUses(method, StepKind::Secant), secant);
    QCOMPARE(methodUses(method, StepKind::Iterations), iterations);
    QCOMPARE(methodSearches(method), searches);
    // A resolution only where there is a search to have one.
    QCOMPARE(methodResolution(method, StepCounts{}) > 0.0, searches);
}

QTEST_APPLESS_MAIN(TestSearch)
#include "tst_search.moc"
