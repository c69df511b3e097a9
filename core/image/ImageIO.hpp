#pragma once
// Reading and writing images through OpenImageIO. Integer formats are normalised by their bit
// depth (8-bit / 255, 16-bit / 65535); float formats are returned as stored.
#include "core/image/Image.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace relievo {

// The pixel budget (docs/LIMITS.md): by default 8192 x 8192 pixels of up to 4 channels, 1 GiB
// of decoded floats, so that a relief, its normals, cone map and colour map, and the renderer's
// copies fit in well under 24 GiB. Counted as pixels and as pixel values (pixels x channels,
// at most 4 per pixel within the budget), both from the header, before any pixel is decoded.
inline constexpr std::uint64_t defaultMaxImagePixels = std::uint64_t(8192) * 8192;
inline constexpr int budgetChannelsPerPixel = 4;
// The largest budget a caller may set: the side limit squared.
inline constexpr std::uint64_t largestMaxImagePixels = std::uint64_t(16384) * 16384;

// The process-wide pixel budget used where ImageLimits::maxPixels is 0 (every loader by
// default), and how a person raises it (e.g. "--max-pixels", appended to refusals).
void setPixelBudget(std::uint64_t maxPixels, std::string howToRaise = {});
std::uint64_t pixelBudget();

struct ImageLimits {
    // Images whose header declares more than this many pixels along either side are refused
    // before any pixel memory is allocated.
    int maxDimension = 16384;
    // Pixels (and pixels x channels / 4) over this are refused from the header; 0 = pixelBudget().
    std::uint64_t maxPixels = 0;
};

// The largest image file accepted under `limits`: twice the budget's values as 32-bit floats
// (no image format stores more than that uncompressed), plus 64 MiB of headers and metadata.
std::uint64_t maxImageFileBytes(const ImageLimits& limits = {});

struct ImageInfo {
    std::string path;
    int width = 0;
    int height = 0;
    int channels = 0;
    int bitsPerChannel = 0;  // 8, 16, 32 ...
    bool isFloat = false;
    std::string formatName;  // "png", "openexr", ...
    std::vector<std::string> channelNames;
    std::map<std::string, std::string> attributes;  // string metadata (e.g. "relievo:cone_kind")
};

// Reads the header only; throws Error naming the file when it is missing, not a regular file
// (checkInputFile), not an image, or declares a size over the limits or zero.
ImageInfo probeImage(const std::string& path, const ImageLimits& limits = {});

// Reads all channels as float. Throws Error on missing, unreadable, truncated or oversized files.
Image readImage(const std::string& path, ImageInfo* info = nullptr, const ImageLimits& limits = {});

enum class PixelFormat { UInt8, UInt16, Half, Float };

struct WriteOptions {
    using Attributes = std::vector<std::pair<std::string, std::string>>;
    PixelFormat format = PixelFormat::Float;
    std::vector<std::string> channelNames;  // optional (EXR), e.g. "hit.u"
    Attributes attributes;                  // string metadata
    WriteOptions() = default;
    WriteOptions(PixelFormat f, std::vector<std::string> names = {}, Attributes attrs = {})
        : format(f), channelNames(std::move(names)), attributes(std::move(attrs)) {}
};

// Writes atomically: a short temporary name in the same folder (temporaryPathFor), then a rename. Values are written
// as given (integer formats clamp to [0,1] and quantise). Throws Error naming the file.
void writeImage(const std::string& path, const Image& image, const WriteOptions& options = {});

// Throws Error when the folder an output path would go into does not exist.
void checkOutputPath(const std::string& path);

// Lower-case extension with the dot, e.g. ".png".
std::string fileExtension(const std::string& path);

}  // namespace relievo
