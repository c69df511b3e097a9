#include "core/image/ColorMap.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace relievo {

float srgbToLinear(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float linearToSrgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

void dilateIntoHoles(Image& img) {
    if (img.channels != 4 || img.empty()) return;
    const int W = img.width, H = img.height;
    const std::size_t N = std::size_t(W) * std::size_t(H);
    float* px = img.pixels.data();
    // The mask, one byte a texel: the passes below read it several times, the image only once.
    std::unique_ptr<std::uint8_t[]> mask(new std::uint8_t[N]);
    std::atomic<bool> anyHole{false}, anyValid{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, N, 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
        bool hole = false, ok = false;
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const bool v = px[i * 4 + 3] >= 0.5f;
            mask[i] = v;
            (v ? ok : hole) = true;
        }
        if (hole) anyHole = true;
        if (ok) anyValid = true;
    });
    if (!anyHole || !anyValid) return;
    auto valid = [&mask, W](int x, int y) { return mask[std::size_t(y) * W + x] != 0; };

    // Pass 1, along columns: the row of the nearest valid texel in the same column (-1: none).
    // Swept top-down and bottom-up over wide blocks of columns, so memory is read row by row.
    std::unique_ptr<std::int32_t[]> nearRowStore(new std::int32_t[N]);  // every entry is written below
    std::int32_t* nearRow = nearRowStore.get();
    constexpr int kBlock = 1024;
    tbb::parallel_for(tbb::blocked_range<int>(0, (W + kBlock - 1) / kBlock), [&](const tbb::blocked_range<int>& blocks) {
        for (int b = blocks.begin(); b != blocks.end(); ++b) {
            const int x0 = b * kBlock, x1 = std::min(W, x0 + kBlock);
            std::vector<std::int32_t> lastStore(kBlock, -1);
            std::int32_t* last = lastStore.data();
            for (int y = 0; y < H; ++y)
                for (int x = x0; x < x1; ++x) {
                    if (valid(x, y)) last[x - x0] = y;
                    nearRow[std::size_t(y) * W + x] = last[x - x0];
                }
            std::fill(last, last + kBlock, -1);  // now the nearest valid row below
            for (int y = H - 1; y >= 0; --y)
                for (int x = x0; x < x1; ++x) {
                    if (valid(x, y)) last[x - x0] = y;
                    std::int32_t& up = nearRow[std::size_t(y) * W + x];
                    const std::int32_t down = last[x - x0];
                    // Ties keep the texel above: any nearest one will do, but always the same.
                    if (down >= 0 && (up < 0 || down - y < y - up)) up = down;
                }
        }
    });

    // Pass 2, along rows: the lower envelope of the parabolas (x - q)^2 + g(q)^2 over the columns
    // q that have a valid texel gives, for every x, the nearest valid texel in the whole image.
    tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), [&](const tbb::blocked_range<int>& rows) {
        std::vector<int> v(static_cast<std::size_t>(W));
        std::vector<double> z(static_cast<std::size_t>(W) + 1), f(static_cast<std::size_t>(W));
        const double inf = std::numeric_limits<double>::infinity();
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const std::int32_t* nr = nearRow + std::size_t(y) * W;
            bool rowHasHole = false;
            for (int x = 0; x < W && !rowHasHole; ++x) rowHasHole = !valid(x, y);
            if (!rowHasHole) continue;
            int k = -1;
            for (int q = 0; q < W; ++q) {
                if (nr[q] < 0) continue;
                const double g = double(y - nr[q]);
                f[q] = g * g + double(q) * double(q);
                if (k < 0) {
                    k = 0, v[0] = q, z[0] = -inf, z[1] = inf;
                    continue;
                }
                double s = (f[q] - f[v[k]]) / (2.0 * double(q - v[k]));
                while (s <= z[k]) {  // z[0] = -inf ends the loop with k >= 0
                    --k;
                    s = (f[q] - f[v[k]]) / (2.0 * double(q - v[k]));
                }
                ++k;
                v[k] = q, z[k] = s, z[k + 1] = inf;
            }
            if (k < 0) continue;  // cannot happen: some column has a valid texel
            int j = 0;
            for (int x = 0; x < W; ++x) {
                while (z[j + 1] < double(x)) ++j;
                if (valid(x, y)) continue;
                const int sx = v[j], sy = nr[sx];
                const float* src = px + (std::size_t(sy) * W + sx) * 4;
                float* dst = px + (std::size_t(y) * W + x) * 4;
                dst[0] = src[0], dst[1] = src[1], dst[2] = src[2];
            }
        }
    });
}

