#include "core/image/ColorMap.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

float srgbToLinear(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

ColorMap colorFromImage(const Image& img, bool srgbEncoded, const std::string& name) {
    if (img.width <= 0 || img.height <= 0) throw Error("'" + name + "': image has zero size");
    ColorMap cm;
    cm.rgba = Image(img.width, img.height, 4, 1.0f);
    std::size_t bad = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            float rgb[3];
            for (int c = 0; c < 3; ++c) rgb[c] = img.at(x, y, img.channels >= 3 ? c : 0);
            for (float& v : rgb)
                if (!std::isfinite(v)) v = 0.0f, ++bad;
            bool noData = srgbEncoded && rgb[0] == 1.0f && rgb[1] == 1.0f && rgb[2] == 0.0f;
            for (int c = 0; c < 3; ++c)
                cm.rgba.at(x, y, c) = srgbEncoded ? srgbToLinear(rgb[c]) : std::max(rgb[c], 0.0f);
            if (noData) {
                cm.rgba.at(x, y, 3) = 0.0f;
                ++cm.noDataPixels;
            }
        }
    if (bad) throw Error("'" + name + "': " + std::to_string(bad) + " colour values are NaN or infinite");
    return cm;
}

ColorMap loadColorMap(const std::string& path, const ImageLimits& limits) {
    ImageInfo info;
    Image img = readImage(path, &info, limits);
    ColorMap cm = colorFromImage(img, !info.isFloat, path);
    cm.info = info;
    return cm;
}

}  // namespace relievo
