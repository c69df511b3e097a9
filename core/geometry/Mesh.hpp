#pragma once
// The macrostructure of a whole model (issue 11): an indexed triangle mesh whose uv address the
// colour and depth maps (docs/CONVENTIONS.md: uv (0,0) is the bottom-left of an image as viewed),
// with a tangent frame per vertex for the relief shaders. Geometry images (GeometryImage.hpp)
// and imported textured meshes (MeshImport.hpp) both produce one; the plane is a two-triangle
// mesh of the same kind.
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace relievo {

struct Mesh {
    std::vector<glm::vec3> positions;  // world units
    std::vector<glm::vec2> uvs;        // one per position
    // Filled by computeTangentFrames() (or kept from the file for normals): unit vectors.
    std::vector<glm::vec3> normals;
    // xyz: unit tangent along +u, orthogonal to the normal; w = ±1, the handedness: the
    // bitangent (along +v) is w · cross(normal, tangent). w = −1 where the uv are mirrored.
    std::vector<glm::vec4> tangents;
    // World units per uv unit at each vertex (docs/ALGORITHMS.md §7 states the rule): the
    // depth scale s of the plane (in plane widths = uv units) becomes s · uvToWorld here.
    std::vector<float> uvToWorld;
    // The surface's curvature at each vertex (docs/ALGORITHMS.md §7, "Curved rays"): the shape
    // operator K in the vertex's (tangent, bitangent) frame, dN = K·dP for the outward normal,
    // stored as (K_tt, K_tb, K_bb) in 1 / world units (1/R along the curve of a cylinder of
    // radius R). Filled by computeTangentFrames(); empty reads as flat.
    std::vector<glm::vec3> curvatures;
    std::vector<std::uint32_t> indices;  // three per triangle

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return indices.size() / 3; }
    bool empty() const { return indices.empty(); }
};

// What building or importing a mesh reports beside it (shown in the Model panel and by the CLI).
struct MeshStats {
    std::size_t triangles = 0;
    std::size_t gridTriangles = 0;   // the uniform grid's count before adaptive sampling (0 if n/a)
    std::size_t holePixels = 0;      // geometry images: invalid pixels
    std::size_t droppedTriangles = 0;  // triangles left out because they touch a hole (or are degenerate)
    std::vector<std::string> warnings;
};

}  // namespace relievo
