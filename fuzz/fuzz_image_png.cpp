// libFuzzer target: image files named .png through every image loader (ImageTarget.hpp).
#include "ImageTarget.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    relievo::fuzz::fuzzImageFile(relievo::fuzz::inputFile(".png", data, size), size);
    return 0;
}
