// Panoramic formats and transforms (ALGORITHMS.md §6 "Panoramic formats"); conventions in the header.
#include "core/probe/Panorama.hpp"

#include "core/Error.hpp"
#include "core/lighting/Probe.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <glm/mat3x3.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace relievo {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Face {
    glm::dvec3 c, r, d;  // centre, image right, image down
};
// +X, −X, +Y, −Y, +Z, −Z (the Faces order).
const std::array<Face, 6> kFaces = {{
    {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}},
    {{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}},
    {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
    {{0, -1, 0}, {-1, 0, 0}, {0, 0, -1}},
    {{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}},
    {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
}};
// The back face (+X) in the vertical cross, turned by 180°.
const Face kCrossBack = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
// Cross cell (column, row) of each face.
constexpr int kCrossCell[6][2] = {{1, 3}, {1, 1}, {2, 1}, {0, 1}, {1, 0}, {1, 2}};

const Face& faceOf(PanoramaFormat f, int i) { return (f == PanoramaFormat::Cross && i == 0) ? kCrossBack : kFaces[std::size_t(i)]; }
int faceSize(PanoramaFormat f, int w, int h) { return f == PanoramaFormat::Cross ? w / 3 : h; }
// Top-left pixel of face i.
glm::ivec2 faceOrigin(PanoramaFormat f, int i, int n) {
    if (f == PanoramaFormat::Cross) return {kCrossCell[i][0] * n, kCrossCell[i][1] * n};
    return {i * n, 0};
}

int majorFace(const glm::dvec3& d) {
    const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
    if (ax >= ay && ax >= az) return d.x >= 0 ? 0 : 1;
    if (ay >= az) return d.y >= 0 ? 2 : 3;
    return d.z >= 0 ? 4 : 5;
}

BallCircle inscribed(int w, int h) { return {0.5 * w, 0.5 * h, 0.5 * std::min(w, h)}; }

glm::dvec3 invalid(bool* valid) {
    if (valid) *valid = false;
    return {0.0, 0.0, 0.0};
}

glm::dvec3 angularDirection(double x, double y, int w, int h, bool* valid) {
    const BallCircle c = inscribed(w, h);
    const double u = (x - c.cx) / c.radius, v = (c.cy - y) / c.radius;
    const double rho = std::sqrt(u * u + v * v);
    if (!(rho <= 1.0)) return invalid(valid);
    if (valid) *valid = true;
    if (rho < 1e-300) return {-1.0, 0.0, 0.0};
    const double a = kPi * rho, s = std::sin(a) / rho;
    return {-std::cos(a), s * u, s * v};
}

std::optional<glm::dvec2> angularCoordinate(const glm::dvec3& dir, int w, int h) {
    const BallCircle c = inscribed(w, h);
    const double t = std::hypot(dir.y, dir.z);
    const double alpha = std::atan2(t, -dir.x);
    const double rho = alpha / kPi;
    double u = rho, v = 0.0;
    if (t > 0.0) {
        u = rho * dir.y / t;
        v = rho * dir.z / t;
    }
    return glm::dvec2(c.cx + u * c.radius, c.cy - v * c.radius);
}

std::optional<glm::dvec2> latlongCoordinate(const glm::dvec3& d, int w, int h) {
    const double theta = std::atan2(std::hypot(d.x, d.y), d.z);
    const double phi = std::atan2(d.y, -d.x);
    return glm::dvec2(w * (phi / (2.0 * kPi) + 0.5), h * theta / kPi);
}

glm::dvec3 cubeDirection(PanoramaFormat f, double x, double y, int w, int h, bool* valid) {
    const int n = faceSize(f, w, h);
    if (n <= 0 || !(x >= 0.0 && x <= w && y >= 0.0 && y <= h)) return invalid(valid);
    const int col = std::clamp(int(std::floor(x / n)), 0, f == PanoramaFormat::Cross ? 2 : 5);
    const int row = std::clamp(int(std::floor(y / n)), 0, f == PanoramaFormat::Cross ? 3 : 0);
    int face = -1;
    if (f == PanoramaFormat::Faces) {
        face = col;
    } else {
        for (int i = 0; i < 6; ++i)
            if (kCrossCell[i][0] == col && kCrossCell[i][1] == row) face = i;
    }
    if (face < 0) return invalid(valid);
    const glm::ivec2 o = faceOrigin(f, face, n);
    const double a = 2.0 * (x - o.x) / n - 1.0, b = 2.0 * (y - o.y) / n - 1.0;
    const Face& F = faceOf(f, face);
    if (valid) *valid = true;
    return glm::normalize(F.c + a * F.r + b * F.d);
}

std::optional<glm::dvec2> cubeCoordinate(PanoramaFormat f, const glm::dvec3& d, int w, int h, int* faceOut = nullptr) {
    const int n = faceSize(f, w, h);
    const int face = majorFace(d);
    const Face& F = faceOf(f, face);
    const double m = glm::dot(d, F.c);
    if (!(m > 0.0)) return std::nullopt;
    const double a = glm::dot(d, F.r) / m, b = glm::dot(d, F.d) / m;
    const glm::ivec2 o = faceOrigin(f, face, n);
    if (faceOut) *faceOut = face;
    return glm::dvec2(o.x + 0.5 * (a + 1.0) * n, o.y + 0.5 * (b + 1.0) * n);
}

// Bilinear lookups into the input; false when no tap is usable.
struct Lookup {
    const Image& img;
    PanoramaFormat format;
    BallCircle circle;  // discs
    int n = 0;          // cube face size

    bool tapInDisc(int i, int j) const {
        const double dx = i + 0.5 - circle.cx, dy = j + 0.5 - circle.cy;
        return dx * dx + dy * dy <= circle.radius * circle.radius;
    }

    bool operator()(const glm::dvec3& dir, double* acc) const {
        const int C = img.channels;
        if (format == PanoramaFormat::LatLong) {
            const glm::dvec2 p = *latlongCoordinate(dir, img.width, img.height);
            const double fx = p.x - 0.5, fy = p.y - 0.5;
            const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
            const double tx = fx - x0, ty = fy - y0;
            const int W = img.width, H = img.height;
            const int xa = ((x0 % W) + W) % W, xb = (xa + 1) % W;
            const int ya = std::clamp(y0, 0, H - 1), yb = std::clamp(y0 + 1, 0, H - 1);
            const double w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
            for (int c = 0; c < C; ++c)
                acc[c] += w00 * img.at(xa, ya, c) + w10 * img.at(xb, ya, c) + w01 * img.at(xa, yb, c) + w11 * img.at(xb, yb, c);
            return true;
        }
        if (format == PanoramaFormat::Ball || format == PanoramaFormat::Angular) {
            const auto q = format == PanoramaFormat::Ball ? ballCoordinate(circle, dir)
                                                          : angularCoordinate(dir, img.width, img.height);
            if (!q) return false;
            const double ux = q->x - circle.cx, uy = q->y - circle.cy;
            if (ux * ux + uy * uy > circle.radius * circle.radius * (1.0 + 1e-12)) return false;
            const double fx = q->x - 0.5, fy = q->y - 0.5;
            const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
            const double tx = fx - x0, ty = fy - y0;
            double wsum = 0.0, tmp[64] = {};
            std::vector<double> big;
            double* t = tmp;
            if (C > 64) {
                big.assign(std::size_t(C), 0.0);
                t = big.data();
            }
            for (int dj = 0; dj < 2; ++dj)
                for (int di = 0; di < 2; ++di) {
                    const int i = x0 + di, j = y0 + dj;
                    if (i < 0 || j < 0 || i >= img.width || j >= img.height || !tapInDisc(i, j)) continue;
                    const double wgt = (di ? tx : 1 - tx) * (dj ? ty : 1 - ty);
                    if (wgt <= 0.0) continue;
                    wsum += wgt;
                    for (int c = 0; c < C; ++c) t[c] += wgt * img.at(i, j, c);
                }
            if (!(wsum > 1e-9)) return false;
            for (int c = 0; c < C; ++c) acc[c] += t[c] / wsum;
            return true;
        }
        // Cube: clamp within the face.
        int face = 0;
        const auto q = cubeCoordinate(format, dir, img.width, img.height, &face);
        if (!q) return false;
        const glm::ivec2 o = faceOrigin(format, face, n);
        const double fx = q->x - 0.5, fy = q->y - 0.5;
        const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
        const double tx = fx - x0, ty = fy - y0;
        const int xa = std::clamp(x0, o.x, o.x + n - 1), xb = std::clamp(x0 + 1, o.x, o.x + n - 1);
        const int ya = std::clamp(y0, o.y, o.y + n - 1), yb = std::clamp(y0 + 1, o.y, o.y + n - 1);
        const double w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
        for (int c = 0; c < C; ++c)
            acc[c] += w00 * img.at(xa, ya, c) + w10 * img.at(xb, ya, c) + w01 * img.at(xa, yb, c) + w11 * img.at(xb, yb, c);
        return true;
    }
};

std::string sizeText(int w, int h) { return std::to_string(w) + "×" + std::to_string(h); }

void checkCircle(const BallCircle& c, int w, int h) {
    const bool finite = std::isfinite(c.cx) && std::isfinite(c.cy) && std::isfinite(c.radius);
    if (!finite || !(c.radius > 0.0))
        throw Error("ball circle: the radius must be positive (got " + std::to_string(c.radius) + ")");
    constexpr double tol = 1.0;
    if (c.cx - c.radius < -tol || c.cy - c.radius < -tol || c.cx + c.radius > w + tol || c.cy + c.radius > h + tol)
        throw Error("ball circle (centre " + std::to_string(c.cx) + ", " + std::to_string(c.cy) + ", radius " +
                    std::to_string(c.radius) + ") lies outside the " + sizeText(w, h) + " image");
}

void checkInput(const Image& in, PanoramaFormat f, const std::optional<BallCircle>& circle) {
    const std::string name = panoramaFormatName(f);
    if (in.width <= 0 || in.height <= 0 || in.channels <= 0 ||
        in.pixels.size() != std::size_t(in.width) * std::size_t(in.height) * std::size_t(in.channels))
        throw Error(name + " input: empty or malformed image");
    const int w = in.width, h = in.height;
    switch (f) {
        case PanoramaFormat::LatLong:
            if (w != 2 * h) throw Error("latlong input is " + sizeText(w, h) + ": a latitude-longitude map must be 2:1");
            break;
        case PanoramaFormat::Cross:
            if (w % 3 != 0 || 4 * w != 3 * h)
                throw Error("cross input is " + sizeText(w, h) + ": a vertical cross must be 3:4 (3N×4N)");
            break;
        case PanoramaFormat::Faces:
            if (w != 6 * h) throw Error("faces input is " + sizeText(w, h) + ": six faces side by side must be 6:1 (6N×N)");
            break;
        case PanoramaFormat::Angular:
            if (w != h) throw Error("angular input is " + sizeText(w, h) + ": an angular map must be square");
            break;
        case PanoramaFormat::Ball:
            if (circle)
                checkCircle(*circle, w, h);
            else if (w != h)
                throw Error("ball input is " + sizeText(w, h) + ": a mirrored-ball image must be square (cropped to the ball) unless a circle is given");
            break;
    }
}

int equivalentHeight(const Image& in, PanoramaFormat f, const BallCircle& circle) {
    switch (f) {
        case PanoramaFormat::LatLong: return in.height;
        case PanoramaFormat::Ball: return std::max(1, int(std::lround(circle.radius)));
        case PanoramaFormat::Angular: return std::max(1, in.width / 2);
        case PanoramaFormat::Cross: return 2 * (in.width / 3);
        case PanoramaFormat::Faces: return 2 * in.height;
    }
    return in.height;
}

// Output size from the options; throws for sizes that do not fit the format.
glm::ivec2 outputSize(PanoramaFormat to, int w, int h, int he) {
    const std::string name = panoramaFormatName(to);
    if (w < 0 || h < 0) throw Error(name + " output: negative size " + sizeText(w, h));
    // aspect aw : ah, with a unit (face size) for cubes.
    int aw = 1, ah = 1;
    switch (to) {
        case PanoramaFormat::LatLong: aw = 2; ah = 1; break;
        case PanoramaFormat::Ball:
        case PanoramaFormat::Angular: aw = 1; ah = 1; break;
        case PanoramaFormat::Cross: aw = 3; ah = 4; break;
        case PanoramaFormat::Faces: aw = 6; ah = 1; break;
    }
    if (w == 0 && h == 0) {
        switch (to) {
            case PanoramaFormat::LatLong: return {2 * he, he};
            case PanoramaFormat::Ball:
            case PanoramaFormat::Angular: return {2 * he, 2 * he};
            case PanoramaFormat::Cross: { const int n = std::max(1, he / 2); return {3 * n, 4 * n}; }
            case PanoramaFormat::Faces: { const int n = std::max(1, he / 2); return {6 * n, n}; }
        }
    }
    if (w == 0) {
        if (h % ah != 0) throw Error(name + " output: height " + std::to_string(h) + " is not a multiple of " + std::to_string(ah));
        w = h / ah * aw;
    } else if (h == 0) {
        if (w % aw != 0) throw Error(name + " output: width " + std::to_string(w) + " is not a multiple of " + std::to_string(aw));
        h = w / aw * ah;
    }
    if (w % aw != 0 || h % ah != 0 || w / aw != h / ah)
        throw Error(name + " output: " + sizeText(w, h) + " is not " + std::to_string(aw) + ":" + std::to_string(ah));
    if (std::int64_t(w) * h > (std::int64_t(1) << 28)) throw Error(name + " output: " + sizeText(w, h) + " is too large");
    return {w, h};
}

double luminanceOf(const Image& img, int x, int y) {
    if (img.channels >= 3) return 0.2125 * img.at(x, y, 0) + 0.7154 * img.at(x, y, 1) + 0.0721 * img.at(x, y, 2);
    return img.at(x, y, 0);
}

struct Circle3 {
    double cx, cy, r;
};

bool circleThrough(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, Circle3& out) {
    const double d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    if (std::abs(d) < 1e-9) return false;
    const double a2 = a.x * a.x + a.y * a.y, b2 = b.x * b.x + b.y * b.y, c2 = c.x * c.x + c.y * c.y;
    out.cx = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
    out.cy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
    out.r = std::hypot(a.x - out.cx, a.y - out.cy);
    return true;
}

}  // namespace

