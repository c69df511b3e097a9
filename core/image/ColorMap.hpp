#pragma once
// Colour (albedo) maps: sRGB for integer files, linear for float files. Pixels the
// photogrammetry pipeline saw in no photograph are pure yellow (255,255,0): they become
// "no data" (alpha 0) and are never used as albedo.
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <string>

namespace relievo {

struct ColorMap {
    Image rgba;  // linear RGB, A = 1 where there is data, 0 where there is none
    ImageInfo info;
    std::size_t noDataPixels = 0;
};

ColorMap loadColorMap(const std::string& path, const ImageLimits& limits = {});
ColorMap colorFromImage(const Image& image, bool srgbEncoded, const std::string& name);

float srgbToLinear(float c);
float linearToSrgb(float c);

}  // namespace relievo
