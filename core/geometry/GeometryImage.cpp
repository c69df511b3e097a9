#include "core/geometry/GeometryImage.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

namespace relievo {

namespace {

std::string sizeText(int w, int h) { return std::to_string(w) + "×" + std::to_string(h); }

std::string formatLabel(const std::string& formatName, int bits) {
    std::string f = formatName.empty() ? std::string("integer") : formatName;
    if (f == "openexr") f = "exr";
    std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return char(std::toupper(c)); });
    return (bits > 0 ? std::to_string(bits) + "-bit " : std::string()) + f;
}

// The pixel positions along one side: 0, k, 2k, … and the last one.
std::vector<int> samplePositions(int size, int k) {
    std::vector<int> out;
    for (int x = 0; x < size; x += k) out.push_back(x);
    if (out.back() != size - 1) out.push_back(size - 1);
    return out;
}

// dP along +index at pixel `c` of a line of pixels, from valid neighbours only: central where both
// neighbours are valid, else second-order one-sided, else first-order; zero when both are holes.
template <class Valid, class Pos>
glm::vec3 lineDerivative(int c, int size, Valid valid, Pos pos) {
    const bool m1 = c - 1 >= 0 && valid(c - 1), p1 = c + 1 < size && valid(c + 1);
    const glm::dvec3 p0(pos(c));
    if (m1 && p1) return glm::vec3((glm::dvec3(pos(c + 1)) - glm::dvec3(pos(c - 1))) * 0.5);
    const bool m2 = m1 && c - 2 >= 0 && valid(c - 2), p2 = p1 && c + 2 < size && valid(c + 2);
    if (p2) return glm::vec3((-3.0 * p0 + 4.0 * glm::dvec3(pos(c + 1)) - glm::dvec3(pos(c + 2))) * 0.5);
    if (m2) return glm::vec3((3.0 * p0 - 4.0 * glm::dvec3(pos(c - 1)) + glm::dvec3(pos(c - 2))) * 0.5);
    if (p1) return glm::vec3(glm::dvec3(pos(c + 1)) - p0);
    if (m1) return glm::vec3(p0 - glm::dvec3(pos(c - 1)));
    return glm::vec3(0.0f);
}

// Normal at pixel (i, j): cross(∂P/∂u, ∂P/∂v) normalised; v grows upwards, i.e. against j.
glm::vec3 pixelNormal(const GeometryImage& g, int i, int j) {
    const glm::vec3 du = lineDerivative(
        i, g.width, [&](int x) { return g.isValid(x, j); }, [&](int x) { return g.at(x, j); });
    const glm::vec3 dj = lineDerivative(
        j, g.height, [&](int y) { return g.isValid(i, y); }, [&](int y) { return g.at(i, y); });
    const glm::dvec3 n = glm::cross(glm::dvec3(du), -glm::dvec3(dj));
    const double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) return glm::vec3(0.0f);
    return glm::vec3(n / len);
}

}  // namespace

GeometryImage geometryFromImage(const Image& img, const std::string& name, bool isFloat,
                                const std::string& formatName, int bitsPerChannel) {
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0)
        throw Error(quotedPath(name) + ": image has zero size");
    if (!isFloat)
        throw Error(quotedPath(name) + ": a geometry image stores float positions (EXR or float TIFF); this one is " +
                    formatLabel(formatName, bitsPerChannel));
    if (img.channels < 3)
        throw Error(quotedPath(name) + ": has " + std::to_string(img.channels) +
                    (img.channels == 1 ? " channel" : " channels") +
                    "; a geometry image needs 3 (x, y, z as R, G, B) or 4 (with alpha as the validity mask)");
    GeometryImage g;
    g.path = name;
    g.width = img.width;
    g.height = img.height;
    const std::size_t n = std::size_t(img.width) * std::size_t(img.height);
    g.positions.assign(n, glm::vec3(0.0f));
    g.valid.assign(n, 0);
    const bool hasAlpha = img.channels >= 4;
    const std::size_t stride = std::size_t(img.channels);
    std::size_t invalid = 0;
    for (std::size_t p = 0; p < n; ++p) {
        const float* px = img.pixels.data() + p * stride;
        const bool finite = std::isfinite(px[0]) && std::isfinite(px[1]) && std::isfinite(px[2]);
        const bool opaque = !hasAlpha || px[3] > 0.0f;  // false for 0, negative and NaN alpha
        if (finite && opaque) {
            g.positions[p] = glm::vec3(px[0], px[1], px[2]);
            g.valid[p] = 1;
        } else {
            ++invalid;
        }
    }
    g.invalidPixels = invalid;
    if (invalid == n)
        throw Error(quotedPath(name) + ": has no valid pixel (all " + std::to_string(n) +
                    " pixels are NaN, infinite or have alpha 0)");
    return g;
}

