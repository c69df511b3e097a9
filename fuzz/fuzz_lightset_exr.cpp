// libFuzzer target: light sets as n x 2 float EXR images (loadLightSetExr).
#include "LightSetContract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = relievo::fuzz::inputFile(".exr", data, size);
    // loadLightSetExr reads with the default image limits (16384 per side): keep to the budget.
    if (!relievo::fuzz::withinBudget(path)) return 0;
    try {
        relievo::fuzz::checkLightSet(relievo::loadLightSetExr(path));
    } catch (const relievo::Error&) {
    }
    return 0;
}
