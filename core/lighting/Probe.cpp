#include "core/lighting/Probe.hpp"

#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

glm::dvec3 probeDirection(double x, double y, int width, int height) {
    const double theta = M_PI * y / height;
    const double phi = 2.0 * M_PI * (x / width - 0.5);
    return {-std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

double pixelSolidAngle(int y, int width, int height) {
    return (2.0 * M_PI / width) * (M_PI / height) * std::sin(M_PI * (y + 0.5) / height);
}

Probe probeFromImage(Image img, const std::string& name) {
    if (img.width <= 0 || img.height <= 0) throw Error("'" + name + "': image has zero size");
    if (img.width != 2 * img.height)
        throw Error("'" + name + "': a latitude-longitude probe is twice as wide as it is tall; this one is " +
                    std::to_string(img.width) + "x" + std::to_string(img.height));
    Probe p;
    p.radiance = Image(img.width, img.height, 3);
    std::size_t bad = 0, negative = 0;
    int bx = -1, by = -1;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) {
                float v = img.at(x, y, img.channels >= 3 ? c : 0);
                if (!std::isfinite(v)) {
                    if (bad++ == 0) bx = x, by = y;
                    v = 0.0f;
                } else if (v < 0.0f) {
                    ++negative;
                    v = 0.0f;
                }
                p.radiance.at(x, y, c) = v;
            }
    if (bad)
        throw Error("'" + name + "': " + std::to_string(bad) + " values are NaN or infinite, first at pixel (" +
                    std::to_string(bx) + ", " + std::to_string(by) + ")");
    if (negative) p.warnings.push_back("'" + name + "': " + std::to_string(negative) + " negative values were clamped to 0");
    return p;
}

Probe loadProbe(const std::string& path, const ImageLimits& limits) {
    ImageInfo info;
    Image img = readImage(path, &info, limits);
    if (img.channels == 2 || img.channels < 1) throw Error("'" + path + "': a probe needs RGB (or grey) channels");
    return probeFromImage(std::move(img), path);
}

Image makeSkyProbe(int width, int height, const SkyParameters& p) {
    if (width != 2 * height || height < 1) throw Error("sky probe: the size must be 2H x H");
    const glm::dvec3 sun = probeDirection(width * (p.sunAzimuth / 360.0 + 0.5), height * (0.5 - p.sunElevation / 180.0), width, height);
    const double T = p.turbidity;
    // Perez coefficients of Preetham's luminance model.
    const double A = 0.1787 * T - 1.4630, B = -0.3554 * T + 0.4275, C = -0.0227 * T + 5.3251, D = 0.1206 * T - 2.5771,
                 E = -0.0670 * T + 0.3703;
    auto perez = [&](double theta, double gamma) {
        return (1 + A * std::exp(B / std::max(std::cos(theta), 0.01))) * (1 + C * std::exp(D * gamma) + E * std::cos(gamma) * std::cos(gamma));
    };
    const double thetaSun = std::acos(std::clamp(sun.z, -1.0, 1.0));
    const double zenithNorm = perez(0.0, thetaSun);
    const double cosDisc = std::cos(p.sunRadiusDegrees * M_PI / 180.0);
    Image img(width, height, 3);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const glm::dvec3 d = probeDirection(x + 0.5, y + 0.5, width, height);
            double r, g, b;
            if (d.z <= 0.0) {
                r = g = b = 0.05 * p.skyZenithRadiance;  // ground
            } else {
                const double theta = std::acos(d.z);
                const double cosGamma = std::clamp(d.x * sun.x + d.y * sun.y + d.z * sun.z, -1.0, 1.0);
                const double Y = p.skyZenithRadiance * perez(theta, std::acos(cosGamma)) / zenithNorm;
                // Bluer overhead, whiter toward the horizon and the sun.
                const double white = std::clamp(1.0 - d.z + 0.5 * std::max(0.0, cosGamma), 0.0, 1.0);
                r = Y * (0.55 + 0.45 * white);
                g = Y * (0.75 + 0.25 * white);
                b = Y;
                if (cosGamma >= cosDisc) r = g = b = p.sunRadiance;
            }
            img.at(x, y, 0) = float(r), img.at(x, y, 1) = float(g), img.at(x, y, 2) = float(b);
        }
    // A sun smaller than a pixel still has its energy: put it in the sun's pixel. A sun below the
    // horizon is hidden by the ground (which the disc test above already does for a visible disc).
    bool discSeen = sun.z <= 0.0;
    for (int y = 0; y < height && !discSeen; ++y)
        for (int x = 0; x < width && !discSeen; ++x) discSeen = img.at(x, y, 0) >= float(p.sunRadiance);
    if (!discSeen) {
        const int sx = std::clamp(int(std::floor(width * (p.sunAzimuth / 360.0 + 0.5))), 0, width - 1);
        const int sy = std::clamp(int(std::floor(height * (0.5 - p.sunElevation / 180.0))), 0, height - 1);
        const double discSolidAngle = 2.0 * M_PI * (1.0 - cosDisc);
        const float boost = float(p.sunRadiance * discSolidAngle / pixelSolidAngle(sy, width, height));
        for (int c = 0; c < 3; ++c) img.at(sx, sy, c) += boost;
    }
    return img;
}

}  // namespace relievo
