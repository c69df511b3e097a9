#include "core/lighting/Probe.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <vector>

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
    if (img.width <= 0 || img.height <= 0) throw Error(quotedPath(name) + ": image has zero size");
    if (img.width != 2 * img.height)
        throw Error(quotedPath(name) + ": a latitude-longitude probe is twice as wide as it is tall; this one is " +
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
        throw Error(quotedPath(name) + ": " + std::to_string(bad) + " values are NaN or infinite, first at pixel (" +
                    std::to_string(bx) + ", " + std::to_string(by) + ")");
    if (negative) p.warnings.push_back(quotedPath(name) + ": " + std::to_string(negative) + " negative values were clamped to 0");
    return p;
}

Probe loadProbe(const std::string& path, const ImageLimits& limits) {
    // The shape from the header: a map that is not 2:1 is refused before it is decoded.
    const ImageInfo header = probeImage(path, limits);
    if (header.width != 2 * header.height)
        throw Error(quotedPath(path) + ": a latitude-longitude probe is twice as wide as it is tall; this one is " +
                    std::to_string(header.width) + "x" + std::to_string(header.height));
    ImageInfo info;
    Image img = readImage(path, &info, limits);
    if (img.channels == 2 || img.channels < 1) throw Error(quotedPath(path) + ": a probe needs RGB (or grey) channels");
    return probeFromImage(std::move(img), path);
}

namespace {

// How much of each pixel near the sun the disc covers, as solid-angle fractions: every pixel
// that may touch the disc is sampled on a kSub x kSub grid in (φ, θ), each sample weighted by
// sin θ (its share of the pixel's solid angle). `visible` counts samples above the horizon only.
struct DiscCoverage {
    int x, y;
    double all, visible;
};

std::vector<DiscCoverage> sunDiscCoverage(int width, int height, const glm::dvec3& sun, double radius) {
    constexpr int kSub = 16;
    const double cosDisc = std::cos(radius);
    const double thetaSun = std::acos(std::clamp(sun.z, -1.0, 1.0));
    const double phiSun = std::atan2(sun.y, -sun.x);
    const double rowAngle = M_PI / height, colAngle = 2.0 * M_PI / width;
    const int y0 = std::max(0, int(std::floor((thetaSun - radius) / rowAngle)) - 1);
    const int y1 = std::min(height - 1, int(std::floor((thetaSun + radius) / rowAngle)) + 1);
    // Columns: a cap that holds no pole spans asin(sin r / sin θ) either side of the sun's φ.
    int halfCols = width;
    if (thetaSun - radius > 0.0 && thetaSun + radius < M_PI) {
        const double s = std::sin(radius) / std::sin(thetaSun);
        if (s < 1.0) halfCols = int(std::ceil(std::asin(s) / colAngle)) + 2;
    }
    const int xSun = int(std::floor((phiSun / (2.0 * M_PI) + 0.5) * width));
    int x0 = xSun - halfCols, x1 = xSun + halfCols;
    if (x1 - x0 + 1 >= width) x0 = 0, x1 = width - 1;
    std::vector<DiscCoverage> out;
    for (int y = y0; y <= y1; ++y)
        for (int xs = x0; xs <= x1; ++xs) {
            const int x = ((xs % width) + width) % width;
            double inside = 0.0, seen = 0.0, total = 0.0;
            for (int j = 0; j < kSub; ++j) {
                const double sy = y + (j + 0.5) / kSub;
                const double w = std::sin(M_PI * sy / height);
                for (int i = 0; i < kSub; ++i) {
                    const glm::dvec3 d = probeDirection(x + (i + 0.5) / kSub, sy, width, height);
                    total += w;
                    if (glm::dot(d, sun) >= cosDisc) {
                        inside += w;
                        if (d.z > 0.0) seen += w;
                    }
                }
            }
            if (inside > 0.0) out.push_back({x, y, inside / total, seen / total});
        }
    return out;
}

}  // namespace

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
    Image img(width, height, 3);
    // Directions factor into a row part (θ) and a column part (φ): compute each once.
    std::vector<double> cosPhi(static_cast<std::size_t>(width)), sinPhi(static_cast<std::size_t>(width));
    for (int x = 0; x < width; ++x) {
        const double phi = 2.0 * M_PI * ((x + 0.5) / width - 0.5);
        cosPhi[x] = std::cos(phi), sinPhi[x] = std::sin(phi);
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y) {
            const double theta = M_PI * (y + 0.5) / height, sinT = std::sin(theta), cosT = std::cos(theta);
            if (cosT <= 0.0) {
                for (int x = 0; x < width; ++x)
                    for (int c = 0; c < 3; ++c) img.at(x, y, c) = float(0.05 * p.skyZenithRadiance);  // ground
                continue;
            }
            const double gradation = 1 + A * std::exp(B / std::max(cosT, 0.01));  // Perez's θ factor
            for (int x = 0; x < width; ++x) {
                const glm::dvec3 d(-sinT * cosPhi[x], sinT * sinPhi[x], cosT);
                const double cosGamma = std::clamp(d.x * sun.x + d.y * sun.y + d.z * sun.z, -1.0, 1.0);
                const double gamma = std::acos(cosGamma);
                const double Y = p.skyZenithRadiance * gradation * (1 + C * std::exp(D * gamma) + E * cosGamma * cosGamma) / zenithNorm;
                // Bluer overhead, whiter toward the horizon and the sun.
                const double white = std::clamp(1.0 - d.z + 0.5 * std::max(0.0, cosGamma), 0.0, 1.0);
                img.at(x, y, 0) = float(Y * (0.55 + 0.45 * white));
                img.at(x, y, 1) = float(Y * (0.75 + 0.25 * white));
                img.at(x, y, 2) = float(Y);
            }
        }
    });
    // The sun disc by its covered fraction of each pixel, not by pixel centres: a disc of one or
    // two pixels would otherwise gain or lose power as it moves. The fractions are then scaled
    // so that the disc's power (Σ radiance × pixel solid angle, as probeIntegral sums it) is
    // exactly sunRadiance × 2π(1 − cos r), less the part the ground hides.
    const double radius = p.sunRadiusDegrees * M_PI / 180.0;
    const double discSolidAngle = 2.0 * M_PI * (1.0 - std::cos(radius));
    const std::vector<DiscCoverage> cover = sunDiscCoverage(width, height, sun, radius);
    double sampled = 0.0;
    for (const DiscCoverage& c : cover) sampled += c.all * pixelSolidAngle(c.y, width, height);
    if (sampled > 0.0) {
        const double scale = discSolidAngle / sampled;
        for (const DiscCoverage& c : cover) {
            const double sunPart = p.sunRadiance * c.visible * scale;
            for (int ch = 0; ch < 3; ++ch) {
                float& v = img.at(c.x, c.y, ch);
                v = float(v * (1.0 - c.visible) + sunPart);
            }
        }
    } else if (sun.z > 0.0 && discSolidAngle > 0.0) {
        // A disc finer than the sampling grid: its power goes to the pixel holding its centre.
        const int sx = std::clamp(int(std::floor(width * (p.sunAzimuth / 360.0 + 0.5))), 0, width - 1);
        const int sy = std::clamp(int(std::floor(height * (0.5 - p.sunElevation / 180.0))), 0, height - 1);
        const float boost = float(p.sunRadiance * discSolidAngle / pixelSolidAngle(sy, width, height));
        for (int c = 0; c < 3; ++c) img.at(sx, sy, c) += boost;
    }
    return img;
}

}  // namespace relievo
