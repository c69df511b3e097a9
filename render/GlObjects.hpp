#pragma once
// Move-only owners of OpenGL object names. Each remembers the GlContext it was made in and
// deletes its name when it is destroyed or reset, but only while that context is current: a GL
// call with no (or another) context current is undefined behaviour, so an owner that outlives
// its context, or dies on a thread without it, forgets its name instead (a leak the driver
// reclaims with the context, never a crash or a deleted stranger).
//
// Render-internal: includes glad, which Qt code must not see. Callers outside render/ hold these
// only through opaque types (Renderer, OffscreenTarget).
#include <glad/gl.h>

#include <utility>

namespace relievo::render {

// The entry points of one context, and how to tell that it is current.
struct GlContext {
    GladGLContext gl{};
    void* (*query)() = nullptr;  // the current context's handle (Renderer's CurrentContextQuery);
                                 // null: the owner guarantees the context is current
    void* handle = nullptr;               // what `query` answered when the context was set up

    // Whether GL objects of this context can be deleted now. Without a query, the contract of
    // Renderer applies: destroy it (or call release()) with its context current.
    bool isCurrent() const {
        if (!gl.DeleteTextures) return false;  // never loaded
        return !query || query() == handle;
    }
};

namespace gl_objects {
// One traits type per kind of object: how to delete n names (DSA creation differs per kind and
// stays at the call site).
struct Texture {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteTextures(1, &n); }
};
struct Buffer {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteBuffers(1, &n); }
};
struct Framebuffer {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteFramebuffers(1, &n); }
};
struct Renderbuffer {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteRenderbuffers(1, &n); }
};
struct Sampler {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteSamplers(1, &n); }
};
struct Program {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteProgram(n); }
};
struct Shader {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteShader(n); }
};
struct VertexArray {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteVertexArrays(1, &n); }
};
struct Query {
    static void destroy(const GladGLContext& gl, GLuint n) { gl.DeleteQueries(1, &n); }
};
}  // namespace gl_objects

template <class Kind>
class GlName {
public:
    GlName() = default;
    // Takes ownership of `name`, made in `context`.
    GlName(const GlContext& context, GLuint name) : context_(&context), name_(name) {}
    ~GlName() { reset(); }
    GlName(const GlName&) = delete;
    GlName& operator=(const GlName&) = delete;
    GlName(GlName&& o) noexcept : context_(o.context_), name_(std::exchange(o.name_, 0)) {}
    GlName& operator=(GlName&& o) noexcept {
        if (this != &o) {
            reset();
            context_ = o.context_;
            name_ = std::exchange(o.name_, 0);
        }
        return *this;
    }

    GLuint get() const { return name_; }
    explicit operator bool() const { return name_ != 0; }

    // Deletes the name now (when the context is current; otherwise forgets it).
    void reset() {
        if (name_ && context_ && context_->isCurrent()) Kind::destroy(context_->gl, name_);
        name_ = 0;
    }

private:
    const GlContext* context_ = nullptr;
    GLuint name_ = 0;
};

using GlTexture = GlName<gl_objects::Texture>;
using GlBuffer = GlName<gl_objects::Buffer>;
using GlFramebuffer = GlName<gl_objects::Framebuffer>;
using GlRenderbuffer = GlName<gl_objects::Renderbuffer>;
using GlSampler = GlName<gl_objects::Sampler>;
using GlProgram = GlName<gl_objects::Program>;
using GlShader = GlName<gl_objects::Shader>;
using GlVertexArray = GlName<gl_objects::VertexArray>;
using GlQuery = GlName<gl_objects::Query>;

// Creation with DSA, each returning an owner.
inline GlTexture createTexture(const GlContext& c, GLenum target) {
    GLuint n = 0;
    c.gl.CreateTextures(target, 1, &n);
    return {c, n};
}
inline GlBuffer createBuffer(const GlContext& c) {
    GLuint n = 0;
    c.gl.CreateBuffers(1, &n);
    return {c, n};
}
inline GlFramebuffer createFramebuffer(const GlContext& c) {
    GLuint n = 0;
    c.gl.CreateFramebuffers(1, &n);
    return {c, n};
}
inline GlRenderbuffer createRenderbuffer(const GlContext& c) {
    GLuint n = 0;
    c.gl.CreateRenderbuffers(1, &n);
    return {c, n};
}
inline GlSampler createSampler(const GlContext& c) {
    GLuint n = 0;
    c.gl.CreateSamplers(1, &n);
    return {c, n};
}
inline GlProgram createProgram(const GlContext& c) { return {c, c.gl.CreateProgram()}; }
inline GlShader createShader(const GlContext& c, GLenum type) { return {c, c.gl.CreateShader(type)}; }
inline GlVertexArray createVertexArray(const GlContext& c) {
    GLuint n = 0;
    c.gl.CreateVertexArrays(1, &n);
    return {c, n};
}
inline GlQuery createQuery(const GlContext& c, GLenum target) {
    GLuint n = 0;
    c.gl.CreateQueries(target, 1, &n);
    return {c, n};
}

}  // namespace relievo::render
