#include "core/image/ImageIO.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"
#include "core/image/ExrCheck.hpp"
#include "core/image/PngCheck.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <new>
#include <system_error>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& path) { return quotedPath(path); }

struct Budget {
    std::mutex mutex;
    std::uint64_t maxPixels = defaultMaxImagePixels;
    std::string howToRaise;
};
Budget& budget() {
    static Budget b;
    return b;
}

std::uint64_t effectiveMaxPixels(const ImageLimits& limits) { return limits.maxPixels ? limits.maxPixels : pixelBudget(); }

// OIIO keeps per-thread error text; fetch it so it does not leak into the next call.
std::string oiioError(const OIIO::ImageInput* in) {
    std::string msg = in ? in->geterror() : OIIO::geterror();
    if (msg.empty() && in) msg = OIIO::geterror();
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    auto nl = msg.find('\n');
    if (nl != std::string::npos) msg = msg.substr(0, nl);
    return msg.empty() ? std::string("unknown reading error") : msg;
}

std::uint64_t fileBytes(const std::string& path) {
    std::error_code ec;
    const auto n = fs::file_size(path, ec);
    return ec ? 0 : std::uint64_t(n);
}

void checkSize(const ImageInfo& info, const ImageLimits& limits);
std::string dims(const ImageInfo& info);

// OpenEXR allocates its buffers while opening, from the header's sizes: those sizes are held to
// the limits first (core/image/ExrCheck.hpp). Tiles may be larger than a small image, up to
// 1024 pixels a side, but never larger than both that and the image.
void checkExrHeaders(const std::string& path, const ImageLimits& limits) {
    constexpr std::int64_t kLargestSmallTile = 1024;
    for (const ExrPartHeader& part : readExrHeaders(path)) {
        if (part.deep) throw Error(quoted(path) + ": deep (several samples a pixel) OpenEXR images are not supported");
        ImageInfo info;
        info.path = path;
        info.width = int(std::min<std::int64_t>(part.width, 0x7fffffff));
        info.height = int(std::min<std::int64_t>(part.height, 0x7fffffff));
        info.channels = part.channels;
        checkSize(info, limits);
        if (part.tiled && (part.tileWidth > std::max(part.width, kLargestSmallTile) ||
                           part.tileHeight > std::max(part.height, kLargestSmallTile)))
            throw Error(quoted(path) + ": damaged OpenEXR header (tiles of " + std::to_string(part.tileWidth) + "x" +
                        std::to_string(part.tileHeight) + " pixels in a " + dims(info) + " image)");
    }
}

