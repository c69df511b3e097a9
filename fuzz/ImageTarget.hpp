#pragma once
// One input file through every image loader: readImage, loadDepthMap, loadColorMap, loadProbe.
// The file's extension picks OpenImageIO's first reader (it tries the others when that one
// refuses the content), so each extension is a target of its own.
#include "FuzzInput.hpp"

#include "core/image/ColorMap.hpp"
#include "core/image/DepthMap.hpp"
#include "core/lighting/Probe.hpp"

#include <cmath>

namespace relievo::fuzz {

inline bool finite(const Image& image) {
    return std::all_of(image.pixels.begin(), image.pixels.end(), [](float v) { return std::isfinite(v); });
}
inline bool shaped(const Image& image, int width, int height, int channels) {
    return image.width == width && image.height == height && image.channels == channels &&
           image.pixels.size() == std::size_t(width) * std::size_t(height) * std::size_t(channels);
}

inline void fuzzImageFile(const std::string& path, std::size_t inputSize) {
    ImageInfo info;
    try {
        info = probeImage(path, limits());
    } catch (const Error&) {
        return;  // the readers open the file the same way and refuse it before allocating anything
    }
    if (std::size_t(info.width) * std::size_t(info.height) * std::size_t(std::max(info.channels, 4)) > maxValues) return;

    try {
        ImageInfo read;
        const Image image = readImage(path, &read, limits());
        fuzzContract(shaped(image, read.width, read.height, read.channels));
    } catch (const Error&) {
    }
    try {
        DepthOptions options;
        options.limits = limits();
        // The input's length picks the options, so the corpus reaches every combination.
        options.invert = (inputSize & 1) != 0;
        options.normalise = (inputSize & 2) != 0;
        const DepthMap depth = loadDepthMap(path, options);
        fuzzContract(shaped(depth.depth, depth.info.width, depth.info.height, 1));
        fuzzContract(std::all_of(depth.depth.pixels.begin(), depth.depth.pixels.end(),
                                 [](float v) { return v >= 0.0f && v <= 1.0f; }));
    } catch (const Error&) {
    }
    try {
        const ColorMap color = loadColorMap(path, limits());
        fuzzContract(shaped(color.rgba, color.info.width, color.info.height, 4));
    } catch (const Error&) {
    }
    try {
        const Probe probe = loadProbe(path, limits());
        fuzzContract(probe.radiance.channels == 3 && probe.radiance.width == 2 * probe.radiance.height);
        fuzzContract(finite(probe.radiance));
        fuzzContract(std::all_of(probe.radiance.pixels.begin(), probe.radiance.pixels.end(),
                                 [](float v) { return v >= 0.0f; }));
    } catch (const Error&) {
    }
}

}  // namespace relievo::fuzz
