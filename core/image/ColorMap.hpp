#pragma once
// Colour (albedo) maps: sRGB for integer files, linear for float files. Pixels the
// photogrammetry pipeline saw in no photograph are pure yellow (255,255,0): they become
// "no data" (alpha 0) and are never used as albedo.
//
// The GPU filters the colour map bilinearly, so a hole's RGB reaches the valid texels beside it.
// The loader therefore fills every hole's RGB with the colour of its nearest valid texel
// (dilation) and keeps alpha as the mask: a filtered sample near a hole mixes only valid colours,
// and the shader still sees where the holes are (alpha < 0.5).
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <string>

namespace relievo {

struct ColorMap {
    Image rgba;  // linear RGB, A = 1 where there is data, 0 where there is none (RGB dilated there)
    ImageInfo info;
    std::size_t noDataPixels = 0;
};

ColorMap loadColorMap(const std::string& path, const ImageLimits& limits = {});
ColorMap colorFromImage(const Image& image, bool srgbEncoded, const std::string& name);

// Fills the RGB of every hole texel (alpha < 0.5) of an RGBA image with the RGB of a valid
// texel (alpha >= 0.5) at the least Euclidean distance in texel units; alpha is left as it is.
// Exact (separable distance transform, Felzenszwalb & Huttenlocher 2012), deterministic, O(N),
// parallel. An image without valid texels is left unchanged.
void dilateIntoHoles(Image& rgba);

float srgbToLinear(float c);
float linearToSrgb(float c);

// The colour-space policy of colour images (colour maps, albedo, flash photographs):
// integer files (PNG, JPEG, TIFF 8/16-bit) hold sRGB-encoded values, float files (EXR, HDR,
// float TIFF) linear ones. An integer file that declares itself linear (oiio:ColorSpace
// "Linear", e.g. a PNG with gAMA 1.0) is taken as linear. Alpha (the last channel of a
// 2- or 4-channel image) is never encoded or decoded.
bool isSrgbEncoded(const ImageInfo& info);

// Reads a colour image and returns linear values under the policy above.
Image readColorImage(const std::string& path, ImageInfo* info = nullptr, const ImageLimits& limits = {});

// Writes linear colour values: UInt8 / UInt16 files get sRGB-encoded colour channels and say
// so (oiio:ColorSpace "sRGB"); Half / Float files get the linear values as they are
// (oiio:ColorSpace "Linear"). Atomic, like writeImage.
void writeColorImage(const std::string& path, const Image& linear, PixelFormat format);

}  // namespace relievo
