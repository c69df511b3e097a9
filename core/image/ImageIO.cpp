#include "core/image/ImageIO.hpp"

#include "core/Error.hpp"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <new>
#include <system_error>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& path) { return "'" + path + "'"; }

// OIIO keeps per-thread error text; fetch it so it does not leak into the next call.
std::string oiioError(const OIIO::ImageInput* in) {
    std::string msg = in ? in->geterror() : OIIO::geterror();
    if (msg.empty() && in) msg = OIIO::geterror();
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    auto nl = msg.find('\n');
    if (nl != std::string::npos) msg = msg.substr(0, nl);
    return msg.empty() ? std::string("unknown reading error") : msg;
}

void checkReadable(const std::string& path) {
    std::error_code ec;
    auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw Error(quoted(path) + ": file not found");
    if (fs::is_directory(status)) throw Error(quoted(path) + ": is a folder, not an image file");
    // Pipes and devices would block or never end: only regular files are images.
    if (!fs::is_regular_file(status)) throw Error(quoted(path) + ": is not a regular file");
    auto size = fs::file_size(path, ec);
    if (!ec && size == 0) throw Error(quoted(path) + ": file is empty");
}

ImageInfo infoFromSpec(const std::string& path, const OIIO::ImageSpec& spec, const char* format) {
    ImageInfo info;
    info.path = path;
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.bitsPerChannel = int(spec.format.size() * 8);
    if (int bps = spec.get_int_attribute("oiio:BitsPerSample", 0); bps > 0) info.bitsPerChannel = bps;
    info.isFloat = spec.format.is_floating_point();
    info.formatName = format ? format : "";
    info.channelNames = spec.channelnames;
    for (const auto& p : spec.extra_attribs)
        if (p.type() == OIIO::TypeString) info.attributes[p.name().string()] = p.get_string();
    return info;
}

void checkSize(const ImageInfo& info, const ImageLimits& limits) {
    if (info.width <= 0 || info.height <= 0 || info.channels <= 0)
        throw Error(quoted(info.path) + ": image has zero size (" + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + ", " + std::to_string(info.channels) + " channels)");
    if (info.width > limits.maxDimension || info.height > limits.maxDimension)
        throw Error(quoted(info.path) + ": image is " + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + ", over the size limit of " +
                    std::to_string(limits.maxDimension) + " pixels per side");
}

// Our images are data (depth in alpha, normals in RGB): never premultiply by alpha on reading,
// never divide by it on writing, as OpenImageIO does for PNG and TIFF by default.
const OIIO::ImageSpec& dataConfig() {
    static const OIIO::ImageSpec config = [] {
        OIIO::ImageSpec c;
        c.attribute("oiio:UnassociatedAlpha", 1);
        return c;
    }();
    return config;
}

OIIO::TypeDesc oiioType(PixelFormat f) {
    switch (f) {
    case PixelFormat::UInt8: return OIIO::TypeDesc::UINT8;
    case PixelFormat::UInt16: return OIIO::TypeDesc::UINT16;
    case PixelFormat::Half: return OIIO::TypeDesc::HALF;
    case PixelFormat::Float: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::FLOAT;
}

}  // namespace

std::string fileExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

ImageInfo probeImage(const std::string& path, const ImageLimits& limits) {
    checkReadable(path);
    auto in = OIIO::ImageInput::open(path, &dataConfig());
    if (!in) throw Error(quoted(path) + ": not a readable image (" + oiioError(nullptr) + ")");
    ImageInfo info = infoFromSpec(path, in->spec(), in->format_name());
    in->close();
    checkSize(info, limits);
    return info;
}

Image readImage(const std::string& path, ImageInfo* infoOut, const ImageLimits& limits) {
    checkReadable(path);
    auto in = OIIO::ImageInput::open(path, &dataConfig());
    if (!in) throw Error(quoted(path) + ": not a readable image (" + oiioError(nullptr) + ")");
    ImageInfo info = infoFromSpec(path, in->spec(), in->format_name());
    checkSize(info, limits);  // before any pixel memory exists
    Image image;
    try {
        image = Image(info.width, info.height, info.channels);
    } catch (const std::bad_alloc&) {
        throw Error(quoted(path) + ": not enough memory for a " + std::to_string(info.width) + "x" +
                    std::to_string(info.height) + " image with " + std::to_string(info.channels) + " channels");
    }
    bool ok = in->read_image(0, 0, 0, info.channels, OIIO::TypeDesc::FLOAT, image.pixels.data());
    std::string err = ok ? std::string() : oiioError(in.get());
    in->close();
    if (!ok) throw Error(quoted(path) + ": damaged or truncated image data (" + err + ")");
    if (infoOut) *infoOut = info;
    return image;
}

void checkOutputPath(const std::string& path) {
    if (path.empty()) throw Error("output path is empty");
    fs::path p(path);
    fs::path dir = p.parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(quoted(path) + ": cannot write, folder " + quoted(dir.string()) + " does not exist");
    if (fs::is_directory(p, ec)) throw Error(quoted(path) + ": cannot write, it is a folder");
}

void writeImage(const std::string& path, const Image& image, const WriteOptions& options) {
    checkOutputPath(path);
    if (image.empty()) throw Error(quoted(path) + ": nothing to write (empty image)");
    static std::atomic<int> counter{0};
    fs::path p(path);
    // Appending piece by piece avoids a GCC 12 false -Wrestrict on `"." + string`.
    std::string tmpName(1, '.');
    tmpName.append(p.stem().string()).append(".tmp-").append(std::to_string(::getpid()));
    tmpName.append("-").append(std::to_string(counter++)).append(p.extension().string());
    fs::path tmp = p.parent_path() / tmpName;
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw Error(quoted(path) + ": no image writer for this file type (" + OIIO::geterror() + ")");
    OIIO::ImageSpec spec(image.width, image.height, image.channels, oiioType(options.format));
    if (!options.channelNames.empty()) spec.channelnames = options.channelNames;
    spec.attribute("oiio:UnassociatedAlpha", 1);
    for (const auto& [key, value] : options.attributes) spec.attribute(key, value);
    if (fileExtension(path) == ".exr") spec.attribute("compression", "zip");
    bool ok = out->open(tmp.string(), spec) &&
              out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) && out->close();
    if (!ok) {
        std::string err = out->geterror();
        std::error_code ec;
        fs::remove(tmp, ec);
        throw Error(quoted(path) + ": writing failed (" + err + ")");
    }
    std::error_code ec;
    fs::rename(tmp, p, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(quoted(path) + ": could not move the finished file into place (" + ec.message() + ")");
    }
}

}  // namespace relievo
