// libFuzzer target: image files named .hdr through every image loader (ImageTarget.hpp).
#include "ImageTarget.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    relievo::fuzz::fuzzImageFile(relievo::fuzz::inputFile(".hdr", data, size), size);
    return 0;
}
