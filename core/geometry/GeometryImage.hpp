#pragma once
// Geometry images (docs/ALGORITHMS.md §7): a float image whose pixels are 3D
// positions (RGB = xyz, optional alpha), sampled into the macrostructure mesh every k pixels.
#include "core/geometry/Mesh.hpp"
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace relievo {

struct GeometryImage {
    std::string path;  // the file (or the name given to geometryFromImage), for messages
    int width = 0;
    int height = 0;
    // Row-major, row 0 at the top (as the file stores it): pixel (i, j) is positions[j * width + i].
    // Invalid pixels hold (0, 0, 0).
    std::vector<glm::vec3> positions;
    // 1 where the pixel is a surface point, 0 for holes: alpha 0 (or below, or NaN) in a 4th
    // channel, or NaN / Inf in any of x, y, z.
    std::vector<std::uint8_t> valid;
    std::size_t invalidPixels = 0;
    ImageInfo info;  // the file's header (empty for geometryFromImage)

    std::size_t index(int i, int j) const { return std::size_t(j) * std::size_t(width) + std::size_t(i); }
    bool isValid(int i, int j) const { return valid[index(i, j)] != 0; }
    const glm::vec3& at(int i, int j) const { return positions[index(i, j)]; }
    // The maps' aspect (height / width), what computeTangentFrames needs for uvToWorld.
    double aspect() const { return width > 0 ? double(height) / double(width) : 1.0; }
};

// Loads a geometry image. Throws Error naming the file when it is unreadable or over `limits`,
// stores integers (8/16-bit PNG, TIFF ...: positions must be float, EXR or float TIFF), has one
// or two channels, or has no valid pixel at all.
GeometryImage loadGeometryImage(const std::string& path, const ImageLimits& limits = {});

// The same for an image in memory (`isFloat` false refuses it as an integer image); `name` is
// used in messages. Channel 3, when present, is alpha.
GeometryImage geometryFromImage(const Image& image, const std::string& name, bool isFloat = true,
                                const std::string& formatName = {}, int bitsPerChannel = 32);

// The largest triangle size a geometry image of this size accepts: min(width, height) − 1
// (at least one cell each way). Sizes from 1 to it are valid.
int maxTriangleSize(const GeometryImage& geometry);

// Throws Error naming the file unless 1 ≤ k ≤ maxTriangleSize(geometry).
void checkTriangleSize(const GeometryImage& geometry, int k);

// The macrostructure mesh at triangle size k (docs/ALGORITHMS.md §7): vertices at pixel
// columns 0, k, 2k, … plus the last column (and the same for rows), two triangles per cell,
// counter-clockwise in uv (u right, v up), so their geometric normal faces cross(∂P/∂u, ∂P/∂v).
// uv = the texel centre of each vertex's pixel. A cell is left out (both its triangles) when any
// pixel of its closed pixel rectangle is invalid; a triangle of zero area is left out too.
// Unreferenced vertices are removed. Normals are filled from the full-resolution position
// differences along u and v (central, second-order one-sided at borders and holes; zero where
// they vanish, which computeTangentFrames then replaces); tangents and uvToWorld are left empty
// for computeTangentFrames(mesh, geometry.aspect()). Throws Error for a bad k.
Mesh buildGridMesh(const GeometryImage& geometry, int triangleSize, MeshStats* stats = nullptr);

// Throws Error naming both files and both sizes when a map (colour, depth …; `role` names it
// in the message, e.g. "colour map") is not the geometry image's size.
void checkSameSize(const GeometryImage& geometry, const ImageInfo& map, const std::string& role);
void checkSameSize(const GeometryImage& geometry, const std::string& mapPath, int mapWidth, int mapHeight,
                   const std::string& role);

}  // namespace relievo