std::string panoramaFormatName(PanoramaFormat f) {
    switch (f) {
        case PanoramaFormat::Ball: return "ball";
        case PanoramaFormat::Angular: return "angular";
        case PanoramaFormat::LatLong: return "latlong";
        case PanoramaFormat::Cross: return "cross";
        case PanoramaFormat::Faces: return "faces";
    }
    return "?";
}

PanoramaFormat panoramaFormatFromName(const std::string& name) {
    for (PanoramaFormat f : {PanoramaFormat::Ball, PanoramaFormat::Angular, PanoramaFormat::LatLong, PanoramaFormat::Cross,
                             PanoramaFormat::Faces})
        if (panoramaFormatName(f) == name) return f;
    throw Error("unknown panorama format \"" + name + "\" (use ball, angular, latlong, cross or faces)");
}

glm::dvec3 ballDirection(const BallCircle& circle, double x, double y, bool* valid) {
    const double u = (x - circle.cx) / circle.radius, v = (circle.cy - y) / circle.radius;
    const double q = u * u + v * v;
    if (!(q <= 1.0)) return invalid(valid);
    if (valid) *valid = true;
    const double s = std::sqrt(1.0 - q);
    // Camera frame D_c = (2su, 2sv, 2s² − 1); probe = (z_c, x_c, y_c).
    return {2.0 * s * s - 1.0, 2.0 * s * u, 2.0 * s * v};
}

