#include "core/image/ExrCheck.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>

namespace relievo {

namespace {

constexpr unsigned char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
// Headers larger than this are refused: real files carry a few kilobytes of attributes.
constexpr std::size_t kMaxHeaderBytes = std::size_t(16) << 20;

// Version-field flags (the byte after the format version).
constexpr std::uint32_t kSingleTiled = 0x200, kLongNames = 0x400, kDeep = 0x800, kMultiPart = 0x1000;

std::int32_t littleInt(const unsigned char* p) {
    return std::int32_t(std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24));
}

class Reader {
public:
    Reader(const std::string& path, std::vector<unsigned char> bytes, bool complete)
        : path_(path), bytes_(std::move(bytes)), complete_(complete) {}

    Error fail(const std::string& what) const { return Error(quotedPath(path_) + ": damaged or truncated OpenEXR header (" + what + ")"); }

    std::size_t offset() const { return pos_; }
    bool atEnd() const { return pos_ >= bytes_.size(); }
    void need(std::size_t n, const std::string& what) const {
        if (bytes_.size() - pos_ < n) {
            if (complete_) throw fail(what + " runs past the end of the file at byte " + std::to_string(pos_));
            throw fail("the header is larger than " + std::to_string(kMaxHeaderBytes >> 20) + " MiB");
        }
    }
    const unsigned char* take(std::size_t n, const std::string& what) {
        need(n, what);
        const unsigned char* p = bytes_.data() + pos_;
        pos_ += n;
        return p;
    }
    std::int32_t int32(const std::string& what) { return littleInt(take(4, what)); }
    // A zero-terminated name of at most maxLength characters.
    std::string name(std::size_t maxLength, const std::string& what) {
        const std::size_t start = pos_;
        for (;;) {
            need(1, what);
            const char c = char(bytes_[pos_++]);
            if (c == 0) break;
            if (pos_ - start > maxLength) throw fail(what + " at byte " + std::to_string(start) + " is longer than " + std::to_string(maxLength) + " characters");
        }
        return std::string(reinterpret_cast<const char*>(bytes_.data() + start), pos_ - start - 1);
    }

private:
    std::string path_;
    std::vector<unsigned char> bytes_;
    bool complete_;
    std::size_t pos_ = 0;
};

// One header: attributes until an empty name. `first` is false for the later parts of a
// multi-part file, where an empty name right away ends the header list (returns false).
bool readHeader(Reader& r, std::size_t maxName, bool tiledByFlag, bool multiPart, bool deepByFlag, ExrPartHeader& part) {
    bool sawChannels = false, sawCompression = false, sawDataWindow = false, sawTiles = false;
    std::string partType;
    bool any = false;
    for (;;) {
        const std::size_t at = r.offset();
        const std::string attr = r.name(maxName, "an attribute name");
        if (attr.empty()) break;
        any = true;
        const std::string type = r.name(maxName, "the type of attribute '" + attr + "'");
        const std::int32_t size = r.int32("the size of attribute '" + attr + "'");
        if (size < 0) throw r.fail("attribute '" + attr + "' at byte " + std::to_string(at) + " declares a negative size");
        const unsigned char* v = r.take(std::size_t(size), "attribute '" + attr + "' (" + std::to_string(size) + " bytes)");
        auto wrongSize = [&] { return r.fail("attribute '" + attr + "' of type " + type + " has " + std::to_string(size) + " bytes"); };
        if (attr == "channels" && type == "chlist") {
            sawChannels = true;
            // name\0, pixel type (4), pLinear (1) + reserved (3), x sampling (4), y sampling (4); then \0
            std::size_t p = 0;
            int count = 0;
            for (;;) {
                if (p >= std::size_t(size)) throw wrongSize();
                if (v[p] == 0) break;
                const void* end = std::memchr(v + p, 0, std::size_t(size) - p);
                if (!end) throw wrongSize();
                const std::size_t nameLength = std::size_t(static_cast<const unsigned char*>(end) - (v + p));
                p += nameLength + 1;
                if (std::size_t(size) - p < 16) throw wrongSize();
                const std::int32_t pixelType = littleInt(v + p);
                const std::int32_t xs = littleInt(v + p + 8), ys = littleInt(v + p + 12);
                if (pixelType < 0 || pixelType > 2) throw r.fail("channel " + std::to_string(count) + " has unknown pixel type " + std::to_string(pixelType));
                if (xs < 1 || ys < 1) throw r.fail("channel " + std::to_string(count) + " has sampling " + std::to_string(xs) + "x" + std::to_string(ys));
                p += 16;
                ++count;
            }
            part.channels = count;
        } else if (attr == "compression" && type == "compression") {
            if (size != 1) throw wrongSize();
            sawCompression = true;
        } else if (attr == "dataWindow" && type == "box2i") {
            if (size != 16) throw wrongSize();
            sawDataWindow = true;
            const std::int64_t x0 = littleInt(v), y0 = littleInt(v + 4), x1 = littleInt(v + 8), y1 = littleInt(v + 12);
            if (x1 < x0 || y1 < y0)
                throw r.fail("the data window (" + std::to_string(x0) + "," + std::to_string(y0) + ")-(" + std::to_string(x1) + "," +
                             std::to_string(y1) + ") is empty");
            part.width = x1 - x0 + 1;
            part.height = y1 - y0 + 1;
        } else if (attr == "tiles" && type == "tiledesc") {
            if (size != 9) throw wrongSize();
            sawTiles = true;
            part.tileWidth = std::int64_t(std::uint32_t(littleInt(v)));
            part.tileHeight = std::int64_t(std::uint32_t(littleInt(v + 4)));
            if (part.tileWidth < 1 || part.tileHeight < 1 || part.tileWidth > 0x7fffffff || part.tileHeight > 0x7fffffff)
                throw r.fail("tiles of " + std::to_string(part.tileWidth) + "x" + std::to_string(part.tileHeight) + " pixels");
        } else if (attr == "type" && type == "string") {
            partType.assign(reinterpret_cast<const char*>(v), std::size_t(size));
        }
    }
    if (!any) return false;
    if (multiPart) {
        part.tiled = partType == "tiledimage" || partType == "deeptile";
        part.deep = partType == "deepscanline" || partType == "deeptile";
    } else {
        part.tiled = tiledByFlag;
        part.deep = deepByFlag || partType == "deepscanline" || partType == "deeptile";
        if (partType == "deeptile") part.tiled = true;
    }
    if (!sawChannels) throw r.fail("no channel list");
    if (!sawCompression) throw r.fail("no compression attribute");
    if (!sawDataWindow) throw r.fail("no data window");
    if (part.tiled && !sawTiles) throw r.fail("a tiled image without a tile description");
    return true;
}

}  // namespace

