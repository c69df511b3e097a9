#pragma once
// Albedo from a flash / no-flash pair and a flash calibration image (ALGORITHMS.md §2):
// albedo = (If - Id) / Ic per pixel and channel, clamped to [0,1]. Inputs are linear.
//
// Files follow the colour-image policy of ColorMap.hpp: integer inputs (8/16-bit PNG, JPEG,
// TIFF) are sRGB-decoded to linear, float inputs (EXR, HDR, float TIFF) are linear already; an
// .exr output holds linear floats, any other output 16-bit sRGB-encoded values, so that the
// albedo loaded back as a colour map (loadColorMap) is the albedo computed.
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <string>

namespace relievo {

struct AlbedoResult {
    Image albedo;
    std::size_t undefinedPixels = 0;  // calibration <= 0: albedo set to 0
};

// Names are used in messages. Throws Error when sizes or channel counts differ.
AlbedoResult albedoFromFlash(const Image& flash, const Image& noFlash, const Image& calibration,
                             const std::string& flashName = "flash", const std::string& noFlashName = "no-flash",
                             const std::string& calibrationName = "calibration");

// Writes an albedo (linear values): .exr as 32-bit float linear, anything else (.png, .tif) as
// 16-bit sRGB-encoded. Atomic; throws Error naming the file.
void saveAlbedo(const std::string& path, const Image& albedo);

// The whole file-to-file step: checks the output folder first, reads the three images through
// readColorImage (linear), computes albedoFromFlash and writes it with saveAlbedo. The result
// is returned for its undefinedPixels count (the caller warns).
AlbedoResult computeAlbedoFiles(const std::string& flashPath, const std::string& noFlashPath,
                                const std::string& calibrationPath, const std::string& outputPath,
                                const ImageLimits& limits = {});

}  // namespace relievo