std::optional<glm::dvec2> ballCoordinate(const BallCircle& circle, const glm::dvec3& dir) {
    const double len = glm::length(dir);
    if (!(len > 0.0)) return std::nullopt;
    const glm::dvec3 d = dir / len;
    glm::dvec3 n(d.y, d.z, d.x + 1.0);  // D_c − (0, 0, −1): the normal's direction
    const double nl = glm::length(n);
    if (!(nl > 1e-12)) return std::nullopt;
    n /= nl;
    return glm::dvec2(circle.cx + n.x * circle.radius, circle.cy - n.y * circle.radius);
}

glm::dvec3 panoramaDirection(PanoramaFormat f, double x, double y, int w, int h, bool* valid) {
    if (w <= 0 || h <= 0) return invalid(valid);
    switch (f) {
        case PanoramaFormat::Ball: return ballDirection(inscribed(w, h), x, y, valid);
        case PanoramaFormat::Angular: return angularDirection(x, y, w, h, valid);
        case PanoramaFormat::LatLong:
            if (!(x >= 0.0 && x <= w && y >= 0.0 && y <= h)) return invalid(valid);
            if (valid) *valid = true;
            return probeDirection(x, y, w, h);
        case PanoramaFormat::Cross:
        case PanoramaFormat::Faces: return cubeDirection(f, x, y, w, h, valid);
    }
    return invalid(valid);
}

