// libFuzzer target: exported cone maps (readConeMapFile).
#include "FuzzInput.hpp"

#include "core/cones/ConeMapFile.hpp"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = relievo::fuzz::inputFile(".exr", data, size);
    // readConeMapFile reads with the default image limits (16384 per side): keep to the budget.
    if (!relievo::fuzz::withinBudget(path)) return 0;
    try {
        const relievo::ConeMapFile f = relievo::readConeMapFile(path);
        const int w = f.depth.width, h = f.depth.height;
        fuzzContract(w > 0 && h > 0 && f.depth.channels == 1);
        fuzzContract(f.cone.width == w && f.cone.height == h && f.cone.channels == 1);
        fuzzContract(f.normals.width == w && f.normals.height == h && f.normals.channels == 3);
        for (std::size_t i = 0; i < f.depth.pixels.size(); ++i) {
            const float d = f.depth.pixels[i], c = f.cone.pixels[i];
            fuzzContract(std::isfinite(d) && d >= 0.0f && d <= 1.0f);
            fuzzContract(std::isfinite(c) && c >= 0.0f);
        }
    } catch (const relievo::Error&) {
    }
    return 0;
}
