// Sobel normals (ALGORITHMS.md §2) and the normal / relief texture files that carry them.
//
// The analytic cases use depth ramps, whose Sobel gradient is exact: a ramp that grows by `a`
// per texel gives gx (or gy) = 8a in the interior, so the normal is known in closed form.
// Orientation is checked both against the formula and geometrically (the normal leans toward
// where the surface falls, i.e. toward growing depth) on a non-square map, so a transposed
// image, a flipped v axis or an axis scaled by H instead of W cannot pass.
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"

#include <QColor>
#include <QImage>
#include <QTemporaryDir>
#include "ErrorMessages.hpp"

#include <QtTest>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

using namespace relievo;
using relievo::testing::contains;
using relievo::testing::errorFrom;

namespace {

std::string filePath(const QTemporaryDir& dir, const char* name) { return dir.filePath(name).toStdString(); }

struct Vec3 {
    double x, y, z;
};
Vec3 normalized(double x, double y, double z) {
    const double l = std::sqrt(x * x + y * y + z * z);
    return {x / l, y / l, z / l};
}
Vec3 normalAt(const Image& n, int x, int y) { return {n.at(x, y, 0), n.at(x, y, 1), n.at(x, y, 2)}; }

// Asserts |a - b| <= tol with the location in the failure message.
#define CHECK_NEAR(a, b, tol, what)                                                                          \
    do {                                                                                                     \
        const double a_ = (a), b_ = (b);                                                                     \
        QVERIFY2(std::fabs(a_ - b_) <= (tol),                                                                \
                 qPrintable(QStringLiteral("%1: %2 vs expected %3").arg(what).arg(a_, 0, 'g', 10).arg(b_, 0, 'g', 10))); \
    } while (0)

// A radially symmetric bump (high in the middle: small depth) centred on texel (cx, cy), away
// from the centre of a 48x20 map, so left/right and up/down are distinguishable. Depth reaches
// exactly 0 at the centre (the top surface), which matters for packed textures (alpha 0).
Image bumpMap(int w = 48, int h = 20, int cx = 14, int cy = 6, double sigma = 2.5) {
    Image d(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double r2 = double((x - cx) * (x - cx) + (y - cy) * (y - cy));
            d.at(x, y) = float(0.7 * (1.0 - std::exp(-r2 / (2.0 * sigma * sigma))));
        }
    return d;
}

}  // namespace

class TestNormals : public QObject {
    Q_OBJECT

private slots:
    void constantDepthIsExactlyUp();
    void uRampGivesAnalyticTilt();
    void vRampGivesAnalyticTilt();
    void asymmetricBumpOrientation();
    void edgesClampOrWrap();
    void unsignedPngRoundTrip_data();
    void unsignedPngRoundTrip();
    void floatNormalMapIsSigned();
    void normalMapErrorsNameTheFile();
    void reliefTextureRoundTrip_data();
    void reliefTextureRoundTrip();
    void reliefPngFromAnotherWriter();
    void reliefPngWrittenWithStraightAlpha();
    void reliefTextureNeedsFourChannels();
};

void TestNormals::constantDepthIsExactlyUp() {
    // A flat surface has zero Sobel gradient: the normal must be exactly +z, whatever the depth,
    // scale or edge mode (a constant also wraps onto itself).
    for (float d : {0.0f, 0.3f, 1.0f})
        for (bool tiling : {false, true}) {
            Image depth(9, 5, 1, d);
            Image n = computeNormals(depth, 0.075, tiling);
            QCOMPARE(n.width, 9);
            QCOMPARE(n.height, 5);
            QCOMPARE(n.channels, 3);
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 9; ++x) {
                    QVERIFY(n.at(x, y, 0) == 0.0f);
                    QVERIFY(n.at(x, y, 1) == 0.0f);
                    QVERIFY(n.at(x, y, 2) == 1.0f);
                }
        }
}

