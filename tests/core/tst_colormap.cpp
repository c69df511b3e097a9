// Colour maps: no-data texels (pure yellow) get alpha 0 and the RGB of a nearest valid texel, so
// that bilinear filtering next to a hole only ever mixes valid colours. Checked against a brute
// force nearest search on maps where every valid texel has its own colour.
#include "core/image/ColorMap.hpp"

#include <QtTest>

#include <cmath>
#include <limits>
#include <random>

using namespace relievo;

namespace {

// RGBA with a colour unique to each texel; `holeAt(x, y)` marks alpha 0 (RGB left yellow).
template <class F>
Image uniqueColours(int w, int h, F holeAt) {
    Image img(w, h, 4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool hole = holeAt(x, y);
            img.at(x, y, 0) = hole ? 1.0f : float(x + 1) / float(w + 1);
            img.at(x, y, 1) = hole ? 1.0f : float(y + 1) / float(h + 1);
            img.at(x, y, 2) = hole ? 0.0f : 0.25f + 0.5f * float((x * 7 + y * 13) % 11) / 10.0f;
            img.at(x, y, 3) = hole ? 0.0f : 1.0f;
        }
    return img;
}

// Every hole's RGB is the RGB of some valid texel at the least distance; valid texels and all
// alpha values are untouched. Returns a message, empty when all is well.
QString checkAgainstBruteForce(const Image& before, const Image& after) {
    const int w = before.width, h = before.height;
    bool anyValid = false;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) anyValid |= before.at(x, y, 3) >= 0.5f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (after.at(x, y, 3) != before.at(x, y, 3)) return QString("alpha changed at (%1, %2)").arg(x).arg(y);
            const bool hole = before.at(x, y, 3) < 0.5f;
            if (!hole || !anyValid) {
                for (int c = 0; c < 3; ++c)
                    if (after.at(x, y, c) != before.at(x, y, c)) return QString("texel (%1, %2) changed").arg(x).arg(y);
                continue;
            }
            long best = std::numeric_limits<long>::max();
            for (int v = 0; v < h; ++v)
                for (int u = 0; u < w; ++u)
                    if (before.at(u, v, 3) >= 0.5f) best = std::min(best, long(u - x) * (u - x) + long(v - y) * (v - y));
            bool matched = false;
            for (int v = 0; v < h && !matched; ++v)
                for (int u = 0; u < w && !matched; ++u)
                    matched = before.at(u, v, 3) >= 0.5f && long(u - x) * (u - x) + long(v - y) * (v - y) == best &&
                              after.at(x, y, 0) == before.at(u, v, 0) && after.at(x, y, 1) == before.at(u, v, 1) &&
                              after.at(x, y, 2) == before.at(u, v, 2);
            if (!matched)
                return QString("hole (%1, %2): colour (%3, %4, %5) is not that of a valid texel at distance^2 %6")
                    .arg(x).arg(y).arg(after.at(x, y, 0)).arg(after.at(x, y, 1)).arg(after.at(x, y, 2)).arg(best);
        }
    return {};
}

}  // namespace

class TestColorMap : public QObject {
    Q_OBJECT

private slots:
    void dilationEqualsBruteForce_data() {
        QTest::addColumn<int>("w");
        QTest::addColumn<int>("h");
        QTest::addColumn<double>("holeFraction");
        QTest::addColumn<int>("seed");
        const int sizes[][2] = {{1, 1}, {1, 9}, {9, 1}, {2, 2}, {17, 5}, {5, 17}, {40, 31}, {64, 64}, {130, 3}, {1100, 3}};
        for (auto& s : sizes)
            for (double f : {0.0, 0.1, 0.5, 0.9, 0.99, 1.0})
                QTest::addRow("%dx%d holes %.2f", s[0], s[1], f) << s[0] << s[1] << f << s[0] * 131 + s[1] * 7 + int(f * 100);
    }
    void dilationEqualsBruteForce() {
        QFETCH(int, w);
        QFETCH(int, h);
        QFETCH(double, holeFraction);
        QFETCH(int, seed);
        std::mt19937 rng(static_cast<std::uint32_t>(seed));
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<char> holes(std::size_t(w) * h);
        for (char& c : holes) c = u(rng) < holeFraction;
        const Image before = uniqueColours(w, h, [&](int x, int y) { return holes[std::size_t(y) * w + x] != 0; });
        Image after = before;
        dilateIntoHoles(after);
        const QString err = checkAgainstBruteForce(before, after);
        QVERIFY2(err.isEmpty(), qPrintable(err));
    }

