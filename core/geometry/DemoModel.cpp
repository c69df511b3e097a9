#include "core/geometry/DemoModel.hpp"

#include "core/Error.hpp"
#include "core/relief/DemoScene.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

bool insideDemoArch(double s, double y) {
    const double a = DemoModelShape::archHalfWidth;
    if (std::abs(s) >= a || y < 0.0) return false;
    if (y <= DemoModelShape::archSpring) return true;
    const double dy = y - DemoModelShape::archSpring;
    return s * s + dy * dy < a * a;
}

DemoModel makeDemoModel(int width, int height) {
    if (width < 16 || height < 16 || width > 4096 || height > 4096 || height > width)
        throw Error("demo model size must be from 16 to 4096 pixels each way, width at least height");
    // The brick maps: the plane demo's generator at the next multiple of 64, cropped (top-left).
    const int side = (std::max(width, height) + 63) / 64 * 64;
    const DemoScene scene = makeDemoScene(side);

    const double R = DemoModelShape::radius;
    const double arc = DemoModelShape::arcDegrees * kPi / 180.0;
    const double wallHeight = R * arc * double(height) / double(width);

    DemoModel model{Image(width, height, 4), Image(width, height, 1), Image(width, height, 3), wallHeight};
    for (int j = 0; j < height; ++j) {
        const double v = 1.0 - (j + 0.5) / height;
        const double y = v * wallHeight;
        for (int i = 0; i < width; ++i) {
            const double u = (i + 0.5) / width;
            const double theta = (u - 0.5) * arc;
            model.geometry.at(i, j, 0) = float(R * std::sin(theta));
            model.geometry.at(i, j, 1) = float(y);
            model.geometry.at(i, j, 2) = float(R * std::cos(theta));
            model.geometry.at(i, j, 3) = insideDemoArch(R * theta, y) ? 0.0f : 1.0f;
            model.depth.at(i, j) = scene.depth.at(i, j);
            for (int c = 0; c < 3; ++c) model.color.at(i, j, c) = scene.color.at(i, j, c);
        }
    }
    return model;
}

}  // namespace relievo
