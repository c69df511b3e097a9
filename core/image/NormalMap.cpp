#include "core/image/NormalMap.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <algorithm>
#include <cmath>

namespace relievo {

namespace {
int edge(int i, int n, bool wrap) {
    if (wrap) return ((i % n) + n) % n;
    return std::clamp(i, 0, n - 1);
}
}  // namespace

Image computeNormals(const Image& depth, double s, bool tiling, Progress* progress) {
    const int W = depth.width, H = depth.height;
    Image n(W, H, 3);
    for (int y = 0; y < H; ++y) {
        if ((y & 31) == 0) step(progress, double(y) / H);
        const int yt = edge(y - 1, H, tiling), yb = edge(y + 1, H, tiling);
        for (int x = 0; x < W; ++x) {
            const int xl = edge(x - 1, W, tiling), xr = edge(x + 1, W, tiling);
            auto d = [&](int xx, int yy) { return double(depth.at(xx, yy, 0)); };
            const double tl = d(xl, yt), t = d(x, yt), tr = d(xr, yt);
            const double l = d(xl, y), r = d(xr, y);
            const double bl = d(xl, yb), b = d(x, yb), br = d(xr, yb);
            const double gx = (tr + 2 * r + br) - (tl + 2 * l + bl);
            const double gy = (bl + 2 * b + br) - (tl + 2 * t + tr);
            double nx = s * W * gx / 8.0, ny = -s * W * gy / 8.0, nz = 1.0;
            const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
            n.at(x, y, 0) = float(nx / len);
            n.at(x, y, 1) = float(ny / len);
            n.at(x, y, 2) = float(nz / len);
        }
    }
    step(progress, 1.0);
    return n;
}

Image decodeNormals(const Image& stored, bool storedUnsigned, const std::string& name) {
    if (stored.channels < 3)
        throw Error(quotedPath(name) + ": a normal map needs 3 channels (RGB = xyz), it has " +
                    std::to_string(stored.channels));
    Image n(stored.width, stored.height, 3);
    std::size_t bad = 0;
    for (int y = 0; y < stored.height; ++y)
        for (int x = 0; x < stored.width; ++x) {
            double v[3];
            for (int c = 0; c < 3; ++c) {
                v[c] = stored.at(x, y, c);
                if (storedUnsigned) v[c] = v[c] * 2.0 - 1.0;
            }
            double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            if (!std::isfinite(len) || len < 1e-6) {
                ++bad;
                v[0] = v[1] = 0.0, v[2] = 1.0, len = 1.0;
            }
            for (int c = 0; c < 3; ++c) n.at(x, y, c) = float(v[c] / len);
        }
    if (bad)
        throw Error(quotedPath(name) + ": " + std::to_string(bad) + " normals are zero-length, NaN or infinite");
    return n;
}

Image loadNormalMap(const std::string& path, const ImageLimits& limits) {
    ImageInfo info;
    Image stored = readImage(path, &info, limits);
    return decodeNormals(stored, !info.isFloat, path);
}

Image encodeNormalsUnsigned(const Image& normals) {
    Image out(normals.width, normals.height, 3);
    for (std::size_t i = 0; i < out.pixels.size(); ++i)
        out.pixels[i] = std::clamp(normals.pixels[i] * 0.5f + 0.5f, 0.0f, 1.0f);
    return out;
}

ReliefTexture loadReliefTexture(const std::string& path, const ImageLimits& limits) {
    ImageInfo info;
    Image stored = readImage(path, &info, limits);
    if (stored.channels != 4)
        throw Error(quotedPath(path) + ": a relief texture needs 4 channels (RGB = normal, A = depth), it has " +
                    std::to_string(stored.channels));
    ReliefTexture rt;
    rt.normals = decodeNormals(stored, !info.isFloat, path);
    rt.depth = Image(stored.width, stored.height, 1);
    std::size_t bad = 0;
    for (int y = 0; y < stored.height; ++y)
        for (int x = 0; x < stored.width; ++x) {
            float d = stored.at(x, y, 3);
            if (!std::isfinite(d)) ++bad;
            rt.depth.at(x, y) = std::isfinite(d) ? std::clamp(d, 0.0f, 1.0f) : 0.0f;
        }
    if (bad) throw Error(quotedPath(path) + ": " + std::to_string(bad) + " depth values (alpha) are NaN or infinite");
    return rt;
}

Image packRelief(const Image& normals, const Image& depth, bool unsignedNormals) {
    if (normals.width != depth.width || normals.height != depth.height)
        throw Error("relief texture: normal map and depth map differ in size");
    Image out(depth.width, depth.height, 4);
    for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
            for (int c = 0; c < 3; ++c) {
                float v = normals.at(x, y, c);
                out.at(x, y, c) = unsignedNormals ? v * 0.5f + 0.5f : v;
            }
            out.at(x, y, 3) = depth.at(x, y, 0);
        }
    return out;
}

}  // namespace relievo
