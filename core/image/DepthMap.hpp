#pragma once
// Depth maps as ALGORITHMS.md §1 defines them: one channel in [0,1], 0 = the top surface (the
// macro-surface plane), 1 = the deepest point.
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <string>
#include <vector>

namespace relievo {

struct DepthOptions {
    bool invert = false;     // for white-is-high height maps: depth = 1 - value
    bool normalise = false;  // rescale min..max to [0,1] instead of clamping
    // "" = automatic; else a channel name (R, G, B, A, Y, ...), an index, or L / luminance
    // (0.2126 R + 0.7152 G + 0.0722 B of the stored values, for images with 3 or more channels).
    std::string channel;
    ImageLimits limits;
};

struct DepthMap {
    Image depth;  // one channel
    ImageInfo info;
    double rawMin = 0.0, rawMax = 0.0;  // values before clamping / normalising / inverting
    std::vector<std::string> warnings;
};

// Loads and validates a depth file. Throws Error naming the file on every kind of bad input:
// unreadable, NaN/Inf values (with how many and where), channels that differ, unknown channel.
DepthMap loadDepthMap(const std::string& path, const DepthOptions& options = {});

// The same conversion for an image already in memory; `name` is used in messages.
DepthMap depthFromImage(const Image& image, const std::string& name, const DepthOptions& options = {},
                        const std::vector<std::string>& channelNames = {});

}  // namespace relievo