std::optional<glm::dvec2> panoramaCoordinate(PanoramaFormat f, const glm::dvec3& dir, int w, int h) {
    if (w <= 0 || h <= 0) return std::nullopt;
    const double len = glm::length(dir);
    if (!(len > 0.0)) return std::nullopt;
    const glm::dvec3 d = dir / len;
    switch (f) {
        case PanoramaFormat::Ball: return ballCoordinate(inscribed(w, h), d);
        case PanoramaFormat::Angular: return angularCoordinate(d, w, h);
        case PanoramaFormat::LatLong: return latlongCoordinate(d, w, h);
        case PanoramaFormat::Cross:
        case PanoramaFormat::Faces: return cubeCoordinate(f, d, w, h);
    }
    return std::nullopt;
}

Image convertPanorama(const Image& in, PanoramaFormat from, PanoramaFormat to, const PanoramaOptions& options,
                      Progress* progress) {
    if (options.supersample < 1)
        throw Error("panorama conversion: supersample must be at least 1 (got " + std::to_string(options.supersample) + ")");
    if (options.supersample > 64)
        throw Error("panorama conversion: supersample " + std::to_string(options.supersample) + " is too large (at most 64)");
    checkInput(in, from, options.circle);
    const BallCircle circle = (from == PanoramaFormat::Ball && options.circle) ? *options.circle : inscribed(in.width, in.height);
    const glm::ivec2 size = outputSize(to, options.width, options.height, equivalentHeight(in, from, circle));
    const int W = size.x, H = size.y, C = in.channels, ss = options.supersample;
    const Lookup lookup{in, from, circle, faceSize(from, in.width, in.height)};
    const glm::dmat3 Rt = glm::transpose(options.rotation);
    Image out(W, H, C, 0.0f);

    const int block = std::max(1, H / 64);
    for (int y0 = 0; y0 < H; y0 += block) {
        step(progress, double(y0) / H);
        const int y1 = std::min(H, y0 + block);
        tbb::parallel_for(tbb::blocked_range<int>(y0, y1), [&](const tbb::blocked_range<int>& rows) {
            std::vector<double> acc(static_cast<std::size_t>(C));
            for (int y = rows.begin(); y != rows.end(); ++y)
                for (int x = 0; x < W; ++x) {
                    std::fill(acc.begin(), acc.end(), 0.0);
                    int count = 0;
                    for (int j = 0; j < ss; ++j)
                        for (int i = 0; i < ss; ++i) {
                            bool ok = false;
                            const glm::dvec3 d = panoramaDirection(to, x + (i + 0.5) / ss, y + (j + 0.5) / ss, W, H, &ok);
                            if (!ok) continue;
                            if (lookup(Rt * d, acc.data())) ++count;
                        }
                    if (count == 0) continue;
                    for (int c = 0; c < C; ++c) out.at(x, y, c) = float(acc[std::size_t(c)] / count);
                }
        });
    }
    step(progress, 1.0);
    return out;
}