// The gate, then (for PNG) the chunk layout, so that damage is reported here and not by libpng
// on stderr (core/image/PngCheck.hpp), and (for OpenEXR) the header's declared sizes.
// `wholeFile`: every PNG chunk, for a read of the pixels.
void checkReadable(const std::string& path, const ImageLimits& limits, bool wholeFile) {
    checkInputFile(path, maxImageFileBytes(limits), "image");
    if (hasPngSignature(path)) checkPngStructure(path, wholeFile);
    else if (hasExrMagic(path)) checkExrHeaders(path, limits);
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

std::string dims(const ImageInfo& info) { return std::to_string(info.width) + "x" + std::to_string(info.height); }

void checkSize(const ImageInfo& info, const ImageLimits& limits) {
    if (info.width <= 0 || info.height <= 0 || info.channels <= 0)
        throw Error(quoted(info.path) + ": image has zero size (" + dims(info) + ", " + std::to_string(info.channels) + " channels)");
    if (info.width > limits.maxDimension || info.height > limits.maxDimension)
        throw Error(quoted(info.path) + ": image is " + dims(info) + ", over the size limit of " +
                    std::to_string(limits.maxDimension) + " pixels per side");
    const std::uint64_t pixels = std::uint64_t(info.width) * std::uint64_t(info.height);
    const std::uint64_t values = pixels * std::uint64_t(info.channels);
    const std::uint64_t maxPixels = effectiveMaxPixels(limits);
    if (pixels > maxPixels || values > maxPixels * budgetChannelsPerPixel) {
        std::string hint;
        if (!limits.maxPixels) {
            std::lock_guard<std::mutex> lock(budget().mutex);
            hint = budget().howToRaise;
        }
        throw Error(quoted(info.path) + ": image is " + dims(info) + " with " + std::to_string(info.channels) + " channel" +
                    (info.channels == 1 ? "" : "s") + " (" + std::to_string(pixels) + " pixels, " +
                    byteSizeText(values * sizeof(float)) + " as floats), over the pixel budget of " + std::to_string(maxPixels) +
                    " pixels of up to " + std::to_string(budgetChannelsPerPixel) + " channels (" +
                    byteSizeText(maxPixels * budgetChannelsPerPixel * sizeof(float)) + ")" + (hint.empty() ? "" : "; " + hint));
    }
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

// The writers' own file: OpenImageIO's PNG writer ignores short writes (a full disk, a file size
// limit) and reports success with half a file. Through this proxy every short write is seen,
// and the file is flushed, synced and closed here, where each step's failure is checked.
class CheckedFile final : public OIIO::Filesystem::IOFile {
public:
    explicit CheckedFile(FILE* f) : IOFile(f, Write) {}
    size_t write(const void* buf, size_t size) override { return note(IOFile::write(buf, size), size); }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override { return note(IOFile::pwrite(buf, size, offset), size); }
    int failure() const { return failure_; }

private:
    size_t note(size_t done, size_t wanted) {
        if (done != wanted && !failure_) failure_ = errno ? errno : EIO;
        return done;
    }
    int failure_ = 0;
};

// 0 or the errno of the failing step.
int finishFile(FILE* f) {
    int err = 0;
    if (std::fflush(f) != 0) err = errno ? errno : EIO;
    if (!err && ::fsync(::fileno(f)) != 0 && errno != EINVAL) err = errno;  // EINVAL: a file that cannot be synced
    if (std::fclose(f) != 0 && !err) err = errno ? errno : EIO;
    return err;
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

void setPixelBudget(std::uint64_t maxPixels, std::string howToRaise) {
    std::lock_guard<std::mutex> lock(budget().mutex);
    budget().maxPixels = maxPixels ? maxPixels : defaultMaxImagePixels;
    budget().howToRaise = std::move(howToRaise);
}

std::uint64_t pixelBudget() {
    std::lock_guard<std::mutex> lock(budget().mutex);
    return budget().maxPixels;
}

std::uint64_t maxImageFileBytes(const ImageLimits& limits) {
    return 2 * effectiveMaxPixels(limits) * budgetChannelsPerPixel * sizeof(float) + (std::uint64_t(64) << 20);
}

std::string fileExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

ImageInfo probeImage(const std::string& path, const ImageLimits& limits) {
    checkReadable(path, limits, false);
    auto in = OIIO::ImageInput::open(path, &dataConfig());
    if (!in) throw Error(quoted(path) + ": not a readable image (" + oiioError(nullptr) + ")");
    ImageInfo info = infoFromSpec(path, in->spec(), in->format_name());
    in->close();
    checkSize(info, limits);
    return info;
}

Image readImage(const std::string& path, ImageInfo* infoOut, const ImageLimits& limits) {
    checkReadable(path, limits, false);
    auto in = OIIO::ImageInput::open(path, &dataConfig());
    if (!in) throw Error(quoted(path) + ": not a readable image (" + oiioError(nullptr) + ")");
    ImageInfo info = infoFromSpec(path, in->spec(), in->format_name());
    checkSize(info, limits);  // before any pixel memory exists, and before the whole file is read
    if (info.formatName == "png") checkPngStructure(path, true);
    Image image;
    try {
        image = Image(info.width, info.height, info.channels);
    } catch (const std::bad_alloc&) {
        throw Error(quoted(path) + ": out of memory: a " + dims(info) + " image with " + std::to_string(info.channels) +
                    (info.channels == 1 ? " channel needs " : " channels needs ") + byteSizeText(std::uint64_t(info.width) * std::uint64_t(info.height) *
                                                      std::uint64_t(info.channels) * sizeof(float)));
    }
    bool ok = false;
    try {
        ok = in->read_image(0, 0, 0, info.channels, OIIO::TypeDesc::FLOAT, image.pixels.data());
    } catch (const std::bad_alloc&) {
        throw Error(quoted(path) + ": out of memory while decoding the " + dims(info) + " image (" +
                    byteSizeText(fileBytes(path)) + " on disk, " +
                    byteSizeText(image.pixels.size() * sizeof(float)) + " decoded)");
    }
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
    const fs::path p(path);
    const fs::path tmp(temporaryPathFor(path));  // short: a long target name still fits NAME_MAX
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw Error(quoted(path) + ": no image writer for this file type (" + OIIO::geterror() + ")");
    OIIO::ImageSpec spec(image.width, image.height, image.channels, oiioType(options.format));
    if (!options.channelNames.empty()) spec.channelnames = options.channelNames;
    spec.attribute("oiio:UnassociatedAlpha", 1);
    for (const auto& [key, value] : options.attributes) spec.attribute(key, value);
    if (fileExtension(path) == ".exr") spec.attribute("compression", "zip");
    std::error_code ec;
    FILE* file = nullptr;
    std::unique_ptr<CheckedFile> proxy;
    if (out->supports("ioproxy")) {
        file = std::fopen(tmp.c_str(), "wb");
        if (!file) throw Error(quoted(path) + ": cannot write (" + std::strerror(errno) + ")");
        proxy = std::make_unique<CheckedFile>(file);
        if (!out->set_ioproxy(proxy.get())) proxy.reset();
    }
    bool ok = out->open(tmp.string(), spec) &&
              out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) && out->close();
    std::string err = ok ? std::string() : out->geterror();
    out.reset();
    if (proxy && proxy->failure() && ok) ok = false, err = std::strerror(proxy->failure());
    if (file) {
        const int closing = finishFile(file);
        if (closing && ok) ok = false, err = std::strerror(closing);
    }
    if (!ok) {
        fs::remove(tmp, ec);
        // The writer's text names the temporary; the person knows the file as `path`.
        for (std::size_t at = err.find(tmp.string()); at != std::string::npos; at = err.find(tmp.string(), at + path.size()))
            err.replace(at, tmp.string().size(), path);
        throw Error(quoted(path) + ": writing failed (" + (err.empty() ? std::string("unknown error") : err) + ")");
    }
    fs::rename(tmp, p, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(quoted(path) + ": could not move the finished file into place (" + ec.message() + ")");
    }
}

}  // namespace relievo