namespace {

// srgbToLinear through tables for the values 8- and 16-bit files decode to (k/255, k/65535),
// the same floats the function would return: pow is most of a large map's loading time.
class SrgbTable {
public:
    SrgbTable() : t8_(256), t16_(65536) {
        for (int i = 0; i < 256; ++i) t8_[i] = srgbToLinear(float(i) / 255.0f);
        for (int i = 0; i < 65536; ++i) t16_[i] = srgbToLinear(float(i) / 65535.0f);
    }
    float operator()(float v) const {
        if (!(v >= 0.0f && v <= 1.0f)) return srgbToLinear(v);
        const int i8 = int(std::lround(v * 255.0f));
        if (float(i8) / 255.0f == v) return t8_[i8];
        const int i16 = int(std::lround(v * 65535.0f));
        if (float(i16) / 65535.0f == v) return t16_[i16];
        return srgbToLinear(v);
    }

private:
    std::vector<float> t8_, t16_;
};

const SrgbTable& srgbTable() {
    static const SrgbTable table;
    return table;
}

// `yellowMarksHoles`: the pipeline's marker is an integer colour, (255,255,0) exactly.
ColorMap convertColor(const Image& img, bool srgbEncoded, bool yellowMarksHoles, const std::string& name) {
    if (img.width <= 0 || img.height <= 0) throw Error(quotedPath(name) + ": image has zero size");
    ColorMap cm;
    cm.rgba = Image(img.width, img.height, 4, 1.0f);
    std::atomic<std::size_t> bad{0}, noData{0};
    const SrgbTable& decode = srgbTable();
    tbb::parallel_for(tbb::blocked_range<int>(0, img.height, 16), [&](const tbb::blocked_range<int>& rows) {
        std::size_t rowBad = 0, rowNoData = 0;
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < img.width; ++x) {
                float rgb[3];
                for (int c = 0; c < 3; ++c) rgb[c] = img.at(x, y, img.channels >= 3 ? c : 0);
                for (float& v : rgb)
                    if (!std::isfinite(v)) v = 0.0f, ++rowBad;
                const bool hole = yellowMarksHoles && rgb[0] == 1.0f && rgb[1] == 1.0f && rgb[2] == 0.0f;
                for (int c = 0; c < 3; ++c)
                    cm.rgba.at(x, y, c) = srgbEncoded ? decode(rgb[c]) : std::max(rgb[c], 0.0f);
                if (hole) {
                    cm.rgba.at(x, y, 3) = 0.0f;
                    ++rowNoData;
                }
            }
        bad += rowBad;
        noData += rowNoData;
    });
    if (bad) throw Error(quotedPath(name) + ": " + std::to_string(bad.load()) + " colour values are NaN or infinite");
    cm.noDataPixels = noData;
    if (cm.noDataPixels) dilateIntoHoles(cm.rgba);
    return cm;
}

bool isAlphaChannel(int c, int channels) { return (channels == 2 || channels == 4) && c == channels - 1; }

}  // namespace

ColorMap colorFromImage(const Image& img, bool srgbEncoded, const std::string& name) {
    return convertColor(img, srgbEncoded, srgbEncoded, name);
}

bool isSrgbEncoded(const ImageInfo& info) {
    if (info.isFloat) return false;
    auto it = info.attributes.find("oiio:ColorSpace");
    if (it == info.attributes.end()) return true;
    std::string cs = it->second;
    std::transform(cs.begin(), cs.end(), cs.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return cs != "linear";
}

ColorMap loadColorMap(const std::string& path, const ImageLimits& limits) {
    ImageInfo info;
    Image img = readImage(path, &info, limits);
    ColorMap cm = convertColor(img, isSrgbEncoded(info), !info.isFloat, path);
    cm.info = info;
    return cm;
}

Image readColorImage(const std::string& path, ImageInfo* infoOut, const ImageLimits& limits) {
    ImageInfo info;
    Image img = readImage(path, &info, limits);
    if (isSrgbEncoded(info)) {
        const int n = img.channels;
        const SrgbTable& decode = srgbTable();
        for (std::size_t i = 0; i < img.pixels.size(); ++i)
            if (!isAlphaChannel(int(i % std::size_t(n)), n)) img.pixels[i] = decode(img.pixels[i]);
    }
    if (infoOut) *infoOut = info;
    return img;
}

void writeColorImage(const std::string& path, const Image& linear, PixelFormat format) {
    const bool integer = format == PixelFormat::UInt8 || format == PixelFormat::UInt16;
    WriteOptions options(format, {}, {{"oiio:ColorSpace", integer ? "sRGB" : "Linear"}});
    if (!integer) {
        writeImage(path, linear, options);
        return;
    }
    Image encoded = linear;
    const int n = encoded.channels;
    for (std::size_t i = 0; i < encoded.pixels.size(); ++i)
        if (!isAlphaChannel(int(i % std::size_t(n)), n)) encoded.pixels[i] = linearToSrgb(encoded.pixels[i]);
    writeImage(path, encoded, options);
}

}  // namespace relievo
