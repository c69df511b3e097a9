#include "render/MeshBuffers.hpp"

#include "core/Error.hpp"
#include "render/ShaderInterface.hpp"

#include <algorithm>
#include <limits>
#include <vector>

namespace relievo::render {

namespace {

template <class T>
GlBuffer makeBuffer(const GlContext& c, const std::vector<T>& data) {
    GlBuffer b = createBuffer(c);
    // A buffer is never empty (GL refuses storage of size 0).
    const T zero{};
    c.gl.NamedBufferStorage(b.get(), GLsizeiptr(std::max<std::size_t>(data.size(), 1) * sizeof(T)),
                            data.empty() ? &zero : data.data(), 0);
    return b;
}

}  // namespace

void MeshBuffers::upload(const GlContext& c, const GlVertexArray& vao, const Mesh& mesh) {
    const std::size_t n = mesh.positions.size();
    if (mesh.uvs.size() != n || mesh.normals.size() != n || mesh.tangents.size() != n || mesh.uvToWorld.size() != n)
        throw Error("renderer: the mesh needs a uv, a normal, a tangent and a scale per vertex");
    if (mesh.indices.size() > std::size_t(std::numeric_limits<GLsizei>::max()))
        throw Error("renderer: the mesh has more indices than one draw call takes");
    release();
    positions_ = makeBuffer(c, mesh.positions);
    uvs_ = makeBuffer(c, mesh.uvs);
    normals_ = makeBuffer(c, mesh.normals);
    tangents_ = makeBuffer(c, mesh.tangents);
    scales_ = makeBuffer(c, mesh.uvToWorld);
    curvatures_ = makeBuffer(c, mesh.curvatures.size() == n ? mesh.curvatures : std::vector<glm::vec3>(n, glm::vec3(0.0f)));
    indices_ = makeBuffer(c, mesh.indices);
    indexCount_ = GLsizei(mesh.indices.size());
    const auto& gl = c.gl;
    const GLuint v = vao.get();
    auto attribute = [&](GLuint location, const GlBuffer& buffer, GLint components, GLsizei stride) {
        gl.VertexArrayVertexBuffer(v, location, buffer.get(), 0, stride);
        gl.VertexArrayAttribFormat(v, location, components, GL_FLOAT, GL_FALSE, 0);
        gl.VertexArrayAttribBinding(v, location, location);
        gl.EnableVertexArrayAttrib(v, location);
    };
    attribute(PositionAttribute, positions_, 3, GLsizei(sizeof(glm::vec3)));
    attribute(UvAttribute, uvs_, 2, GLsizei(sizeof(glm::vec2)));
    attribute(NormalAttribute, normals_, 3, GLsizei(sizeof(glm::vec3)));
    attribute(TangentAttribute, tangents_, 4, GLsizei(sizeof(glm::vec4)));
    attribute(ScaleAttribute, scales_, 1, GLsizei(sizeof(float)));
    attribute(CurvatureAttribute, curvatures_, 3, GLsizei(sizeof(glm::vec3)));
    gl.VertexArrayElementBuffer(v, indices_.get());
}

void MeshBuffers::release() {
    for (GlBuffer* b : {&positions_, &uvs_, &normals_, &tangents_, &scales_, &curvatures_, &indices_}) b->reset();
    indexCount_ = 0;
}

void MeshBuffers::draw(const GladGLContext& gl) const {
    if (!indexCount_) return;
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, meshPositionsBinding, positions_.get());
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, meshIndicesBinding, indices_.get());
    gl.DrawElements(GL_TRIANGLES, indexCount_, GL_UNSIGNED_INT, nullptr);
}

}  // namespace relievo::render
