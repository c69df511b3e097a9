#pragma once
// Pixel differences between two screenshots (8-bit RGB), with an explicit tolerance: the
// studio suites compare views with each other and with relievo-cli's pictures this way.
#include <QImage>

#include <algorithm>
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

}  // namespace relievo::test
