#pragma once
// A procedural demo model (issue 11): a curved wall with an arched opening, as a geometry image
// with a depth and a colour map in the same parameterisation, so whole models can be tried and
// tested without the group's data (`relievo-cli demo --model DIR`).
#include "core/image/Image.hpp"

namespace relievo {

// The wall's shape (world units). A section of a vertical cylinder of radius `radius` around the
// y axis, `arcDegrees` of arc centred on +z; u runs along the arc (x grows with u), v up the
// wall. The height is the arc length × height / width of the maps, so texels are square in the
// world. The arched opening is centred on the arc: `archHalfWidth` of arc length either side,
// straight jambs from the floor up to `archSpring`, then a half circle of radius archHalfWidth.
struct DemoModelShape {
    static constexpr double radius = 2.0;
    static constexpr double arcDegrees = 120.0;
    static constexpr double archHalfWidth = 0.42;
    static constexpr double archSpring = 0.75;
};

struct DemoModel {
    Image geometry;  // 4 channels, float: x, y, z, alpha (0 inside the opening, 1 elsewhere)
    Image depth;     // 1 channel, the brick wall of DemoScene (0 = the bricks' faces)
    Image color;     // 3 channels, linear RGB
    double height = 0;  // the wall's height (world units)
};

// Maps of width × height pixels (each from 16 to 4096, width ≥ height). Deterministic. The
// surface at pixel (i, j), u = (i + 0.5) / width, v = 1 − (j + 0.5) / height (the texel centre):
// θ = (u − 0.5) · arc, position (R sin θ, v · height, R cos θ). The grid mesh's normals
// (cross(∂P/∂u, ∂P/∂v)) point outward, away from the axis: the convex side is the front.
// Throws Error for sizes out of range.
DemoModel makeDemoModel(int width = 704, int height = 256);

// Whether the point at arc length s (from the wall's centre line) and height y is inside the
// opening.
bool insideDemoArch(double s, double y);

}  // namespace relievo
