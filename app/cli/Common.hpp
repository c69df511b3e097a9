#pragma once
// What several subcommands share: the terminal progress bar, warnings, output-name checks and
// the depth-reading flags. Each subcommand lives in its own file (Commands.hpp).
#include "core/Limits.hpp"
#include "core/Progress.hpp"
#include "core/image/DepthMap.hpp"
#include "core/project/Parameters.hpp"

#include <initializer_list>
#include <string>
#include <vector>

namespace CLI {
class App;
class Validator;
}

namespace relievo::cli {

// A progress bar on stderr when it is a terminal.
class TerminalProgress : public Progress {
public:
    explicit TerminalProgress(std::string label);
    ~TerminalProgress() override;
    TerminalProgress(const TerminalProgress&) = delete;
    TerminalProgress& operator=(const TerminalProgress&) = delete;
    void report(double fraction) override;
    bool cancelled() const override { return false; }

private:
    std::string label_;
    bool tty_;
    bool shown_ = false;
    int last_ = -1;
};

// "relievo-cli: warning: ..." on stderr, one line each.
void warn(const std::vector<std::string>& warnings);

// Throws Error naming `option` unless `path` ends in one of `allowed` (".png", ...).
void requireExtension(const std::string& option, const std::string& path, std::initializer_list<const char*> allowed);

// The valid range of a whole-number project parameter (core/project/Parameters.hpp), as a
// CLI11 check: an option and the project file accept the same values.
CLI::Validator rangeOf(Param param);

// --max-pixels on a subcommand that reads images: raises (or lowers) the pixel budget of every
// image it reads (core/image/ImageIO.hpp, docs/LIMITS.md).
void addMaxPixelsOption(CLI::App* app);

// A description of the largest image among `paths` for an out-of-memory message:
// "'big.png' (8192x8192, 4 channels, 3.1 MiB on disk)"; empty when none is a readable image.
std::string largestInputText(const std::vector<std::string>& paths);

// --invert, --normalise, --channel, --max-size and --max-pixels: how a depth map is read.
struct DepthFlags {
    bool invert = false, normalise = false;
    std::string channel;
    int maxSize = limits::maxImageSide;
    void add(CLI::App* app);
    DepthOptions options() const;
};

}  // namespace relievo::cli
