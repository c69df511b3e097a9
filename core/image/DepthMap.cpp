#include "core/image/DepthMap.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <algorithm>
#include <cctype>
#include <string>
#include <cmath>
#include <limits>

namespace relievo {

namespace {

// The channel index, or kLuminance for the Rec. 709 luminance of R, G, B.
constexpr int kLuminance = -1;

bool isLuminance(const std::string& wanted) {
    std::string w = wanted;
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return w == "l" || w == "luminance";
}

int resolveChannel(const std::string& name, const Image& img, const std::string& wanted,
                   const std::vector<std::string>& channelNames) {
    if (!wanted.empty()) {
        // A channel of the file by its name first (a Lab image's "L" is that channel).
        for (int c = 0; c < int(channelNames.size()); ++c)
            if (channelNames[c] == wanted) return c;
        if (isLuminance(wanted)) {
            if (img.channels < 3)
                throw Error(quotedPath(name) + ": has " + std::to_string(img.channels) + (img.channels == 1 ? " channel" : " channels") +
                            "; luminance needs R, G and B");
            return kLuminance;
        }
        static const char* rgba[] = {"R", "G", "B", "A"};
        for (int c = 0; c < 4 && c < img.channels; ++c)
            if (wanted == rgba[c] || (wanted.size() == 1 && std::tolower(static_cast<unsigned char>(wanted[0])) == std::tolower(static_cast<unsigned char>(rgba[c][0]))))
                return c;
        if (wanted == "Y" || wanted == "y") return 0;
        bool digits = std::all_of(wanted.begin(), wanted.end(), [](unsigned char ch) { return std::isdigit(ch); });
        if (digits && wanted.size() < 4) {
            int c = std::stoi(wanted);
            if (c < img.channels) return c;
        }
        throw Error(quotedPath(name) + ": has no channel '" + wanted + "' (it has " + std::to_string(img.channels) +
                    " channels)");
    }
    if (img.channels == 1 || img.channels == 2) return 0;  // grey, or grey + alpha
    if (img.channels == 3 || img.channels == 4) {
        // RGB stored grey: accept only when the three colour channels agree.
        std::size_t differing = 0;
        int fx = -1, fy = -1;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                float r = img.at(x, y, 0), g = img.at(x, y, 1), b = img.at(x, y, 2);
                if (std::fabs(r - g) > 1e-6f || std::fabs(r - b) > 1e-6f) {
                    if (differing++ == 0) fx = x, fy = y;
                }
            }
        if (differing)
            throw Error(quotedPath(name) + ": is a colour image, not a depth map (its R, G, B channels differ at " +
                        std::to_string(differing) + " pixels, first at (" + std::to_string(fx) + ", " +
                        std::to_string(fy) + ")); choose one channel with --channel");
        return 0;
    }
    throw Error(quotedPath(name) + ": has " + std::to_string(img.channels) +
                " channels; a depth map has 1 (or grey + alpha, or RGB grey); choose one with --channel");
}

}  // namespace

DepthMap depthFromImage(const Image& img, const std::string& name, const DepthOptions& options,
                        const std::vector<std::string>& channelNames) {
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0)
        throw Error(quotedPath(name) + ": image has zero size");
    int ch = resolveChannel(name, img, options.channel, channelNames);
    DepthMap out;
    out.depth = Image(img.width, img.height, 1);
    std::size_t bad = 0;
    int bx = -1, by = -1;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            // Luminance: Rec. 709 weights on the stored values (heights, not colours: no decoding).
            const float v = ch == kLuminance ? 0.2126f * img.at(x, y, 0) + 0.7152f * img.at(x, y, 1) + 0.0722f * img.at(x, y, 2)
                                             : img.at(x, y, ch);
            if (!std::isfinite(v)) {
                if (bad++ == 0) bx = x, by = y;
                continue;
            }
            out.depth.at(x, y) = v;
            lo = std::min(lo, double(v));
            hi = std::max(hi, double(v));
        }
    if (bad)
        throw Error(quotedPath(name) + ": " + std::to_string(bad) + " depth values are NaN or infinite, first at pixel (" +
                    std::to_string(bx) + ", " + std::to_string(by) + ")");
    out.rawMin = lo;
    out.rawMax = hi;
    if (options.normalise) {
        double range = hi - lo;
        if (range <= 0.0) out.warnings.push_back(quotedPath(name) + ": depth is constant; normalised to 0 (flat)");
        for (float& v : out.depth.pixels) v = range > 0.0 ? float((v - lo) / range) : 0.0f;
    } else if (lo < 0.0 || hi > 1.0) {
        std::size_t clamped = 0;
        for (float& v : out.depth.pixels)
            if (v < 0.0f || v > 1.0f) {
                v = std::clamp(v, 0.0f, 1.0f);
                ++clamped;
            }
        out.warnings.push_back(quotedPath(name) + ": " + std::to_string(clamped) + " depth values outside [0,1] (range " +
                               std::to_string(lo) + " .. " + std::to_string(hi) +
                               ") were clamped; use normalise to rescale instead");
    }
    if (options.invert)
        for (float& v : out.depth.pixels) v = 1.0f - v;
    return out;
}

DepthMap loadDepthMap(const std::string& path, const DepthOptions& options) {
    ImageInfo info;
    Image img = readImage(path, &info, options.limits);
    DepthMap out = depthFromImage(img, path, options, info.channelNames);
    out.info = info;
    return out;
}

}  // namespace relievo
