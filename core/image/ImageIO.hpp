#pragma once
// Reading and writing images through OpenImageIO. Integer formats are normalised by their bit
// depth (8-bit / 255, 16-bit / 65535); float formats are returned as stored.
#include "core/image/Image.hpp"

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace relievo {

struct ImageLimits {
    // Images whose header declares more than this many pixels along either side are refused
    // before any pixel memory is allocated.
    int maxDimension = 16384;
};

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

// Reads the header only; throws Error naming the file when it is missing, not an image,
// or declares a size over the limit or zero.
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

// Writes atomically: a temporary file in the same folder, then a rename. Values are written
// as given (integer formats clamp to [0,1] and quantise). Throws Error naming the file.
void writeImage(const std::string& path, const Image& image, const WriteOptions& options = {});

// Throws Error when the folder an output path would go into does not exist.
void checkOutputPath(const std::string& path);

// Lower-case extension with the dot, e.g. ".png".
std::string fileExtension(const std::string& path);

}  // namespace relievo