void TestNormals::uRampGivesAnalyticTilt() {
    // depth = a * column: gx = 8a in the interior, gy = 0, so n = normalize(s*W*a, 0, 1).
    // Depth grows toward +u, so the surface z = -s*depth falls toward +u and n.x must be > 0.
    const int W = 32, H = 12;
    const double a = 1.0 / 40.0, s = 0.3;
    Image depth(W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) depth.at(x, y) = float(a * x);
    const Vec3 want = normalized(s * W * a, 0.0, 1.0);
    QVERIFY(want.x > 0.2);  // a tilt large enough that a wrong scale shows
    for (bool tiling : {false, true}) {
        Image n = computeNormals(depth, s, tiling);
        // Rows all equal, so even with wrap the vertical gradient is zero; columns 1..W-2 are
        // the interior where the horizontal neighbours are not clamped / wrapped.
        for (int y = 0; y < H; ++y)
            for (int x = 1; x < W - 1; ++x) {
                const Vec3 got = normalAt(n, x, y);
                CHECK_NEAR(got.x, want.x, 2e-6, QStringLiteral("n.x at (%1,%2)").arg(x).arg(y));
                CHECK_NEAR(got.y, 0.0, 2e-6, QStringLiteral("n.y at (%1,%2)").arg(x).arg(y));
                CHECK_NEAR(got.z, want.z, 2e-6, QStringLiteral("n.z at (%1,%2)").arg(x).arg(y));
            }
    }
}

void TestNormals::vRampGivesAnalyticTilt() {
    // depth = a * row, rows counted from the top. The row below has the larger index and the
    // smaller v, so gy (taken toward the row below) = 8a and n = normalize(0, -s*W*a, 1).
    // Geometrically: depth grows going down the image, i.e. toward -v, so the surface falls
    // toward -v and the normal must lean to -v (n.y < 0).
    // The map is not square: texels are square with the plane 1 wide, so the scale is W for
    // both axes; using H (20) instead of W (48) would give a visibly smaller tilt.
    const int W = 48, H = 20;
    const double a = 1.0 / 25.0, s = 0.1;
    Image depth(W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) depth.at(x, y) = float(a * y);
    const Vec3 want = normalized(0.0, -s * W * a, 1.0);
    QVERIFY(want.y < -0.15);
    Image n = computeNormals(depth, s, false);
    for (int y = 1; y < H - 1; ++y)
        for (int x = 0; x < W; ++x) {
            const Vec3 got = normalAt(n, x, y);
            QVERIFY2(got.y < 0.0, "the normal must lean toward -v, where depth grows");
            QVERIFY2(depth.at(x, y + 1) > depth.at(x, y), "the row below (smaller v) is deeper");
            CHECK_NEAR(got.x, 0.0, 2e-6, QStringLiteral("n.x at (%1,%2)").arg(x).arg(y));
            CHECK_NEAR(got.y, want.y, 2e-6, QStringLiteral("n.y at (%1,%2)").arg(x).arg(y));
            CHECK_NEAR(got.z, want.z, 2e-6, QStringLiteral("n.z at (%1,%2)").arg(x).arg(y));
        }
}

void TestNormals::asymmetricBumpOrientation() {
    // A bump (a high spot) off-centre on a 48x20 map. The surface falls away from the top in
    // every direction, so the normal leans away from the centre: right of it n.x > 0, left
    // n.x < 0, above it (smaller row, larger v) n.y > 0, below n.y < 0.
    const int cx = 14, cy = 6;
    const double s = 0.5;
    const Image depth = bumpMap(48, 20, cx, cy);
    const Image n = computeNormals(depth, s, false);

    // The centre is a symmetric extremum: zero gradient.
    CHECK_NEAR(n.at(cx, cy, 0), 0.0, 1e-6, QStringLiteral("n.x at the top"));
    CHECK_NEAR(n.at(cx, cy, 1), 0.0, 1e-6, QStringLiteral("n.y at the top"));

    for (int k = 1; k <= 4; ++k) {
        const Vec3 right = normalAt(n, cx + k, cy), left = normalAt(n, cx - k, cy);
        const Vec3 up = normalAt(n, cx, cy - k), down = normalAt(n, cx, cy + k);
        QVERIFY2(right.x > 0.01, qPrintable(QStringLiteral("right of the bump, k=%1: n.x=%2").arg(k).arg(right.x)));
        QVERIFY2(left.x < -0.01, qPrintable(QStringLiteral("left of the bump, k=%1: n.x=%2").arg(k).arg(left.x)));
        QVERIFY2(up.y > 0.01, qPrintable(QStringLiteral("above the bump, k=%1: n.y=%2").arg(k).arg(up.y)));
        QVERIFY2(down.y < -0.01, qPrintable(QStringLiteral("below the bump, k=%1: n.y=%2").arg(k).arg(down.y)));
        // On the axes through the centre the other component vanishes by symmetry.
        CHECK_NEAR(right.y, 0.0, 1e-6, QStringLiteral("n.y right, k=%1").arg(k));
        CHECK_NEAR(up.x, 0.0, 1e-6, QStringLiteral("n.x above, k=%1").arg(k));
        // Mirror symmetry, and the same slope along u and v: texels are square, so a round
        // bump must tilt equally along both axes even though the map is not square.
        CHECK_NEAR(left.x, -right.x, 1e-6, QStringLiteral("left/right mirror, k=%1").arg(k));
        CHECK_NEAR(down.y, -up.y, 1e-6, QStringLiteral("up/down mirror, k=%1").arg(k));
        CHECK_NEAR(up.y, right.x, 1e-6, QStringLiteral("u and v slopes equal, k=%1").arg(k));
    }

    // Geometric check everywhere in the interior, independent of the Sobel formula: the
    // horizontal part of the normal points toward increasing depth in (u, v) (v up, so the
    // v derivative is the row above minus the row below).
    int leaning = 0;
    for (int y = 1; y < depth.height - 1; ++y)
        for (int x = 1; x < depth.width - 1; ++x) {
            const double ddu = depth.at(x + 1, y) - depth.at(x - 1, y);
            const double ddv = depth.at(x, y - 1) - depth.at(x, y + 1);
            const double dot = n.at(x, y, 0) * ddu + n.at(x, y, 1) * ddv;
            if (std::hypot(ddu, ddv) < 1e-4) continue;  // flat far field: no direction to check
            QVERIFY2(dot > 0.0, qPrintable(QStringLiteral("normal leans uphill at (%1,%2)").arg(x).arg(y)));
            ++leaning;
        }
    QVERIFY(leaning > 100);  // the check above really ran over the bump's flanks
}

