#pragma once
// A structural check of PNG files before OpenImageIO reads them. OpenImageIO 2.4's libpng error
// handler returns instead of jumping, so libpng's own handler runs as well and prints
// "libpng error: ..." on stderr for every damaged file, beside the message Relievo shows. The
// damage libpng meets is caught here first, from the chunk layout alone (no decompression):
// a file cut short, a chunk whose CRC does not match (any flipped byte), a chunk type that is
// not four letters, an IHDR that is missing or invalid, no IDAT or no IEND. What this cannot
// see (a zlib stream damaged inside chunks whose CRCs were recomputed) still reaches libpng.
#include <string>

namespace relievo {

// Whether the file starts with the PNG signature.
bool hasPngSignature(const std::string& path);

// Throws Error naming the file and the first problem. `wholeFile` false stops at the first IDAT
// (all that reading the header touches); true checks every chunk up to IEND.
void checkPngStructure(const std::string& path, bool wholeFile);

}  // namespace relievo
