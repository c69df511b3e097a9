#pragma once
// A structural check of OpenEXR headers before OpenImageIO opens the file. OpenEXR allocates
// its line and tile buffers while opening, from sizes the header declares (data window, tile
// size, channel list); a damaged header can declare buffers of many gigabytes, which would be
// allocated and cleared before any pixel is read. The header alone is parsed here (attribute
// names, types and sizes; no pixel data), and what it declares is returned so the caller can hold
// it to the pixel budget before OpenEXR sees the file.
#include <cstdint>
#include <string>
#include <vector>

namespace relievo {

// What one part's header declares.
struct ExrPartHeader {
    std::int64_t width = 0, height = 0;  // of the data window
    int channels = 0;
    bool tiled = false;
    std::int64_t tileWidth = 0, tileHeight = 0;  // 0 unless tiled
    bool deep = false;
};

// Whether the file starts with the OpenEXR magic number.
bool hasExrMagic(const std::string& path);

// Throws Error naming the file and the first problem: a header cut short, an attribute whose
// declared size runs past the end of the file or does not fit its type, a missing required
// attribute (channels, compression, dataWindow, tiles for tiled parts), an empty or inverted data
// window, a channel with zero or negative sampling, a tile with a zero side. Returns one entry
// a part (one for single-part files).
std::vector<ExrPartHeader> readExrHeaders(const std::string& path);

}  // namespace relievo