Image renderMirrorBall(const Image& latlong, int size, const glm::dmat3& R, int supersample) {
    checkInput(latlong, PanoramaFormat::LatLong, std::nullopt);
    if (size < 1 || size > 16384) throw Error("mirrored-ball render: size " + std::to_string(size) + " must be 1 to 16384");
    if (supersample < 1 || supersample > 64)
        throw Error("mirrored-ball render: supersample " + std::to_string(supersample) + " must be 1 to 64");
    const int C = latlong.channels, ss = supersample;
    const BallCircle circle = inscribed(size, size);
    const Lookup lookup{latlong, PanoramaFormat::LatLong, circle, 0};
    Image out(size, size, C, 0.0f);
    tbb::parallel_for(tbb::blocked_range<int>(0, size), [&](const tbb::blocked_range<int>& rows) {
        std::vector<double> acc(static_cast<std::size_t>(C));
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < size; ++x) {
                std::fill(acc.begin(), acc.end(), 0.0);
                for (int j = 0; j < ss; ++j)
                    for (int i = 0; i < ss; ++i) {
                        bool ok = false;
                        const glm::dvec3 d = ballDirection(circle, x + (i + 0.5) / ss, y + (j + 0.5) / ss, &ok);
                        if (ok) lookup(R * d, acc.data());
                    }
                for (int c = 0; c < C; ++c) out.at(x, y, c) = float(acc[std::size_t(c)] / (ss * ss));
            }
    });
    return out;
}