void TestNormals::edgesClampOrWrap() {
    // At the border the missing neighbour is the edge texel itself (clamp) or the texel on the
    // opposite side (wrap, for tiling textures). With a ramp both give closed forms:
    //   clamp: gx = 4a at either end column (half the interior slope);
    //   wrap:  gx = 4(d(1) - d(W-1)) = 4a(2 - W) at column 0 and 4(d(0) - d(W-2)) = -4a(W-2)
    //          at column W-1: the seam of a ramp is a cliff back to the start.
    const int W = 16, H = 6;
    const double a = 1.0 / 20.0, s = 0.5;
    Image uRamp(W, H, 1), vRamp(W, H, 1);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            uRamp.at(x, y) = float(a * x);
            vRamp.at(x, y) = float(a * y);
        }
    const double edgeGx = s * W * (4.0 * a) / 8.0;
    const double wrapGx = s * W * (4.0 * a * (2 - W)) / 8.0;
    const Image nc = computeNormals(uRamp, s, false), nw = computeNormals(uRamp, s, true);
    for (int y = 0; y < H; ++y) {
        for (int x : {0, W - 1}) {
            const Vec3 c = normalized(edgeGx, 0.0, 1.0), w = normalized(wrapGx, 0.0, 1.0);
            CHECK_NEAR(nc.at(x, y, 0), c.x, 2e-6, QStringLiteral("clamped n.x at column %1").arg(x));
            CHECK_NEAR(nc.at(x, y, 2), c.z, 2e-6, QStringLiteral("clamped n.z at column %1").arg(x));
            CHECK_NEAR(nw.at(x, y, 0), w.x, 2e-6, QStringLiteral("wrapped n.x at column %1").arg(x));
            CHECK_NEAR(nw.at(x, y, 2), w.z, 2e-6, QStringLiteral("wrapped n.z at column %1").arg(x));
        }
        // Away from the border the edge mode does not matter.
        for (int x = 1; x < W - 1; ++x)
            for (int c = 0; c < 3; ++c) QCOMPARE(nc.at(x, y, c), nw.at(x, y, c));
    }
    // The same along v: gy = 4a at the top and bottom rows when clamped, 4a(2 - H) at the
    // top row when wrapped; n.y = -s*W*gy/8.
    const Image vc = computeNormals(vRamp, s, false), vw = computeNormals(vRamp, s, true);
    for (int x = 0; x < W; ++x) {
        const Vec3 c = normalized(0.0, -s * W * (4.0 * a) / 8.0, 1.0);
        const Vec3 top = normalized(0.0, -s * W * (4.0 * a * (2 - H)) / 8.0, 1.0);
        const Vec3 bottom = normalized(0.0, -s * W * (-4.0 * a * (H - 2)) / 8.0, 1.0);
        CHECK_NEAR(vc.at(x, 0, 1), c.y, 2e-6, QStringLiteral("clamped n.y, top row"));
        CHECK_NEAR(vc.at(x, H - 1, 1), c.y, 2e-6, QStringLiteral("clamped n.y, bottom row"));
        CHECK_NEAR(vw.at(x, 0, 1), top.y, 2e-6, QStringLiteral("wrapped n.y, top row"));
        CHECK_NEAR(vw.at(x, H - 1, 1), bottom.y, 2e-6, QStringLiteral("wrapped n.y, bottom row"));
        QVERIFY(vw.at(x, 0, 1) > 0.0);  // the wrapped seam is a wall rising toward +v
    }
}