    // Shapes random holes rarely make: a single valid texel, holes along the borders, a big
    // hole with a ragged edge, a valid diagonal line (distance ties in every direction).
    void dilationOfStructuredHoles_data() {
        QTest::addColumn<int>("shape");
        QTest::newRow("one valid texel") << 0;
        QTest::newRow("border frame of holes") << 1;
        QTest::newRow("disc hole") << 2;
        QTest::newRow("valid diagonal") << 3;
        QTest::newRow("valid corners only") << 4;
    }
    void dilationOfStructuredHoles() {
        QFETCH(int, shape);
        const int w = 48, h = 37;
        auto hole = [&](int x, int y) {
            switch (shape) {
            case 0: return !(x == 31 && y == 6);
            case 1: return x < 3 || y < 4 || x >= w - 5 || y >= h - 2;
            case 2: return (x - 20) * (x - 20) + (y - 18) * (y - 18) < 15 * 15 + (x * y) % 17;
            case 3: return x != y;
            default: return !((x == 0 || x == w - 1) && (y == 0 || y == h - 1));
            }
        };
        const Image before = uniqueColours(w, h, hole);
        Image after = before;
        dilateIntoHoles(after);
        const QString err = checkAgainstBruteForce(before, after);
        QVERIFY2(err.isEmpty(), qPrintable(err));
    }

    // The loader path: sRGB pure yellow becomes a hole (alpha 0) whose RGB is a neighbour's
    // linear colour, never yellow; float maps have no marker.
    void loaderMarksAndFillsYellow() {
        Image srgb(6, 4, 3);
        auto yellowAt = [](int x, int) { return x >= 2 && x <= 3; };  // two whole columns
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 6; ++x) {
                srgb.at(x, y, 0) = yellowAt(x, y) ? 1.0f : 0.1f + 0.1f * float(x);
                srgb.at(x, y, 1) = yellowAt(x, y) ? 1.0f : 0.3f + 0.1f * float(y);
                srgb.at(x, y, 2) = yellowAt(x, y) ? 0.0f : 0.8f;
            }
        const ColorMap cm = colorFromImage(srgb, true, "test");
        QCOMPARE(cm.noDataPixels, std::size_t(8));
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 6; ++x) {
                QCOMPARE(cm.rgba.at(x, y, 3), yellowAt(x, y) ? 0.0f : 1.0f);
                // A hole takes the colour of the valid texel beside it in its row (distance 1).
                const int sx = !yellowAt(x, y) ? x : x == 2 ? 1 : 4;
                QCOMPARE(cm.rgba.at(x, y, 0), srgbToLinear(0.1f + 0.1f * float(sx)));
                QCOMPARE(cm.rgba.at(x, y, 1), srgbToLinear(0.3f + 0.1f * float(y)));
                QCOMPARE(cm.rgba.at(x, y, 2), srgbToLinear(0.8f));
            }
        const ColorMap linear = colorFromImage(srgb, false, "linear");
        QCOMPARE(linear.noDataPixels, std::size_t(0));
        QCOMPARE(linear.rgba.at(2, 2, 0), 1.0f);
    }
};

QTEST_APPLESS_MAIN(TestColorMap)
#include "tst_colormap.moc"
