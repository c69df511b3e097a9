// libFuzzer target: light sets in JSON (loadLightSetJson).
#include "LightSetContract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = relievo::fuzz::inputFile(".json", data, size);
    try {
        relievo::fuzz::checkLightSet(relievo::loadLightSetJson(path));
    } catch (const relievo::Error&) {
    }
    return 0;
}
