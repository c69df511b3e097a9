#pragma once
// Pixel differences between two screenshots (8-bit RGB), with an explicit tolerance: the
// studio suites compare views with each other and with relievo-cli's pictures this way; and the
// same over the model's pixels alone (those that are not the background of the corner pixel).
#include <QImage>

#include <algorithm>
#include <array>
#include <cstdlib>

namespace relievo::test {

struct ImageDifference {
    double share = 0.0;  // of pixels differing by more than the tolerance in any channel
    int worst = 0;       // largest channel difference (0..255)
};

// Images of different sizes differ everywhere.
inline ImageDifference imageDifference(const QImage& a, const QImage& b, int tolerance) {
    if (a.size() != b.size()) return {1.0, 255};
    ImageDifference d;
    const QImage x = a.convertToFormat(QImage::Format_RGB32), y = b.convertToFormat(QImage::Format_RGB32);
    qint64 n = 0;
    for (int j = 0; j < x.height(); ++j) {
        auto* p = reinterpret_cast<const QRgb*>(x.constScanLine(j));
        auto* q = reinterpret_cast<const QRgb*>(y.constScanLine(j));
        for (int i = 0; i < x.width(); ++i) {
            const int m = std::max({std::abs(qRed(p[i]) - qRed(q[i])), std::abs(qGreen(p[i]) - qGreen(q[i])),
                                    std::abs(qBlue(p[i]) - qBlue(q[i]))});
            d.worst = std::max(d.worst, m);
            if (m > tolerance) ++n;
        }
    }
    d.share = double(n) / (double(x.width()) * x.height());
    return d;
}

// The share of the model's pixels (those of `a` that are not its background, the corner pixel)
// where `a` and `b` differ by more than `tolerance`.
inline double differingOverModel(const QImage& a, const QImage& b, int tolerance = 2) {
    const QImage x = a.convertToFormat(QImage::Format_RGB32), y = b.convertToFormat(QImage::Format_RGB32);
    const QRgb bg = x.pixel(2, 2);
    qint64 model = 0, differ = 0;
    for (int j = 0; j < x.height(); ++j)
        for (int i = 0; i < x.width(); ++i) {
            const QRgb c = x.pixel(i, j);
            if (c == bg) continue;
            ++model;
            const QRgb d = y.pixel(i, j);
            if (std::abs(qRed(c) - qRed(d)) > tolerance || std::abs(qGreen(c) - qGreen(d)) > tolerance ||
                std::abs(qBlue(c) - qBlue(d)) > tolerance)
                ++differ;
        }
    return model ? double(differ) / double(model) : 0.0;
}

// Mean of each channel over pixels that are not the background.
inline std::array<double, 3> meanOverModel(const QImage& img) {
    const QImage x = img.convertToFormat(QImage::Format_RGB32);
    const QRgb bg = x.pixel(2, 2);
    std::array<double, 3> sum{0, 0, 0};
    qint64 n = 0;
    for (int j = 0; j < x.height(); ++j)
        for (int i = 0; i < x.width(); ++i) {
            const QRgb c = x.pixel(i, j);
            if (c == bg) continue;
            sum[0] += qRed(c), sum[1] += qGreen(c), sum[2] += qBlue(c);
            ++n;
        }
    for (double& s : sum) s /= std::max<qint64>(n, 1);
    return sum;
}

}  // namespace relievo::test
