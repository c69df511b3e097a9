#pragma once
// Albedo from a flash / no-flash pair and a flash calibration image (ALGORITHMS.md §2):
// albedo = (If - Id) / Ic per pixel and channel, clamped to [0,1]. Inputs are linear.
#include "core/image/Image.hpp"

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

}  // namespace relievo
