#include "core/relief/RoughMaps.hpp"

#include "core/Error.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace relievo {

namespace {

// A hash of integer lattice coordinates to [0, 1): periodic with `period` so that maps tile.
double lattice(int x, int y, int period, std::uint32_t seed) {
    x = ((x % period) + period) % period;
    y = ((y % period) + period) % period;
    std::uint32_t h = std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u ^ seed * 0xcb1ab31fu;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return double(h & 0xffffffu) / double(0x1000000u);
}

double smooth(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Value noise at (x, y) in lattice units, periodic with `period` cells.
double valueNoise(double x, double y, int period, std::uint32_t seed) {
    const int ix = int(std::floor(x)), iy = int(std::floor(y));
    const double fx = smooth(x - ix), fy = smooth(y - iy);
    const double a = lattice(ix, iy, period, seed), b = lattice(ix + 1, iy, period, seed);
    const double c = lattice(ix, iy + 1, period, seed), d = lattice(ix + 1, iy + 1, period, seed);
    return (a + (b - a) * fx) + ((c + (d - c) * fx) - (a + (b - a) * fx)) * fy;
}

// Ridged fractal noise: 1 − |2n − 1| per octave, sharper as the octaves add up.
double ridged(double u, double v, int baseCells, std::uint32_t seed) {
    double sum = 0, amp = 0.5, norm = 0;
    int cells = baseCells;
    for (int o = 0; o < 7; ++o) {
        const double n = valueNoise(u * cells, v * cells, cells, seed + std::uint32_t(o) * 101u);
        const double r = 1.0 - std::abs(2.0 * n - 1.0);
        sum += amp * r * r;
        norm += amp;
        amp *= 0.55;
        cells *= 2;
    }
    return sum / norm;
}

void normalise(Image& img) {
    const auto [lo, hi] = std::minmax_element(img.pixels.begin(), img.pixels.end());
    const float a = *lo, range = std::max(*hi - *lo, 1e-12f);
    for (float& v : img.pixels) v = (v - a) / range;
}

}  // namespace

RoughMap roughMapFromName(const std::string& name) {
    if (name == "rock") return RoughMap::Rock;
    if (name == "cracks") return RoughMap::Cracks;
    throw Error("unknown rough map '" + name + "' (rock or cracks)");
}

const char* roughMapName(RoughMap map) { return map == RoughMap::Rock ? "rock" : "cracks"; }

Image makeRoughMap(RoughMap map, int size, std::uint32_t seed) {
    if (size < 16 || size > 8192 || size % 16)
        throw Error("rough map: the size must be a multiple of 16 from 16 to 8192, got " + std::to_string(size));
    Image out(size, size, 1);
    if (map == RoughMap::Rock) {
        tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y)
                for (int x = 0; x < size; ++x) {
                    const double u = (x + 0.5) / size, v = (y + 0.5) / size;
                    out.at(x, y) = float(1.0 - ridged(u, v, 4, seed));  // ridges high (depth 0)
                }
        });
    } else {
        // Plates: one jittered site per grid cell; the crack depth falls off with the distance
        // to the nearest border (F2 − F1, in cell units).
        const int cells = std::max(2, size / 48);
        std::vector<double> sx(std::size_t(cells) * cells), sy(sx.size()), tilt(sx.size() * 2), top(sx.size());
        for (int j = 0; j < cells; ++j)
            for (int i = 0; i < cells; ++i) {
                const std::size_t k = std::size_t(j) * cells + i;
                sx[k] = i + 0.15 + 0.7 * lattice(i, j, cells, seed + 7u);
                sy[k] = j + 0.15 + 0.7 * lattice(i, j, cells, seed + 13u);
                tilt[2 * k] = 0.25 * (lattice(i, j, cells, seed + 17u) - 0.5);
                tilt[2 * k + 1] = 0.25 * (lattice(i, j, cells, seed + 19u) - 0.5);
                top[k] = 0.15 * lattice(i, j, cells, seed + 23u);
            }
        tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& rows) {
            for (int y = rows.begin(); y != rows.end(); ++y)
                for (int x = 0; x < size; ++x) {
                    const double px = (x + 0.5) / size * cells, py = (y + 0.5) / size * cells;
                    double f1 = std::numeric_limits<double>::max(), f2 = f1;
                    std::size_t nearest = 0;
                    double nx = 0, ny = 0;
                    const int ci = int(px), cj = int(py);
                    for (int dj = -2; dj <= 2; ++dj)
                        for (int di = -2; di <= 2; ++di) {
                            const int i = ci + di, j = cj + dj;
                            const int wi = ((i % cells) + cells) % cells, wj = ((j % cells) + cells) % cells;
                            const std::size_t k = std::size_t(wj) * cells + wi;
                            const double qx = sx[k] + (i - wi), qy = sy[k] + (j - wj);
                            const double d = std::hypot(px - qx, py - qy);
                            if (d < f1) f2 = f1, f1 = d, nearest = k, nx = px - qx, ny = py - qy;
                            else if (d < f2) f2 = d;
                        }
                    const double border = f2 - f1;  // 0 on a crack
                    const double crack = std::exp(-border * border / (2 * 0.035 * 0.035));
                    const double grain = 0.08 * ridged(px / cells, py / cells, 16, seed + 31u);
                    const double plate = top[nearest] + tilt[2 * nearest] * nx + tilt[2 * nearest + 1] * ny + grain;
                    out.at(x, y) = float(std::max(plate, 0.0) + 0.85 * crack);
                }
        });
    }
    normalise(out);
    return out;
}

}  // namespace relievo