bool hasExrMagic(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char magic[4] = {};
    return f.read(reinterpret_cast<char*>(magic), 4) && std::memcmp(magic, kMagic, 4) == 0;
}

std::vector<ExrPartHeader> readExrHeaders(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(quotedPath(path) + ": cannot be read");
    std::vector<unsigned char> bytes(kMaxHeaderBytes);
    f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
    bytes.resize(std::size_t(f.gcount()));
    const bool complete = bytes.size() < kMaxHeaderBytes;
    Reader r(path, std::move(bytes), complete);
    if (std::memcmp(r.take(4, "the magic number"), kMagic, 4) != 0) throw r.fail("no OpenEXR magic number");
    const std::uint32_t version = std::uint32_t(r.int32("the version field"));
    if ((version & 0xffu) != 2) throw r.fail("format version " + std::to_string(version & 0xffu) + ", not 2");
    if (version & ~std::uint32_t(0x1eff)) throw r.fail("unknown flags in the version field");
    const bool multiPart = version & kMultiPart;
    const std::size_t maxName = (version & kLongNames) ? 255 : 31;
    std::vector<ExrPartHeader> parts;
    for (;;) {
        ExrPartHeader part;
        if (!readHeader(r, maxName, version & kSingleTiled, multiPart, version & kDeep, part)) {
            if (parts.empty()) throw r.fail("an empty header");
            break;
        }
        parts.push_back(part);
        if (!multiPart) break;
        if (parts.size() > 4096) throw r.fail("more than 4096 parts");
    }
    return parts;
}

}  // namespace relievo
