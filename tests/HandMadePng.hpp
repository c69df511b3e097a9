#pragma once
// Tiny PNG files built byte by byte, for tests of what a loader does with a header alone: a
// file of a few dozen bytes whose IHDR may declare any size.
#include <QByteArray>

#include <cstdint>

namespace relievo::testing {

// CRC-32 as PNG chunks use it (ISO 3309, reflected polynomial 0xEDB88320), bit by bit: no table
// and no zlib in the tests.
inline std::uint32_t pngCrc32(const QByteArray& bytes) {
    std::uint32_t crc = 0xFFFFFFFFu;
    for (char ch : bytes) {
        crc ^= std::uint8_t(ch);
        for (int bit = 0; bit < 8; ++bit) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
    }
    return ~crc;
}

inline void appendBigEndian(QByteArray& out, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) out.append(char((v >> shift) & 0xFFu));
}

inline QByteArray pngChunk(const char* type, const QByteArray& data) {
    const QByteArray typeAndData = QByteArray(type, 4) + data;
    QByteArray chunk;
    appendBigEndian(chunk, std::uint32_t(data.size()));
    chunk += typeAndData;
    appendBigEndian(chunk, pngCrc32(typeAndData));
    return chunk;
}

// An 8-bit grey PNG whose header declares `width` x `height`. libpng's header reading stops at
// the first IDAT and refuses a file without one, so a one-row IDAT follows; decoding the whole
// image would need width x height bytes and more.
inline QByteArray pngDeclaring(std::uint32_t width, std::uint32_t height) {
    QByteArray ihdr;
    appendBigEndian(ihdr, width);
    appendBigEndian(ihdr, height);
    ihdr.append(char(8));  // bit depth
    ihdr.append(char(0));  // colour type: grey
    ihdr.append(char(0));  // compression
    ihdr.append(char(0));  // filter
    ihdr.append(char(0));  // interlace: none
    // A complete zlib stream of one zero byte (a row's filter byte).
    static const char idat[] = {'\x78', '\x9c', '\x63', '\x00', '\x00', '\x00', '\x01', '\x00', '\x01'};
    return QByteArray("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", QByteArray(idat, sizeof idat)) +
           pngChunk("IEND", {});
}

}  // namespace relievo::testing
