#pragma once
// The macro mesh on the GPU (docs/ALGORITHMS.md §7): one buffer per vertex attribute, the
// index buffer, and a vertex array that reads them. The relief program draws every
// macrostructure through it, the plane included (a two-triangle mesh). The position and index
// buffers are also bound as shader storage, so that the hits pass and the wireframe can find
// the barycentrics of a fragment in the triangle gl_PrimitiveID names.
#include "core/geometry/Mesh.hpp"
#include "render/GlObjects.hpp"

#include <cstddef>

namespace relievo::render {

// Vertex attribute locations of mesh.vert.
enum MeshAttribute : GLuint {
    PositionAttribute = 0, UvAttribute = 1, NormalAttribute = 2, TangentAttribute = 3, ScaleAttribute = 4, CurvatureAttribute = 5
};

class MeshBuffers {
public:
    // Uploads `mesh` (normals, tangents and uvToWorld must be filled: computeTangentFrames;
    // curvatures may be empty: flat) and
    // points `vao` at it. Throws Error for a mesh without frames or with more indices than GL
    // draws in one call.
    void upload(const GlContext& context, const GlVertexArray& vao, const Mesh& mesh);
    void release();
    bool empty() const { return indexCount_ == 0; }
    std::size_t triangles() const { return std::size_t(indexCount_) / 3; }
    // Binds the storage views and draws every triangle (the vertex array bound by the caller).
    void draw(const GladGLContext& gl) const;

private:
    GlBuffer positions_, uvs_, normals_, tangents_, scales_, curvatures_, indices_;
    GLsizei indexCount_ = 0;
};

}  // namespace relievo::render