BallCircle fitBallCircle(const Image& photo) {
    const int w = photo.width, h = photo.height;
    if (w < 8 || h < 8 || photo.channels < 1 || photo.pixels.size() != std::size_t(w) * h * photo.channels)
        throw Error("ball circle fit: the photo is empty or smaller than 8×8");
    // Tone-mapped luminance L = Y / (Y + mean).
    std::vector<double> L(std::size_t(w) * h);
    double mean = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double Y = luminanceOf(photo, x, y);
            const double v = std::isfinite(Y) ? std::max(0.0, Y) : 0.0;
            L[std::size_t(y) * w + x] = v;
            mean += v;
        }
    mean /= double(w) * h;
    if (!(mean > 0.0)) throw Error("ball circle fit: the photo is black");
    for (double& v : L) v = v / (v + mean);
    auto at = [&](int x, int y) { return L[std::size_t(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)]; };
    // Sobel gradients.
    std::vector<double> gx(L.size()), gy(L.size()), g(L.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double sx = (at(x + 1, y - 1) + 2 * at(x + 1, y) + at(x + 1, y + 1)) - (at(x - 1, y - 1) + 2 * at(x - 1, y) + at(x - 1, y + 1));
            const double sy = (at(x - 1, y + 1) + 2 * at(x, y + 1) + at(x + 1, y + 1)) - (at(x - 1, y - 1) + 2 * at(x, y - 1) + at(x + 1, y - 1));
            const std::size_t k = std::size_t(y) * w + x;
            gx[k] = sx / 8;
            gy[k] = sy / 8;
            g[k] = std::hypot(sx, sy) / 8;
        }
    std::vector<double> sorted = g;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double gmax = *std::max_element(g.begin(), g.end());
    const double threshold = std::max(4.0 * median, 0.05 * gmax);
    if (!(gmax > 0.0)) throw Error("ball circle fit: the photo has no edges");
    auto G = [&](int x, int y) { return (x < 0 || y < 0 || x >= w || y >= h) ? 0.0 : g[std::size_t(y) * w + x]; };
    struct Edge {
        glm::dvec2 p, n;
        double g;
    };
    std::vector<Edge> edges;
    for (int y = 1; y < h - 1; ++y)
        for (int x = 1; x < w - 1; ++x) {
            const std::size_t k = std::size_t(y) * w + x;
            const double g0 = g[k];
            if (g0 < threshold) continue;
            const double ang = std::atan2(gy[k], gx[k]);
            const int q = int(std::lround(ang / (kPi / 4))) & 3;  // 0: x, 1: diagonal, 2: y, 3: anti-diagonal
            static constexpr int steps[4][2] = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}};
            const int dx = steps[q][0], dy = steps[q][1];
            const double gm = G(x - dx, y - dy), gp = G(x + dx, y + dy);
            if (g0 < gm || g0 < gp || (g0 == gm && g0 == gp)) continue;
            const double den = gm - 2 * g0 + gp;
            const double off = den < 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
            edges.push_back({{x + 0.5 + off * dx, y + 0.5 + off * dy}, glm::dvec2(gx[k], gy[k]) / g0, g0});
        }
    if (edges.size() < 3) throw Error("ball circle fit: no ball edge found in the photo");
    if (edges.size() > 20000) {
        std::nth_element(edges.begin(), edges.begin() + 20000, edges.end(), [](const Edge& a, const Edge& b) { return a.g > b.g; });
        edges.resize(20000);
    }
    // Scoring subset.
    std::mt19937 rng(12345);
    std::vector<std::size_t> score(edges.size());
    for (std::size_t i = 0; i < score.size(); ++i) score[i] = i;
    if (score.size() > 4000) {
        std::shuffle(score.begin(), score.end(), rng);
        score.resize(4000);
    }
    const double minR = 0.05 * std::min(w, h), slack = 2.0;
    auto isInlier = [&](const Edge& e, const Circle3& c, double tol) {
        const glm::dvec2 v = e.p - glm::dvec2(c.cx, c.cy);
        const double d = glm::length(v);
        if (!(d > 0.0) || std::abs(d - c.r) > tol) return false;
        return std::abs(glm::dot(v / d, e.n)) > 0.9;
    };
    std::uniform_int_distribution<std::size_t> pick(0, edges.size() - 1);
    Circle3 best{0, 0, 0};
    std::size_t bestCount = 0;
    for (int it = 0; it < 3000; ++it) {
        Circle3 c{};
        if (!circleThrough(edges[pick(rng)].p, edges[pick(rng)].p, edges[pick(rng)].p, c)) continue;
        if (c.r < minR || c.cx - c.r < -slack || c.cy - c.r < -slack || c.cx + c.r > w + slack || c.cy + c.r > h + slack) continue;
        std::size_t count = 0;
        for (std::size_t i : score)
            if (isInlier(edges[i], c, 1.5)) ++count;
        if (count > bestCount) {
            bestCount = count;
            best = c;
        }
    }
    if (bestCount < 10) throw Error("ball circle fit: no circular ball edge found in the photo");
    // Geometric least squares (Gauss–Newton) on the inliers, re-selected with a tightening tolerance.
    std::size_t used = 0;
    for (double tol : {1.5, 1.0, 1.0, 0.75}) {
        std::vector<const Edge*> in;
        for (const Edge& e : edges)
            if (isInlier(e, best, tol)) in.push_back(&e);
        if (in.size() < 10) break;
        used = in.size();
        for (int gn = 0; gn < 8; ++gn) {
            double A[3][3] = {}, b[3] = {};
            for (const Edge* e : in) {
                const double dx = e->p.x - best.cx, dy = e->p.y - best.cy, d = std::hypot(dx, dy);
                if (!(d > 0)) continue;
                const double J[3] = {-dx / d, -dy / d, -1.0}, r = d - best.r;
                for (int a = 0; a < 3; ++a) {
                    b[a] -= J[a] * r;
                    for (int c = 0; c < 3; ++c) A[a][c] += J[a] * J[c];
                }
            }
            const glm::dmat3 M(A[0][0], A[1][0], A[2][0], A[0][1], A[1][1], A[2][1], A[0][2], A[1][2], A[2][2]);
            const double det = glm::determinant(M);
            if (!(std::abs(det) > 1e-12)) break;
            const glm::dvec3 delta = glm::inverse(M) * glm::dvec3(b[0], b[1], b[2]);
            best.cx += delta.x;
            best.cy += delta.y;
            best.r += delta.z;
            if (glm::length(delta) < 1e-6) break;
        }
    }
    if (used < 10 || !(best.r > 0)) throw Error("ball circle fit: the ball edge is too weak to fit");
    return {best.cx, best.cy, best.r};
}

}  // namespace relievo
