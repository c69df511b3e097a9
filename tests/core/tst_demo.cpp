// The procedural demo wall: deterministic, a real relief in [0,1], a valid colour, and
// seamless when tiled (the wrap-around neighbours look like any other neighbours).
#include "core/relief/DemoScene.hpp"
#include "core/Error.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>

using namespace relievo;

namespace {

struct SeamStats {
    double seamMean = 0, seamMax = 0;          // wrap-around pairs (last column/row with the first)
    double neighbourMean = 0, neighbourMax = 0;  // every ordinary adjacent pair
};

// Absolute differences of adjacent pixels in channel c, along x (or y when `vertical`).
SeamStats seamStats(const Image& img, int c, bool vertical) {
    const int W = img.width, H = img.height;
    const int along = vertical ? H : W, across = vertical ? W : H;
    auto at = [&](int a, int b) { return double(vertical ? img.at(b, a, c) : img.at(a, b, c)); };
    SeamStats s;
    long count = 0;
    for (int b = 0; b < across; ++b) {
        for (int a = 0; a + 1 < along; ++a) {
            const double d = std::fabs(at(a + 1, b) - at(a, b));
            s.neighbourMean += d;
            s.neighbourMax = std::max(s.neighbourMax, d);
            ++count;
        }
        const double d = std::fabs(at(0, b) - at(along - 1, b));
        s.seamMean += d;
        s.seamMax = std::max(s.seamMax, d);
    }
    s.neighbourMean /= double(count);
    s.seamMean /= double(across);
    return s;
}

}  // namespace

class TestDemo : public QObject {
    Q_OBJECT

private slots:
    void deterministic();
    void sizesAndChannels();
    void depthIsARealRelief();
    void colourIsValid();
    void tilesSeamlessly();
    void badSizesRejected();
};

void TestDemo::deterministic() {
    const DemoScene a = makeDemoScene(), b = makeDemoScene();
    QVERIFY(a.depth.pixels == b.depth.pixels);
    QVERIFY(a.color.pixels == b.color.pixels);
    const DemoScene c = makeDemoScene(128), d = makeDemoScene(128);
    QVERIFY(c.depth.pixels == d.depth.pixels);
    QVERIFY(c.color.pixels == d.color.pixels);
}

void TestDemo::sizesAndChannels() {
    const DemoScene def = makeDemoScene();
    QCOMPARE(def.depth.width, 384);
    QCOMPARE(def.depth.height, 384);
    QCOMPARE(def.depth.channels, 1);
    QCOMPARE(def.color.width, 384);
    QCOMPARE(def.color.height, 384);
    QCOMPARE(def.color.channels, 3);
    const DemoScene small = makeDemoScene(64);
    QCOMPARE(small.depth.width, 64);
    QCOMPARE(small.color.height, 64);
}

void TestDemo::depthIsARealRelief() {
    for (int size : {64, 384}) {
        const DemoScene s = makeDemoScene(size);
        float lo = 1.0f, hi = 0.0f;
        for (float v : s.depth.pixels) {
            QVERIFY(std::isfinite(v));
            QVERIFY(v >= 0.0f && v <= 1.0f);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        // Brick faces near the top, mortar joints deep: a relief worth rendering.
        QVERIFY2(hi - lo > 0.5f, qPrintable(QStringLiteral("size %1: depth range %2..%3").arg(size).arg(lo).arg(hi)));
    }
}

void TestDemo::colourIsValid() {
    const DemoScene s = makeDemoScene();
    double sum[3] = {0, 0, 0};
    for (std::size_t i = 0; i < s.color.pixels.size(); ++i) {
        const float v = s.color.pixels[i];
        QVERIFY(std::isfinite(v));
        QVERIFY(v >= 0.0f && v <= 1.0f);
        sum[i % 3] += v;
    }
    // Not black, and brick red dominates (R > G > B on average).
    QVERIFY(sum[0] > sum[1] && sum[1] > sum[2] && sum[2] > 0.0);
}

void TestDemo::tilesSeamlessly() {
    // When the texture repeats, column W-1 meets column 0 (and the last row the first). If the
    // pattern tiles, those pairs are statistically like any other adjacent pair; a wall that
    // did not tile would put a cut through bricks and noise along the seam.
    for (int size : {128, 384}) {
        const DemoScene s = makeDemoScene(size);
        for (bool vertical : {false, true}) {
            for (int c = -1; c < 3; ++c) {
                const SeamStats st = c < 0 ? seamStats(s.depth, 0, vertical) : seamStats(s.color, c, vertical);
                const QString what = QStringLiteral("size %1 %2 %3: seam mean %4 max %5, neighbours mean %6 max %7")
                                         .arg(size).arg(vertical ? "top/bottom" : "left/right")
                                         .arg(c < 0 ? QStringLiteral("depth") : QStringLiteral("colour %1").arg(c))
                                         .arg(st.seamMean).arg(st.seamMax).arg(st.neighbourMean).arg(st.neighbourMax);
                QVERIFY2(st.seamMax <= st.neighbourMax, qPrintable(what));
                QVERIFY2(st.seamMean <= 1.5 * st.neighbourMean, qPrintable(what));
            }
        }
    }
}

void TestDemo::badSizesRejected() {
    for (int size : {0, -64, 32, 100, 63}) {
        bool threw = false;
        try {
            makeDemoScene(size);
        } catch (const Error&) {
            threw = true;
        }
        QVERIFY2(threw, qPrintable(QString::number(size)));
    }
}

QTEST_APPLESS_MAIN(TestDemo)
#include "tst_demo.moc"
