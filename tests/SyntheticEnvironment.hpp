#pragma once
// A texture-rich HDR lat-long environment for the probe-building tests (docs/ALGORITHMS.md §1.5):
// a soft sky-to-ground gradient with `blobs` soft coloured blobs (Gaussian in angle, 3–11° wide,
// 2^−2 … 2^(stops − 2) bright; deterministic) and a bright lamp. Band-limited, so that resampling
// (lat-long → ball → lat-long) measures the pipeline rather than the aliasing of hard edges, and
// textured enough for feature matching.
#include "core/image/Image.hpp"
#include "core/lighting/Probe.hpp"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace relievo::testing {

inline Image blobEnvironment(int w, int h, int blobs, double stops) {
    constexpr double pi = 3.14159265358979323846;
    Image e(w, h, 3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    struct Blob {
        glm::dvec3 dir, colour;
        double radius, cosCutoff;
    };
    std::vector<Blob> list;
    for (int i = 0; i < blobs; ++i) {
        const double z = 2 * uni(rng) - 1, phi = 2 * pi * uni(rng), r = std::sqrt(1 - z * z);
        const double radius = (3.0 + 8.0 * uni(rng) * uni(rng)) * pi / 180;  // at least 4 pixels of a 512-wide map
        const double level = std::pow(2.0, -2.0 + stops * uni(rng));
        list.push_back({{r * std::cos(phi), r * std::sin(phi), z},
                        {level * (0.3 + 0.7 * uni(rng)), level * (0.3 + 0.7 * uni(rng)), level * (0.3 + 0.7 * uni(rng))},
                        radius, std::cos(2.5 * radius)});
    }
    list.push_back({glm::normalize(glm::dvec3(0.3, -0.6, 0.74)), {24.0, 22.0, 18.0}, 3.0 * pi / 180, std::cos(7.5 * pi / 180)});
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = probeDirection(x + 0.5, y + 0.5, w, h);
            const double sky = std::clamp((d.z + 0.1) / 0.2, 0.0, 1.0);  // a soft horizon
            glm::dvec3 c = glm::mix(glm::dvec3(0.25, 0.2, 0.15), glm::dvec3(0.35, 0.45, 0.7) * (0.5 + 0.5 * d.z),
                                    sky * sky * (3 - 2 * sky));
            for (const Blob& b : list) {
                const double cosA = glm::dot(d, b.dir);
                if (cosA < b.cosCutoff) continue;  // exp(−25) beyond: nothing
                const double a = std::acos(std::clamp(cosA, -1.0, 1.0)) / b.radius;
                c += b.colour * std::exp(-4.0 * a * a);
            }
            for (int k = 0; k < 3; ++k) e.at(x, y, k) = float(c[k]);
        }
    return e;
}

}  // namespace relievo::testing
