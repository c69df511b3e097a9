// The two rough maps of our own making (core/relief/RoughMaps): deterministic, normalised,
// tileable, and rough in the way their names say.
#include "core/Error.hpp"
#include "core/relief/RoughMaps.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>

using namespace relievo;

namespace {

// Mean |difference| between horizontally adjacent columns: over the whole map, the largest for
// one pair of interior columns, and across the wrap (last → first column).
void columnSteps(const Image& d, double& adjacent, double& worstColumn, double& wrap) {
    adjacent = worstColumn = wrap = 0;
    for (int x = 0; x < d.width; ++x) {
        double column = 0;
        for (int y = 0; y < d.height; ++y) column += std::abs(d.at((x + 1) % d.width, y) - d.at(x, y));
        column /= d.height;
        if (x + 1 < d.width) adjacent += column / (d.width - 1), worstColumn = std::max(worstColumn, column);
        else wrap = column;
    }
}

}  // namespace

class RoughMaps : public QObject {
    Q_OBJECT
private slots:
    void bothMaps_data() {
        QTest::addColumn<int>("map");
        QTest::newRow("rock") << int(RoughMap::Rock);
        QTest::newRow("cracks") << int(RoughMap::Cracks);
    }
    void bothMaps() {
        QFETCH(int, map);
        const RoughMap m = RoughMap(map);
        const Image a = makeRoughMap(m, 256, 1), b = makeRoughMap(m, 256, 1), c = makeRoughMap(m, 256, 2);
        QVERIFY(a.pixels == b.pixels);
        QVERIFY(a.pixels != c.pixels);
        const auto [lo, hi] = std::minmax_element(a.pixels.begin(), a.pixels.end());
        QCOMPARE(*lo, 0.0f);
        QCOMPARE(*hi, 1.0f);
        double adjacent = 0, worstColumn = 0, wrap = 0;
        columnSteps(a, adjacent, worstColumn, wrap);
        qInfo("%s: mean step %.4f between columns (worst pair %.4f), %.4f across the wrap", roughMapName(m), adjacent,
              worstColumn, wrap);
        QVERIFY(wrap <= worstColumn);  // it tiles: the seam is no worse than some interior column pair
        QVERIFY(adjacent > 0.01);        // rough: 256 px of a smooth ramp would step 0.004
        QCOMPARE(roughMapFromName(roughMapName(m)), m);
    }
    void cracksAreNarrowAndDeep() {
        const Image d = makeRoughMap(RoughMap::Cracks, 512, 1);
        std::size_t deep = 0;
        for (float v : d.pixels) deep += v > 0.6f ? 1 : 0;
        std::vector<float> sorted = d.pixels;
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
        const double share = double(deep) / d.pixels.size(), median = sorted[sorted.size() / 2];
        qInfo("cracks: %.1f%% of the pixels deeper than 0.6, median depth %.3f", 100 * share, median);
        QVERIFY(share > 0.02 && share < 0.3);
        QVERIFY(median < 0.45);
    }
    void badInputs() {
        QVERIFY_THROWS_EXCEPTION(Error, makeRoughMap(RoughMap::Rock, 100));
        QVERIFY_THROWS_EXCEPTION(Error, makeRoughMap(RoughMap::Rock, 8));
        QVERIFY_THROWS_EXCEPTION(Error, roughMapFromName("gravel"));
    }
};

QTEST_GUILESS_MAIN(RoughMaps)
#include "tst_roughmaps.moc"
