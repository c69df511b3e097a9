#pragma once
// A float image, row 0 at the top (as stored in files), channels interleaved.
#include <cstddef>
#include <vector>

namespace relievo {

struct Image {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<float> pixels;

    Image() = default;
    Image(int w, int h, int c, float fill = 0.0f)
        : width(w), height(h), channels(c), pixels(std::size_t(w) * std::size_t(h) * std::size_t(c), fill) {}

    bool empty() const { return pixels.empty(); }
    std::size_t index(int x, int y, int c = 0) const {
        return (std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels) + std::size_t(c);
    }
    float& at(int x, int y, int c = 0) { return pixels[index(x, y, c)]; }
    float at(int x, int y, int c = 0) const { return pixels[index(x, y, c)]; }
    // Texture-space aspect: the plane is 1 wide and height/width tall (ALGORITHMS.md §1).
    double aspect() const { return width > 0 ? double(height) / double(width) : 1.0; }
};

}  // namespace relievo
