#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <unistd.h>

namespace relievo::cli {

TerminalProgress::TerminalProgress(std::string label) : label_(std::move(label)), tty_(::isatty(2)) {}

TerminalProgress::~TerminalProgress() {
    if (tty_ && shown_) std::fprintf(stderr, "\n");
}

void TerminalProgress::report(double f) {
    if (!tty_) return;
    const int pct = int(f * 100.0);
    if (pct == last_) return;
    last_ = pct;
    shown_ = true;
    const int bars = pct * 30 / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), bars, "==============================", 30 - bars, "", pct);
    std::fflush(stderr);
}

void warn(const std::vector<std::string>& warnings) {
    for (const auto& w : warnings) std::cerr << "relievo-cli: warning: " << w << "\n";
}

void requireExtension(const std::string& option, const std::string& path, std::initializer_list<const char*> allowed) {
    const std::string ext = fileExtension(path);
    for (const char* a : allowed)
        if (ext == a) return;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : " or ") + std::string(a);
    throw Error(option + ": '" + path + "' must end in " + list);
}

CLI::Validator rangeOf(Param param) {
    const Parameter& p = parameter(param);
    return CLI::Range(int(p.min), int(p.max));
}

void addMaxPixelsOption(CLI::App* app) {
    app->add_option_function<std::uint64_t>(
           "--max-pixels", [](const std::uint64_t& n) { setPixelBudget(n, "raise it with --max-pixels"); },
           "Refuse images of more than this many pixels (or pixels x channels over 4 per pixel), checked from the header "
           "(default " + std::to_string(defaultMaxImagePixels) + " = 8192x8192; docs/LIMITS.md)")
        ->check(CLI::Range(std::uint64_t(1), largestMaxImagePixels));
}

std::string largestInputText(const std::vector<std::string>& paths) {
    std::string best;
    std::uint64_t bestPixels = 0;
    for (const std::string& path : paths) {
        if (path.empty()) continue;
        try {
            ImageLimits any;
            any.maxPixels = largestMaxImagePixels;
            const ImageInfo info = probeImage(path, any);
            const std::uint64_t pixels = std::uint64_t(info.width) * std::uint64_t(info.height);
            if (pixels <= bestPixels) continue;
            bestPixels = pixels;
            std::error_code ec;
            const auto bytes = std::filesystem::file_size(path, ec);
            best = quotedPath(path) + " (" + std::to_string(info.width) + "x" + std::to_string(info.height) + ", " +
                   std::to_string(info.channels) + (info.channels == 1 ? " channel" : " channels") +
                   (ec ? std::string() : ", " + byteSizeText(bytes) + " on disk") + ")";
        } catch (...) {  // not an image (a light set, a project): not the one that needs the memory
        }
    }
    return best;
}

void DepthFlags::add(CLI::App* app) {
    app->add_flag("--invert", invert, "Depth = 1 - value (for white-is-high height maps)");
    app->add_flag("--normalise", normalise, "Rescale the depth's min..max to [0,1] instead of clamping");
    app->add_option("--channel", channel, "Depth channel by name or index (R, G, B, A, Y, 0..), or L for the luminance of R, G, B");
    app->add_option("--max-size", maxSize, "Refuse images with a side over this many pixels")
        ->check(CLI::Range(1, limits::maxImageSide))
        ->capture_default_str();
    addMaxPixelsOption(app);
}

DepthOptions DepthFlags::options() const {
    DepthOptions o;
    o.invert = invert;
    o.normalise = normalise;
    o.channel = channel;
    o.limits.maxDimension = maxSize;
    return o;
}

}  // namespace relievo::cli
