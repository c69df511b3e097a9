#include "core/image/Albedo.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"
#include "core/image/ColorMap.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

namespace {
std::string sizeText(const Image& i) { return std::to_string(i.width) + "x" + std::to_string(i.height); }
}  // namespace

AlbedoResult albedoFromFlash(const Image& f, const Image& d, const Image& c, const std::string& fn,
                             const std::string& dn, const std::string& cn) {
    if (f.width != d.width || f.height != d.height)
        throw Error(quotedPath(dn) + " is " + sizeText(d) + " but '" + fn + "' is " + sizeText(f) +
                    ": flash and no-flash images must have the same size");
    if (f.width != c.width || f.height != c.height)
        throw Error(quotedPath(cn) + " is " + sizeText(c) + " but '" + fn + "' is " + sizeText(f) +
                    ": the calibration image must have the same size");
    if (f.channels != d.channels)
        throw Error(quotedPath(fn) + " and '" + dn + "' have different channel counts (" + std::to_string(f.channels) +
                    " and " + std::to_string(d.channels) + ")");
    if (c.channels != f.channels && c.channels != 1)
        throw Error(quotedPath(cn) + " has " + std::to_string(c.channels) + " channels; it needs " +
                    std::to_string(f.channels) + " or 1");
    AlbedoResult r;
    r.albedo = Image(f.width, f.height, f.channels);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            bool undefined = false;
            for (int ch = 0; ch < f.channels; ++ch) {
                double cal = c.at(x, y, c.channels == 1 ? 0 : ch);
                double num = double(f.at(x, y, ch)) - double(d.at(x, y, ch));
                double a = 0.0;
                if (cal > 0.0 && std::isfinite(cal) && std::isfinite(num)) a = std::clamp(num / cal, 0.0, 1.0);
                else undefined = true;
                r.albedo.at(x, y, ch) = float(a);
            }
            if (undefined) ++r.undefinedPixels;
        }
    return r;
}

void saveAlbedo(const std::string& path, const Image& albedo) {
    writeColorImage(path, albedo, fileExtension(path) == ".exr" ? PixelFormat::Float : PixelFormat::UInt16);
}

AlbedoResult computeAlbedoFiles(const std::string& flashPath, const std::string& noFlashPath,
                                const std::string& calibrationPath, const std::string& outputPath,
                                const ImageLimits& limits) {
    checkOutputPath(outputPath);
    const Image f = readColorImage(flashPath, nullptr, limits);
    const Image d = readColorImage(noFlashPath, nullptr, limits);
    const Image c = readColorImage(calibrationPath, nullptr, limits);
    AlbedoResult r = albedoFromFlash(f, d, c, flashPath, noFlashPath, calibrationPath);
    saveAlbedo(outputPath, r.albedo);
    return r;
}

}  // namespace relievo