void TestNormals::unsignedPngRoundTrip_data() {
    QTest::addColumn<int>("format");
    QTest::addColumn<double>("tolerance");
    // 16 bits: quantisation of (n+1)/2 is 1/131070 per component; 1e-4 leaves room for the
    // renormalisation. 8 bits: 1/510 per component, so a few thousandths after renormalising.
    QTest::newRow("16-bit") << int(PixelFormat::UInt16) << 1e-4;
    QTest::newRow("8-bit") << int(PixelFormat::UInt8) << 6e-3;
}

void TestNormals::unsignedPngRoundTrip() {
    QFETCH(int, format);
    QFETCH(double, tolerance);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image n = computeNormals(bumpMap(), 1.0, false);  // strong tilts: all of [-1,1] used
    const Image enc = encodeNormalsUnsigned(n);
    QCOMPARE(enc.channels, 3);
    for (float v : enc.pixels) QVERIFY(v >= 0.0f && v <= 1.0f);
    const std::string path = filePath(dir, "normals.png");
    writeImage(path, enc, {PixelFormat(format), {}});
    const Image back = loadNormalMap(path);
    QCOMPARE(back.width, n.width);
    QCOMPARE(back.height, n.height);
    QCOMPARE(back.channels, 3);
    for (std::size_t i = 0; i < n.pixels.size(); ++i)
        CHECK_NEAR(back.pixels[i], n.pixels[i], tolerance, QStringLiteral("component %1").arg(i));
}

void TestNormals::floatNormalMapIsSigned() {
    // Float files hold n itself (no (n+1)/2): negative components must survive.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image n = computeNormals(bumpMap(), 1.0, false);
    const std::string path = filePath(dir, "normals.exr");
    writeImage(path, n, {PixelFormat::Float, {}});
    const Image back = loadNormalMap(path);
    QCOMPARE(back.channels, 3);
    for (std::size_t i = 0; i < n.pixels.size(); ++i)
        CHECK_NEAR(back.pixels[i], n.pixels[i], 1e-6, QStringLiteral("component %1").arg(i));
}

void TestNormals::normalMapErrorsNameTheFile() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    // Two channels cannot be xyz.
    const std::string twoCh = filePath(dir, "two-channels.exr");
    writeImage(twoCh, Image(4, 4, 2, 0.5f), {PixelFormat::Float, {}});
    auto e = errorFrom([&] { loadNormalMap(twoCh); });
    QVERIFY2(e && e->find(twoCh) != std::string::npos, e ? e->c_str() : "no error");
    // A zero vector in a float file has no direction.
    Image zero(4, 4, 3, 0.0f);
    zero.at(0, 0, 2) = 1.0f;
    const std::string zeroPath = filePath(dir, "zero.exr");
    writeImage(zeroPath, zero, {PixelFormat::Float, {}});
    e = errorFrom([&] { loadNormalMap(zeroPath); });
    QVERIFY2(e && e->find(zeroPath) != std::string::npos && e->find("15") != std::string::npos,
             e ? e->c_str() : "no error");
}

void TestNormals::reliefTextureRoundTrip_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<int>("format");
    QTest::addColumn<bool>("unsignedNormals");
    QTest::addColumn<double>("tolerance");
    QTest::newRow("float EXR, signed normals") << "relief.exr" << int(PixelFormat::Float) << false << 1e-6;
    QTest::newRow("16-bit TIFF, (n+1)/2") << "relief.tif" << int(PixelFormat::UInt16) << true << 1e-4;
    // PNG stores straight (unassociated) alpha; the depth in A must not scale the normal in
    // RGB, neither when writing nor when reading.
    QTest::newRow("16-bit PNG, (n+1)/2") << "relief.png" << int(PixelFormat::UInt16) << true << 1e-4;
}

