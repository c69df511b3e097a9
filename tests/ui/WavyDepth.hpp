#pragma once
// A smooth synthetic depth map for the studio's suites: 0.5 + 0.45 sin(x fx) cos(y fy), w x h.
// Its frequencies pick how rough it is (and so how long its cone map takes).
#include "core/image/Image.hpp"

#include <cmath>

namespace relievo::test {

inline Image wavyDepth(int w, int h, double fx, double fy) {
    Image d(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) d.at(x, y) = float(0.5 + 0.45 * std::sin(x * fx) * std::cos(y * fy));
    return d;
}

}  // namespace relievo::test
