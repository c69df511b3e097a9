#include "core/relief/DemoScene.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace relievo {

namespace {

std::uint32_t hash(std::uint32_t x, std::uint32_t y, std::uint32_t seed) {
    std::uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return h;
}
double unit(std::uint32_t h) { return double(h & 0xffffffu) / double(0xffffff); }

// Value noise on a lattice of `cell` pixels that wraps with `period` pixels.
double valueNoise(double x, double y, int cell, int period, std::uint32_t seed) {
    const int n = period / cell;
    const double gx = x / cell, gy = y / cell;
    const int x0 = int(std::floor(gx)), y0 = int(std::floor(gy));
    const double fx = gx - x0, fy = gy - y0;
    auto s = [](double t) { return t * t * (3 - 2 * t); };
    auto v = [&](int i, int j) { return unit(hash(std::uint32_t(((i % n) + n) % n), std::uint32_t(((j % n) + n) % n), seed)); };
    const double a = v(x0, y0), b = v(x0 + 1, y0), c = v(x0, y0 + 1), d = v(x0 + 1, y0 + 1);
    return (a * (1 - s(fx)) + b * s(fx)) * (1 - s(fy)) + (c * (1 - s(fx)) + d * s(fx)) * s(fy);
}

double fbm(double x, double y, int size, std::uint32_t seed) {
    double sum = 0, amp = 0.5, total = 0;
    for (int cell = 32; cell >= 4; cell /= 2) {
        sum += amp * valueNoise(x, y, cell, size, seed++);
        total += amp;
        amp *= 0.55;
    }
    return sum / total;
}

}  // namespace

DemoScene makeDemoScene(int size) {
    if (size < 64 || size % 64 != 0) throw Error("demo scene size must be a positive multiple of 64");
    const int brickW = 64, rowH = 32, mortar = 4, bevel = 5;
    DemoScene scene{Image(size, size, 1), Image(size, size, 3)};
    for (int y = 0; y < size; ++y) {
        const int row = y / rowH;
        const int ly = y % rowH;
        for (int x = 0; x < size; ++x) {
            const int shifted = (x + (row % 2) * brickW / 2) % size;
            const int col = shifted / brickW;
            const int lx = shifted % brickW;
            // Distance (pixels) from this pixel to the brick's mortar border.
            const double ex = std::min(lx - mortar / 2 + 0.5, brickW - mortar / 2 - lx - 0.5);
            const double ey = std::min(ly - mortar / 2 + 0.5, rowH - mortar / 2 - ly - 0.5);
            const double edgeDist = std::min(ex, ey);
            const std::uint32_t brickId = hash(std::uint32_t(col), std::uint32_t(row), 7u);
            const double grain = fbm(x, y, size, 11u);
            const double mortarDepth = 0.78 + 0.12 * fbm(x, y, size, 31u);
            double depth;
            if (edgeDist <= 0.0) {
                depth = mortarDepth;
            } else {
                const double tilt = 0.06 * (unit(brickId) - 0.5) * (lx - brickW / 2.0) / brickW;
                double face = 0.04 + 0.22 * grain + 0.05 * unit(brickId >> 8) + tilt;
                // A few chipped pits per wall.
                const double chip = valueNoise(x, y, 16, size, brickId % 5u + 50u);
                if (chip > 0.82) face += (chip - 0.82) * 2.2;
                const double e = std::clamp(edgeDist / bevel, 0.0, 1.0);
                const double round = std::sqrt(1.0 - (1.0 - e) * (1.0 - e));
                depth = mortarDepth + (face - mortarDepth) * round;
            }
            scene.depth.at(x, y) = float(std::clamp(depth, 0.0, 1.0));
            double r, g, b;
            if (edgeDist <= 0.0) {
                const double m = 0.45 + 0.12 * fbm(x, y, size, 41u);
                r = m, g = m * 0.97, b = m * 0.9;
            } else {
                const double hue = unit(brickId >> 4);
                const double shade = 0.75 + 0.35 * grain;
                r = (0.42 + 0.18 * hue) * shade;
                g = (0.16 + 0.08 * hue) * shade;
                b = (0.10 + 0.04 * unit(brickId >> 12)) * shade;
            }
            scene.color.at(x, y, 0) = float(std::clamp(r, 0.0, 1.0));
            scene.color.at(x, y, 1) = float(std::clamp(g, 0.0, 1.0));
            scene.color.at(x, y, 2) = float(std::clamp(b, 0.0, 1.0));
        }
    }
    return scene;
}

}  // namespace relievo
