#include "core/image/PngCheck.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

namespace relievo {

namespace {

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// CRC-32 of PNG chunks (ISO 3309, polynomial 0xEDB88320), one table lookup a byte.
const std::array<std::uint32_t, 256>& crcTable() {
    static const std::array<std::uint32_t, 256> table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t n = 0; n < 256; ++n) {
            std::uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    return table;
}

std::uint32_t crcUpdate(std::uint32_t crc, const unsigned char* p, std::size_t n) {
    const auto& t = crcTable();
    for (std::size_t i = 0; i < n; ++i) crc = t[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
    return crc;
}

std::uint32_t bigEndian(const unsigned char* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | std::uint32_t(p[3]);
}

bool isLetter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

}  // namespace

bool hasPngSignature(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    unsigned char sig[8] = {};
    return f.read(reinterpret_cast<char*>(sig), 8) && std::memcmp(sig, kSignature, 8) == 0;
}

void checkPngStructure(const std::string& path, bool wholeFile) {
    auto fail = [&](const std::string& what) { return Error(quotedPath(path) + ": damaged or truncated PNG (" + what + ")"); };
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(quotedPath(path) + ": cannot be read");
    unsigned char sig[8] = {};
    if (!f.read(reinterpret_cast<char*>(sig), 8) || std::memcmp(sig, kSignature, 8) != 0) throw fail("no PNG signature");
    std::vector<unsigned char> buffer(1 << 20);
    std::uint64_t offset = 8;
    bool first = true, sawIdat = false, idatEnded = false;
    for (;;) {
        unsigned char head[8];
        if (!f.read(reinterpret_cast<char*>(head), 8)) throw fail("the file ends at byte " + std::to_string(offset) + ", before IEND");
        const std::uint32_t length = bigEndian(head);
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        if (!isLetter(head[4]) || !isLetter(head[5]) || !isLetter(head[6]) || !isLetter(head[7]))
            throw fail("no valid chunk at byte " + std::to_string(offset));
        if (length > 0x7fffffffu) throw fail("chunk " + type + " at byte " + std::to_string(offset) + " declares an impossible length");
        if (first && type != "IHDR") throw fail("the first chunk is " + type + ", not IHDR");
        if (type == "IDAT") {
            if (idatEnded) throw fail("IDAT chunks are not consecutive");
            if (!wholeFile) return;  // the header ends here for a reader of the header
            sawIdat = true;
        } else if (sawIdat) {
            idatEnded = true;
        }
        std::uint32_t crc = crcUpdate(0xFFFFFFFFu, head + 4, 4);
        std::vector<unsigned char> ihdr;
        for (std::uint32_t left = length; left > 0;) {
            const std::size_t n = std::min<std::size_t>(left, buffer.size());
            if (!f.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(n)))
                throw fail("chunk " + type + " at byte " + std::to_string(offset) + " runs past the end of the file");
            crc = crcUpdate(crc, buffer.data(), n);
            if (first && ihdr.size() < 13) ihdr.insert(ihdr.end(), buffer.data(), buffer.data() + std::min<std::size_t>(n, 13));
            left -= std::uint32_t(n);
        }
        unsigned char stored[4];
        if (!f.read(reinterpret_cast<char*>(stored), 4))
            throw fail("chunk " + type + " at byte " + std::to_string(offset) + " runs past the end of the file");
        if (bigEndian(stored) != ~crc) throw fail("chunk " + type + " at byte " + std::to_string(offset) + " fails its CRC check");
        if (first) {
            if (length != 13 || ihdr.size() < 13) throw fail("the IHDR chunk is not 13 bytes");
            const std::uint32_t w = bigEndian(ihdr.data()), h = bigEndian(ihdr.data() + 4);
            if (w == 0 || h == 0) throw Error(quotedPath(path) + ": image has zero size (" + std::to_string(w) + "x" + std::to_string(h) + ")");
            if (w > 0x7fffffffu || h > 0x7fffffffu) throw fail("IHDR declares an impossible size");
            const int depth = ihdr[8], colour = ihdr[9];
            const bool okDepth = (colour == 0 && (depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16)) ||
                                 (colour == 3 && (depth == 1 || depth == 2 || depth == 4 || depth == 8)) ||
                                 ((colour == 2 || colour == 4 || colour == 6) && (depth == 8 || depth == 16));
            if (!okDepth || ihdr[10] != 0 || ihdr[11] != 0 || ihdr[12] > 1)
                throw fail("IHDR declares an invalid format (bit depth " + std::to_string(depth) + ", colour type " +
                           std::to_string(colour) + ")");
        }
        first = false;
        offset += 12 + std::uint64_t(length);
        if (type == "IEND") {
            if (!sawIdat) throw fail("no image data (no IDAT chunk)");
            return;
        }
    }
}

}  // namespace relievo
