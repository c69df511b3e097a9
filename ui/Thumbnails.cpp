#include "ui/Thumbnails.hpp"

#include <algorithm>
#include <cmath>

namespace relievo::ui {

namespace {
int stepFor(const Image& img, int size) { return std::max(1, std::max(img.width, img.height) / std::max(1, size)); }
}  // namespace

QImage depthThumbnail(const Image& depth, int size) {
    if (depth.empty()) return {};
    const int step = stepFor(depth, size);
    QImage img(depth.width / step, depth.height / step, QImage::Format_Grayscale8);
    for (int y = 0; y < img.height(); ++y) {
        uchar* row = img.scanLine(y);
        for (int x = 0; x < img.width(); ++x) row[x] = uchar(std::lround((1.0f - depth.at(x * step, y * step)) * 255.0f));
    }
    return img;
}

QImage colourThumbnail(const Image& rgba, int size) {
    if (rgba.empty()) return {};
    const int step = stepFor(rgba, size);
    QImage img(rgba.width / step, rgba.height / step, QImage::Format_RGB32);
    auto enc = [](float c) {
        c = std::clamp(c, 0.0f, 1.0f);
        c = c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
        return int(std::lround(c * 255.0f));
    };
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const int sx = x * step, sy = y * step;
            if (rgba.at(sx, sy, 3) < 0.5f) img.setPixel(x, y, qRgb(255, 0, 255));  // no data
            else img.setPixel(x, y, qRgb(enc(rgba.at(sx, sy, 0)), enc(rgba.at(sx, sy, 1)), enc(rgba.at(sx, sy, 2))));
        }
    return img;
}

QImage coneThumbnail(const Image& cone, int size) {
    if (cone.empty()) return {};
    const int step = stepFor(cone, size);
    QImage img(cone.width / step, cone.height / step, QImage::Format_Grayscale8);
    float peak = 1e-6f;
    for (float c : cone.pixels) peak = std::max(peak, c);
    for (int y = 0; y < img.height(); ++y) {
        uchar* row = img.scanLine(y);
        for (int x = 0; x < img.width(); ++x) row[x] = uchar(std::lround(std::sqrt(cone.at(x * step, y * step) / peak) * 255.0f));
    }
    return img;
}

QImage displayImage(const Image& rgb) {
    if (rgb.empty()) return {};
    QImage img(rgb.width, rgb.height, QImage::Format_RGB888);
    for (int y = 0; y < rgb.height; ++y) {
        uchar* row = img.scanLine(y);
        for (int x = 0; x < rgb.width; ++x)
            for (int c = 0; c < 3; ++c) row[x * 3 + c] = uchar(std::lround(std::clamp(rgb.at(x, y, c), 0.0f, 1.0f) * 255.0f));
    }
    return img;
}

}  // namespace relievo::ui
