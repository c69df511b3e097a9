#pragma once
// Height fields with known shapes, built from texel centres (ALGORITHMS.md §1).
#include "core/image/Image.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace relievo::testing {

inline Image fieldFrom(int w, int h, const std::function<double(double u, double v)>& depthAt) {
    Image img(w, h, 1);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const double u = (i + 0.5) / w, v = 1.0 - (j + 0.5) / h;
            img.at(i, j) = float(std::clamp(depthAt(u, v), 0.0, 1.0));
        }
    return img;
}

// A cliff across u = 0.5: high on the left, low on the right. Depths avoid multiples of 0.1 so
// that no linear step count lands exactly on a plateau by luck.
inline Image stepField(int n) { return fieldFrom(n, n, [](double u, double) { return u < 0.5 ? 0.23 : 0.77; }); }

// A raised pyramid: apex (depth 0) at the centre, depth 1 at the border.
inline Image pyramidField(int n) {
    return fieldFrom(n, n, [](double u, double v) { return 2.0 * std::max(std::fabs(u - 0.5), std::fabs(v - 0.5)); });
}

// A spherical dimple of radius 0.35 sunk into a plane at depth 0.13.
inline Image dimpleField(int n) {
    return fieldFrom(n, n, [](double u, double v) {
        const double r2 = ((u - 0.5) * (u - 0.5) + (v - 0.5) * (v - 0.5)) / (0.35 * 0.35);
        return r2 < 1.0 ? 0.13 + 0.74 * std::sqrt(1.0 - r2) : 0.13;
    });
}

// Rows of one-texel spikes reaching the top (depth 0) from a floor at depth 1.
inline Image spikeField(int n, int spacing = 8) {
    Image img(n, n, 1, 1.0f);
    for (int j = spacing / 2; j < n; j += spacing)
        for (int i = spacing / 2; i < n; i += spacing) img.at(i, j) = 0.0f;
    return img;
}

inline Image flatField(int n, double depth) { return Image(n, n, 1, float(depth)); }

// A block (depth 0) on a floor (depth 1), covering uv [lo, hi]^2.
inline Image blockField(int n, double lo, double hi) {
    return fieldFrom(n, n, [=](double u, double v) { return (u >= lo && u <= hi && v >= lo && v <= hi) ? 0.0 : 1.0; });
}

}  // namespace relievo::testing
