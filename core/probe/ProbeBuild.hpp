#pragma once
// A light probe built from mirrored-ball photos, described as data (docs/ALGORITHMS.md §6): the
// brackets of one or two views, their balls' circles, the response, how the views are aligned and
// blended, and where the probe is written. The project keeps the description; the probe editor
// and `relievo-cli probe build` run the same pipeline from it.
#include "core/Progress.hpp"
#include "core/image/Image.hpp"
#include "core/probe/Align.hpp"
#include "core/probe/Panorama.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace relievo {

struct ProbeViewInputs {
    std::vector<std::string> exposures;  // absolute paths in memory, shortest exposure first or any order
    std::vector<double> times;           // seconds, one per exposure; empty: from EXIF
    std::optional<BallCircle> circle;    // the ball in the photos (pixels); none: fitted
    bool empty() const { return exposures.empty(); }
    bool operator==(const ProbeViewInputs& o) const;
};

struct ProbeBuildInputs {
    std::array<ProbeViewInputs, 2> views;  // the second may be empty: one view, no blend
    std::string response = "auto";         // auto (recover for 8-bit, else linear), linear, recover, or a .json curve
    bool alignExposures = false;           // translation alignment of each bracket
    int width = 1024;                      // the lat-long's width (height = width / 2)
    bool automaticAlignment = true;        // else `pairs`
    std::vector<PointPair> pairs;          // lat-long pixels of the same features in view 1 (a) and view 2 (b)
    std::string maskPath;                  // the blend mask C (image); empty: proposed from the views' rims and cameras
    std::string output;                    // the probe file (.exr) the build writes
    bool empty() const { return views[0].empty(); }
    bool operator==(const ProbeBuildInputs& o) const;
};

// JSON for project files: paths relative to `baseDir` (and absolute as a fallback, as for every
// project path), numbers as numbers. Reading checks types, ranges and counts and throws Error
// "'<file>': 'lighting.build.<key>' <problem>".
std::string probeBuildToJson(const ProbeBuildInputs& build, const std::string& baseDir);
ProbeBuildInputs probeBuildFromJson(const std::string& json, const std::string& baseDir, const std::string& file);

struct ProbeBuildResult {
    Image probe;                    // lat-long RGB, linear (up to the response's global scale)
    std::array<Image, 2> views;     // each view unwrapped (view 2 turned into view 1's frame)
    std::array<Image, 2> merged;    // each view's HDR ball photo
    std::array<Image, 2> clipMasks;
    std::array<BallCircle, 2> circles;  // as used (given or fitted)
    Image mask;                     // the blend mask used (empty for one view)
    Rotation rotation;              // view 2 → view 1
    std::vector<std::string> notes;     // one line per step, for the CLI and the editor
    std::vector<std::string> warnings;
};

// Merge → crop and unwrap → align → blend. Throws Error naming the file and the problem
// (inputs of issue 12: sizes, exposures, EXIF, circles, alignment); Cancelled when asked.
// Does not write `output` (the caller writes it atomically).
ProbeBuildResult buildProbe(const ProbeBuildInputs& build, Progress* progress = nullptr);

}  // namespace relievo