void TestNormals::reliefTextureRoundTrip() {
    QFETCH(QString, name);
    QFETCH(int, format);
    QFETCH(bool, unsignedNormals);
    QFETCH(double, tolerance);
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image depth = bumpMap();  // includes depth 0 (alpha 0) at the top of the bump
    const Image n = computeNormals(depth, 1.0, false);
    const Image packed = packRelief(n, depth, unsignedNormals);
    QCOMPARE(packed.channels, 4);
    const std::string path = dir.filePath(name).toStdString();
    writeImage(path, packed, {PixelFormat(format), {}});
    const ReliefTexture rt = loadReliefTexture(path);
    QCOMPARE(rt.normals.channels, 3);
    QCOMPARE(rt.depth.channels, 1);
    QCOMPARE(rt.depth.width, depth.width);
    QCOMPARE(rt.depth.height, depth.height);
    int worst = -1;
    double worstErr = 0.0;
    for (std::size_t i = 0; i < n.pixels.size(); ++i) {
        const double err = std::fabs(rt.normals.pixels[i] - n.pixels[i]);
        if (err > worstErr) worstErr = err, worst = int(i);
    }
    QVERIFY2(worstErr <= tolerance,
             qPrintable(QStringLiteral("normal component %1 (texel %2, %3) off by %4")
                            .arg(worst % 3)
                            .arg((worst / 3) % depth.width)
                            .arg((worst / 3) / depth.width)
                            .arg(worstErr)));
    for (std::size_t i = 0; i < depth.pixels.size(); ++i)
        CHECK_NEAR(rt.depth.pixels[i], depth.pixels[i], tolerance, QStringLiteral("depth %1").arg(i));
}

void TestNormals::reliefPngFromAnotherWriter() {
    // A packed relief PNG as any other tool writes it: straight alpha, 16 bits (Qt's writer
    // here). Reading it must give back the stored RGB, not RGB multiplied by the depth in A.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image depth = bumpMap();
    const Image n = computeNormals(depth, 1.0, false);
    QImage img(depth.width, depth.height, QImage::Format_RGBA64);
    auto q16 = [](double v) { return quint16(std::lround(std::clamp(v, 0.0, 1.0) * 65535.0)); };
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x)
            img.setPixelColor(x, y,
                              QColor(QRgba64::fromRgba64(q16(n.at(x, y, 0) * 0.5 + 0.5), q16(n.at(x, y, 1) * 0.5 + 0.5),
                                                         q16(n.at(x, y, 2) * 0.5 + 0.5), q16(depth.at(x, y)))));
    const QString path = dir.filePath("straight.png");
    QVERIFY(img.save(path, "PNG"));
    const ReliefTexture rt = loadReliefTexture(path.toStdString());
    int wrong = 0;
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
            double err = std::fabs(rt.depth.at(x, y) - depth.at(x, y));
            for (int c = 0; c < 3; ++c) err = std::max(err, double(std::fabs(rt.normals.at(x, y, c) - n.at(x, y, c))));
            if (err > 1e-4) ++wrong;
        }
    QVERIFY2(wrong == 0, qPrintable(QStringLiteral("%1 of %2 texels differ from the stored normal / depth")
                                        .arg(wrong)
                                        .arg(depth.width * depth.height)));
}

void TestNormals::reliefPngWrittenWithStraightAlpha() {
    // The other direction: a packed PNG written here must hold the packed values as stored
    // (straight alpha), as other readers (Qt here, the group's tools) expect.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const Image depth = bumpMap();
    const Image packed = packRelief(computeNormals(depth, 1.0, false), depth, true);
    const std::string path = filePath(dir, "packed.png");
    writeImage(path, packed, {PixelFormat::UInt16, {}});
    QImage img(QString::fromStdString(path));
    QVERIFY(!img.isNull());
    img = img.convertToFormat(QImage::Format_RGBA64);
    int wrong = 0;
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
            const QRgba64 p = img.pixelColor(x, y).rgba64();
            const double got[4] = {p.red() / 65535.0, p.green() / 65535.0, p.blue() / 65535.0, p.alpha() / 65535.0};
            for (int c = 0; c < 4; ++c)
                if (std::fabs(got[c] - packed.at(x, y, c)) > 1e-4) {
                    ++wrong;
                    break;
                }
        }
    QVERIFY2(wrong == 0, qPrintable(QStringLiteral("%1 of %2 texels were not stored as given")
                                        .arg(wrong)
                                        .arg(depth.width * depth.height)));
}

void TestNormals::reliefTextureNeedsFourChannels() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string path = filePath(dir, "rgb-only.exr");
    writeImage(path, Image(4, 4, 3, 0.5f), {PixelFormat::Float, {}});
    const auto e = errorFrom([&] { loadReliefTexture(path); });
    QVERIFY2(e && e->find(path) != std::string::npos && e->find("4 channels") != std::string::npos,
             e ? e->c_str() : "no error");
}

QTEST_GUILESS_MAIN(TestNormals)
#include "tst_normals.moc"