GeometryImage loadGeometryImage(const std::string& path, const ImageLimits& limits) {
    ImageInfo info = probeImage(path, limits);
    // Refuse integer files from the header, before decoding any pixel.
    if (!info.isFloat)
        throw Error(quotedPath(path) + ": a geometry image stores float positions (EXR or float TIFF); this one is " +
                    formatLabel(info.formatName, info.bitsPerChannel));
    if (info.channels < 3)
        throw Error(quotedPath(path) + ": has " + std::to_string(info.channels) +
                    (info.channels == 1 ? " channel" : " channels") +
                    "; a geometry image needs 3 (x, y, z as R, G, B) or 4 (with alpha as the validity mask)");
    const Image img = readImage(path, &info, limits);
    GeometryImage g = geometryFromImage(img, path, info.isFloat, info.formatName, info.bitsPerChannel);
    g.info = info;
    return g;
}

int maxTriangleSize(const GeometryImage& geometry) { return std::min(geometry.width, geometry.height) - 1; }

void checkTriangleSize(const GeometryImage& geometry, int k) {
    const int hi = maxTriangleSize(geometry);
    if (hi < 1)
        throw Error(quotedPath(geometry.path) + ": a geometry image needs at least 2×2 pixels; this one is " +
                    sizeText(geometry.width, geometry.height));
    if (k < 1 || k > hi)
        throw Error(quotedPath(geometry.path) + ": triangle size " + std::to_string(k) +
                    " is out of range; it must be 1 to " + std::to_string(hi) + " pixels for this " +
                    sizeText(geometry.width, geometry.height) + " geometry image");
}

