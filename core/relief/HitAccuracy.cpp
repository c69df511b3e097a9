#include "core/relief/HitAccuracy.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

HitAccuracy measureHits(const Image& rays, const Image& hits, const HeightField& field) {
    HitAccuracy acc;
    std::size_t within = 0;
    double sum = 0;
    for (int y = 0; y < rays.height; ++y)
        for (int x = 0; x < rays.width; ++x) {
            PixelHit p;
            p.x = x, p.y = y;
            p.ray = {rays.at(x, y, 0), rays.at(x, y, 1), rays.at(x, y, 2), rays.at(x, y, 3)};
            if (p.ray.u0 == 0 && p.ray.v0 == 0 && p.ray.du == 0 && p.ray.dv == 0) continue;
            p.u = hits.at(x, y, 0), p.v = hits.at(x, y, 1), p.t = hits.at(x, y, 2);
            p.valid = hits.at(x, y, 3) > 0.5f;
            p.exact = field.firstHit(p.ray);
            if (!p.exact.valid) continue;
            p.errorTexels = std::max(std::fabs(p.u - p.exact.u) * field.width(), std::fabs(p.v - p.exact.v) * field.height());
            if (p.errorTexels <= 1.0) ++within;
            sum += p.errorTexels;
            acc.maxErrorTexels = std::max(acc.maxErrorTexels, p.errorTexels);
            acc.pixels.push_back(p);
        }
    if (!acc.pixels.empty()) {
        acc.fractionWithinOneTexel = double(within) / acc.pixels.size();
        acc.meanErrorTexels = sum / acc.pixels.size();
    }
    return acc;
}

}  // namespace relievo
