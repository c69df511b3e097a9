#pragma once
// What every harness shares. The loaders take paths, so each input is written to a file with the
// target's extension in a folder of this process's own (fuzzers may run side by side). Only
// relievo::Error is an accepted outcome of a bad input; any other exception, a crash, a sanitizer
// report, a hang or a broken contract (fuzzContract) is a finding.
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <unistd.h>

namespace relievo::fuzz {

// The loaders allow 16384 pixels per side: a mutated header could ask for gigabytes, which would
// only measure the machine. Inputs are kept to what a harness can decode in milliseconds.
inline ImageLimits limits() {
    ImageLimits l;
    l.maxDimension = 4096;
    return l;
}
// Floats of one decoded image (64 MB). Under AddressSanitizer an allocation that fails aborts
// instead of throwing std::bad_alloc, so the loaders' out-of-memory path cannot be exercised here.
inline constexpr std::size_t maxValues = std::size_t(1) << 24;

class InputFolder {
public:
    InputFolder() {
        std::error_code ec;
        folder_ = std::filesystem::temp_directory_path(ec) / ("relievo-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(folder_, ec);
    }
    ~InputFolder() {
        std::error_code ec;
        std::filesystem::remove_all(folder_, ec);
    }
    InputFolder(const InputFolder&) = delete;
    InputFolder& operator=(const InputFolder&) = delete;

    std::string write(const char* extension, const std::uint8_t* data, std::size_t size) const {
        const std::string path = (folder_ / (std::string("input") + extension)).string();
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
        f.close();
        if (!f) {
            std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
            std::abort();
        }
        return path;
    }

private:
    std::filesystem::path folder_;
};

inline std::string inputFile(const char* extension, const std::uint8_t* data, std::size_t size) {
    static const InputFolder folder;
    return folder.write(extension, data, size);
}

// What the header declares, when it is within the harness's budget. Loaders that take no
// ImageLimits are only called for inputs that pass this.
inline bool withinBudget(const std::string& path) {
    try {
        const ImageInfo info = probeImage(path, limits());
        return std::size_t(info.width) * std::size_t(info.height) * std::size_t(std::max(info.channels, 4)) <= maxValues;
    } catch (const Error&) {
        return false;
    }
}

// A documented property of a successful load that does not hold.
[[noreturn]] inline void contractBroken(const char* what, const char* file, int line) {
    std::fprintf(stderr, "fuzz: contract broken at %s:%d: %s\n", file, line, what);
    std::abort();
}

}  // namespace relievo::fuzz

#define fuzzContract(condition) \
    ((condition) ? void(0) : ::relievo::fuzz::contractBroken(#condition, __FILE__, __LINE__))