Mesh buildGridMesh(const GeometryImage& g, int k, MeshStats* stats) {
    checkTriangleSize(g, k);
    if (g.positions.size() != std::size_t(g.width) * std::size_t(g.height) || g.valid.size() != g.positions.size())
        throw Error(quotedPath(g.path) + ": geometry image arrays do not match its size");
    const std::vector<int> xs = samplePositions(g.width, k), ys = samplePositions(g.height, k);
    const std::size_t nx = xs.size(), ny = ys.size(), ncx = nx - 1, ncy = ny - 1;

    // 1. Per cell: bit 0 = triangle A (BL, BR, TR) kept, bit 1 = triangle B (BL, TR, TL) kept.
    //    A cell with any invalid pixel in its closed pixel rectangle keeps neither.
    std::vector<std::uint8_t> cells(ncx * ncy, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ncy), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> badBefore(std::size_t(g.width) + 1);
        for (std::size_t cy = r.begin(); cy != r.end(); ++cy) {
            const int j0 = ys[cy], j1 = ys[cy + 1];
            badBefore[0] = 0;
            for (int x = 0; x < g.width; ++x) {
                bool bad = false;
                for (int y = j0; y <= j1 && !bad; ++y) bad = !g.isValid(x, y);
                badBefore[std::size_t(x) + 1] = badBefore[std::size_t(x)] + (bad ? 1u : 0u);
            }
            for (std::size_t cx = 0; cx < ncx; ++cx) {
                const int i0 = xs[cx], i1 = xs[cx + 1];
                if (badBefore[std::size_t(i1) + 1] != badBefore[std::size_t(i0)]) continue;
                const glm::vec3 bl = g.at(i0, j1), br = g.at(i1, j1), tr = g.at(i1, j0), tl = g.at(i0, j0);
                std::uint8_t bits = 0;
                if (glm::length(glm::cross(br - bl, tr - bl)) > 0.0f) bits |= 1;
                if (glm::length(glm::cross(tr - bl, tl - bl)) > 0.0f) bits |= 2;
                cells[cy * ncx + cx] = bits;
            }
        }
    });

    // 2. Which grid vertices a kept triangle references; per row counts, then offsets.
    auto cell = [&](std::size_t cx, std::size_t cy) { return cells[cy * ncx + cx]; };
    auto used = [&](std::size_t vx, std::size_t vy) {
        if (vx < ncx && vy < ncy && (cell(vx, vy) & 2)) return true;                   // TL of its cell
        if (vx > 0 && vy < ncy && cell(vx - 1, vy)) return true;                       // TR
        if (vx < ncx && vy > 0 && cell(vx, vy - 1)) return true;                       // BL
        if (vx > 0 && vy > 0 && (cell(vx - 1, vy - 1) & 1)) return true;               // BR
        return false;
    };
    constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> newIndex(nx * ny, none);
    std::vector<std::size_t> rowStart(ny + 1, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ny), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t vy = r.begin(); vy != r.end(); ++vy) {
            std::size_t count = 0;
            for (std::size_t vx = 0; vx < nx; ++vx)
                if (used(vx, vy)) newIndex[vy * nx + vx] = std::uint32_t(count++);
            rowStart[vy + 1] = count;
        }
    });
    for (std::size_t vy = 0; vy < ny; ++vy) rowStart[vy + 1] += rowStart[vy];
    const std::size_t vertexCount = rowStart[ny];

    Mesh mesh;
    mesh.positions.resize(vertexCount);
    mesh.uvs.resize(vertexCount);
    mesh.normals.resize(vertexCount);
    const double invW = 1.0 / double(g.width), invH = 1.0 / double(g.height);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ny), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t vy = r.begin(); vy != r.end(); ++vy)
            for (std::size_t vx = 0; vx < nx; ++vx) {
                std::uint32_t& id = newIndex[vy * nx + vx];
                if (id == none) continue;
                id = std::uint32_t(rowStart[vy] + id);
                const int i = xs[vx], j = ys[vy];
                mesh.positions[id] = g.at(i, j);
                mesh.uvs[id] = glm::vec2(float((i + 0.5) * invW), float(1.0 - (j + 0.5) * invH));
                mesh.normals[id] = pixelNormal(g, i, j);
            }
    });

    // 3. Triangles, per cell row.
    std::vector<std::size_t> triStart(ncy + 1, 0);
    for (std::size_t cy = 0; cy < ncy; ++cy) {
        std::size_t count = 0;
        for (std::size_t cx = 0; cx < ncx; ++cx) {
            const std::uint8_t b = cell(cx, cy);
            count += (b & 1u) + ((b >> 1) & 1u);
        }
        triStart[cy + 1] = triStart[cy] + count;
    }
    const std::size_t triangles = triStart[ncy];
    mesh.indices.resize(triangles * 3);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ncy), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t cy = r.begin(); cy != r.end(); ++cy) {
            std::uint32_t* out = mesh.indices.data() + triStart[cy] * 3;
            for (std::size_t cx = 0; cx < ncx; ++cx) {
                const std::uint8_t b = cell(cx, cy);
                if (!b) continue;
                const std::uint32_t tl = newIndex[cy * nx + cx], tr = newIndex[cy * nx + cx + 1];
                const std::uint32_t bl = newIndex[(cy + 1) * nx + cx], br = newIndex[(cy + 1) * nx + cx + 1];
                if (b & 1) { *out++ = bl; *out++ = br; *out++ = tr; }
                if (b & 2) { *out++ = bl; *out++ = tr; *out++ = tl; }
            }
        }
    });

    if (stats) {
        stats->triangles = triangles;
        stats->gridTriangles = 2 * ncx * ncy;
        stats->holePixels = g.invalidPixels;
        stats->droppedTriangles = stats->gridTriangles - triangles;
        if (triangles == 0)
            stats->warnings.push_back(quotedPath(g.path) + ": no cell at triangle size " + std::to_string(k) +
                                      " is free of holes; the mesh is empty");
    }
    return mesh;
}

void checkSameSize(const GeometryImage& geometry, const std::string& mapPath, int mapWidth, int mapHeight,
                   const std::string& role) {
    if (mapWidth == geometry.width && mapHeight == geometry.height) return;
    throw Error(quotedPath(mapPath) + ": the " + role + " is " + sizeText(mapWidth, mapHeight) +
                " but the geometry image " + quotedPath(geometry.path) + " is " + sizeText(geometry.width, geometry.height) +
                "; the maps must have the geometry image's size (texel (i, j) of each is the same surface point)");
}

void checkSameSize(const GeometryImage& geometry, const ImageInfo& map, const std::string& role) {
    checkSameSize(geometry, map.path, map.width, map.height, role);
}

}  // namespace relievo
