#include "render/Renderer.hpp"

#include "core/Error.hpp"
#include "core/lighting/LightSet.hpp"
#include "render/Camera.hpp"
#include "render/ShaderLibrary.hpp"

#include <glad/gl.h>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

namespace relievo::render {

namespace {

int methodIndex(Method m) { return int(m); }

std::string methodDefines(Method m) {
    std::string s;
    const char* names[] = {"TEXTURE", "NORMAL",   "PARALLAX", "PARALLAX_LIMITED", "PARALLAX_SLOPE",
                           "PARALLAX_ITERATIVE", "LINEAR", "BINARY", "RELIEF", "INTERVAL",
                           "CONE",    "CONE_SECANT", "CONE_CONSERVATIVE"};
    static_assert(std::size(names) == allMethods.size());
    for (int i = 0; i < int(std::size(names)); ++i) s += "#define METHOD_" + std::string(names[i]) + " " + std::to_string(i) + "\n";
    s += "#define METHOD " + std::to_string(methodIndex(m)) + "\n";
    s += "#define METHOD_SEARCHES " + std::string(methodSearches(m) ? "1" : "0") + "\n";
    return s;
}

// Columns: the world axes in the probe frame (placement and rotation), for GLSL (column-major).
void worldToProbeColumns(const RenderSettings& s, float m[9]) {
    const ProbePlacement pl = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    for (int col = 0; col < 3; ++col) {
        glm::dvec3 e(0.0);
        e[col] = 1.0;
        const glm::dvec3 p = worldToProbe(e, pl, s.probeRotation);
        for (int row = 0; row < 3; ++row) m[col * 3 + row] = float(p[row]);
    }
}

}  // namespace

struct Renderer::Impl {
    GladGLContext gl{};
    bool ready = false;
    GLuint vao = 0;
    GLuint depthTex = 0, normalTex = 0, colorTex = 0;
    GLuint coneTex[2] = {0, 0};  // relaxed, conservative
    GLuint samplerClamp = 0, samplerRepeat = 0, samplerNearest = 0, samplerNearestRepeat = 0;
    bool hasColor = false;
    int sceneW = 0, sceneH = 0;
    // Offscreen HDR target with the ray/hit attachments.
    GLuint fbo = 0, hdrTex = 0, rayTex = 0, hitTex = 0, statsTex = 0, depthRb = 0;
    int fboW = 0, fboH = 0;
    GLuint tonemapProgram = 0;
    std::map<Method, GLuint> programs;
    GLuint timer = 0;
    // Environment lights: an RGBA32F texture n x 2 (row 0 world directions, row 1 powers).
    LightSet lights;
    GLuint lightTex = 0;
    bool lightsDirty = true;
    bool uploadedFloor = true;
    double uploadedRotation = 0.0;
    SH9 sh;
    GLuint envTex = 0;

    GLuint compileShader(GLenum type, const std::string& source, const std::string& name) {
        GLuint sh = gl.CreateShader(type);
        const char* src = source.c_str();
        gl.ShaderSource(sh, 1, &src, nullptr);
        gl.CompileShader(sh);
        GLint ok = 0;
        gl.GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[4096];
            gl.GetShaderInfoLog(sh, sizeof log, nullptr, log);
            gl.DeleteShader(sh);
            throw Error("shader " + name + " did not compile: " + log);
        }
        return sh;
    }

    GLuint link(const std::string& vs, const std::string& fs, const std::string& name) {
        GLuint v = compileShader(GL_VERTEX_SHADER, vs, name + " (vertex)");
        GLuint f = compileShader(GL_FRAGMENT_SHADER, fs, name + " (fragment)");
        GLuint p = gl.CreateProgram();
        gl.AttachShader(p, v);
        gl.AttachShader(p, f);
        gl.LinkProgram(p);
        gl.DeleteShader(v);
        gl.DeleteShader(f);
        GLint ok = 0;
        gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
        if (!ok) {
            char log[4096];
            gl.GetProgramInfoLog(p, sizeof log, nullptr, log);
            gl.DeleteProgram(p);
            throw Error("shader program " + name + " did not link: " + log);
        }
        return p;
    }

    GLuint program(Method m) {
        auto it = programs.find(m);
        if (it != programs.end()) return it->second;
        const std::string header = "#version 450 core\n" + methodDefines(m);
        const std::string vs = header + shaderSource("plane.vert");
        const std::string fs = header + shaderSource("relief_search.glsl") + shaderSource("relief.frag");
        GLuint p = link(vs, fs, std::string(methodName(m)));
        programs[m] = p;
        return p;
    }

    void uploadTexture(GLuint& tex, const Image& img, GLenum internalFormat) {
        if (tex) gl.DeleteTextures(1, &tex);
        gl.CreateTextures(GL_TEXTURE_2D, 1, &tex);
        gl.TextureStorage2D(tex, 1, internalFormat, img.width, img.height);
        const GLenum formats[] = {GL_RED, GL_RED, GL_RG, GL_RGB, GL_RGBA};
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        // Image rows are stored top first; GL's row 0 is v = 0, the bottom.
        const std::size_t rowFloats = std::size_t(img.width) * img.channels;
        for (int y = 0; y < img.height; ++y)
            gl.TextureSubImage2D(tex, 0, 0, img.height - 1 - y, img.width, 1, formats[img.channels], GL_FLOAT,
                                 img.pixels.data() + rowFloats * y);
    }

    void ensureFramebuffer(int w, int h) {
        if (fbo && w == fboW && h == fboH) return;
        releaseFramebuffer();
        gl.CreateFramebuffers(1, &fbo);
        auto attach = [&](GLuint& tex, GLenum format, GLenum attachment) {
            gl.CreateTextures(GL_TEXTURE_2D, 1, &tex);
            gl.TextureStorage2D(tex, 1, format, w, h);
            gl.TextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            gl.TextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            gl.NamedFramebufferTexture(fbo, attachment, tex, 0);
        };
        attach(hdrTex, GL_RGBA32F, GL_COLOR_ATTACHMENT0);
        attach(rayTex, GL_RGBA32F, GL_COLOR_ATTACHMENT1);
        attach(hitTex, GL_RGBA32F, GL_COLOR_ATTACHMENT2);
        attach(statsTex, GL_RGBA32F, GL_COLOR_ATTACHMENT3);
        gl.CreateRenderbuffers(1, &depthRb);
        gl.NamedRenderbufferStorage(depthRb, GL_DEPTH_COMPONENT24, w, h);
        gl.NamedFramebufferRenderbuffer(fbo, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthRb);
        if (gl.CheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error("the offscreen HDR framebuffer is incomplete on this GL driver");
        fboW = w;
        fboH = h;
    }

    void releaseFramebuffer() {
        if (!fbo) return;
        gl.DeleteFramebuffers(1, &fbo);
        GLuint texs[] = {hdrTex, rayTex, hitTex, statsTex};
        gl.DeleteTextures(4, texs);
        gl.DeleteRenderbuffers(1, &depthRb);
        fbo = hdrTex = rayTex = hitTex = statsTex = depthRb = 0;
        fboW = fboH = 0;
    }

    Image readTexture(GLuint tex, int channels) const {
        Image img(fboW, fboH, channels);
        if (!tex) return img;
        Image raw(fboW, fboH, 4);
        gl.GetTextureImage(tex, 0, GL_RGBA, GL_FLOAT, GLsizei(raw.pixels.size() * sizeof(float)), raw.pixels.data());
        for (int y = 0; y < fboH; ++y)
            for (int x = 0; x < fboW; ++x)
                for (int c = 0; c < channels; ++c) img.at(x, y, c) = raw.at(x, fboH - 1 - y, c);
        return img;
    }
};

Renderer::Renderer() : d(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

void Renderer::initialize(ProcLoader loader) {
    auto load = reinterpret_cast<GLADloadfunc>(loader);
    int version = gladLoadGLContext(&d->gl, load);
    if (!version) throw Error("could not load OpenGL entry points from the current context");
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45)
        throw Error("OpenGL 4.5 core is required; the current context offers " +
                    std::to_string(GLAD_VERSION_MAJOR(version)) + "." + std::to_string(GLAD_VERSION_MINOR(version)) +
                    " (for Mesa, set GALLIUM_DRIVER=llvmpipe)");
    auto& gl = d->gl;
    gl.CreateVertexArrays(1, &d->vao);
    for (GLuint* s : {&d->samplerClamp, &d->samplerRepeat}) {
        gl.CreateSamplers(1, s);
        gl.SamplerParameteri(*s, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        gl.SamplerParameteri(*s, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        const GLint wrap = s == &d->samplerRepeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
        gl.SamplerParameteri(*s, GL_TEXTURE_WRAP_S, wrap);
        gl.SamplerParameteri(*s, GL_TEXTURE_WRAP_T, wrap);
    }
    for (GLuint* s : {&d->samplerNearest, &d->samplerNearestRepeat}) {
        gl.CreateSamplers(1, s);
        gl.SamplerParameteri(*s, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        gl.SamplerParameteri(*s, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        const GLint wrap = s == &d->samplerNearestRepeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
        gl.SamplerParameteri(*s, GL_TEXTURE_WRAP_S, wrap);
        gl.SamplerParameteri(*s, GL_TEXTURE_WRAP_T, wrap);
    }
    const std::string header = "#version 450 core\n";
    d->tonemapProgram = d->link(header + shaderSource("fullscreen.vert"), header + shaderSource("tonemap.frag"), "tonemap");
    gl.GenQueries(1, &d->timer);
    d->ready = true;
}

std::string Renderer::glRendererName() const {
    const GLubyte* s = d->gl.GetString ? d->gl.GetString(GL_RENDERER) : nullptr;
    return s ? reinterpret_cast<const char*>(s) : "";
}

std::string Renderer::glVersion() const {
    const GLubyte* s = d->gl.GetString ? d->gl.GetString(GL_VERSION) : nullptr;
    return s ? reinterpret_cast<const char*>(s) : "";
}

void Renderer::setScene(const SceneTextures& scene) {
    if (scene.depth.empty() || scene.depth.channels != 1) throw Error("renderer: the depth texture needs 1 channel");
    if (scene.normals.empty() || scene.normals.channels != 3) throw Error("renderer: the normal texture needs 3 channels");
    d->uploadTexture(d->depthTex, scene.depth, GL_R32F);
    d->uploadTexture(d->normalTex, scene.normals, GL_RGBA16F);
    d->hasColor = !scene.color.empty();
    if (d->hasColor) d->uploadTexture(d->colorTex, scene.color, GL_RGBA16F);
    setConeMap({}, ConeKind::Relaxed);
    setConeMap({}, ConeKind::Conservative);
    if (!scene.cone.empty()) setConeMap(scene.cone, scene.coneKind);
    d->sceneW = scene.depth.width;
    d->sceneH = scene.depth.height;
}

void Renderer::setLightSet(const LightSet& lights) {
    d->lights = lights;
    d->lightsDirty = true;
}

void Renderer::setSH9(const SH9& sh) { d->sh = sh; }

void Renderer::setEnvironmentImage(const Image& probe) {
    if (probe.empty()) {
        if (d->envTex) d->gl.DeleteTextures(1, &d->envTex);
        d->envTex = 0;
        return;
    }
    d->uploadTexture(d->envTex, probe, GL_RGB32F);  // float: a sun of 1e5 would overflow half floats
}
std::size_t Renderer::lightCount() const { return d->lights.lights.size(); }

void Renderer::setConeMap(const Image& cone, ConeKind kind) {
    GLuint& tex = d->coneTex[kind == ConeKind::Relaxed ? 0 : 1];
    if (cone.empty()) {
        if (tex) d->gl.DeleteTextures(1, &tex);
        tex = 0;
        return;
    }
    if (cone.channels != 1) throw Error("renderer: the cone map needs 1 channel");
    d->uploadTexture(tex, cone, GL_R32F);
}

bool Renderer::hasConeMap(ConeKind kind) const { return d->coneTex[kind == ConeKind::Relaxed ? 0 : 1] != 0; }

bool Renderer::canRender(Method m) const {
    if (!methodUsesConeMap(m)) return true;
    return methodNeedsRelaxedCones(m) ? (d->coneTex[0] || d->coneTex[1]) : d->coneTex[1] != 0;
}

bool Renderer::hasScene() const { return d->depthTex != 0; }
double Renderer::sceneAspect() const { return d->sceneW ? double(d->sceneH) / d->sceneW : 1.0; }

void Renderer::compileAll() {
    for (Method m : allMethods) d->program(m);
}

FrameStats Renderer::render(const RenderSettings& s, unsigned target, int width, int height, bool withHits) {
    return render(s, target, Rect{0, 0, width, height}, 1.0, withHits);
}

FrameStats Renderer::render(const RenderSettings& s, unsigned target, const Rect& rect, double renderScale,
                            bool withHits) {
    if (!d->ready) throw Error("renderer used before initialize()");
    if (rect.width <= 0 || rect.height <= 0) return {};
    renderScale = std::clamp(renderScale, 0.05, 1.0);
    const int width = std::max(1, int(std::lround(rect.width * renderScale)));
    const int height = std::max(1, int(std::lround(rect.height * renderScale)));
    if (!hasScene()) throw Error("renderer has no scene");
    if (!canRender(s.method))
        throw Error(std::string("renderer: method '") + std::string(methodName(s.method)) + "' needs a cone map of its kind");
    GLuint cone = 0;
    if (methodUsesConeMap(s.method))
        cone = methodNeedsRelaxedCones(s.method) && d->coneTex[0] ? d->coneTex[0] : d->coneTex[1];
    auto& gl = d->gl;
    d->ensureFramebuffer(width, height);
    const double aspect = sceneAspect();
    const CameraMatrices cam = cameraMatrices(s.camera, double(rect.width) / double(rect.height));
    const glm::mat4 viewProj = glm::mat4(cam.projection * cam.view);
    const glm::vec4 light = glm::vec4(lightVector(s.light));
    const double eps = s.shadowEpsilon >= 0 ? s.shadowEpsilon : shadowEpsilon(s.method, s.steps);

    gl.BeginQuery(GL_TIME_ELAPSED, d->timer);
    gl.BindFramebuffer(GL_FRAMEBUFFER, d->fbo);
    gl.Viewport(0, 0, width, height);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_BLEND);
    gl.Disable(GL_CULL_FACE);
    // Clearing addresses draw buffers, not attachments: enable all three first.
    const GLenum all[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    gl.NamedFramebufferDrawBuffers(d->fbo, 4, all);
    const GLfloat zero[4] = {0, 0, 0, 0};
    for (int b = 0; b < 4; ++b) gl.ClearNamedFramebufferfv(d->fbo, GL_COLOR, b, zero);

    // Environment lights in the world (tangent) frame, re-uploaded when the set or placement changes.
    const ProbePlacement placement = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    if (s.lighting == LightingMode::LightSet && !d->lights.lights.empty() &&
        (d->lightsDirty || d->uploadedFloor != s.probeOnFloor || d->uploadedRotation != s.probeRotation)) {
        const int n = int(d->lights.lights.size());
        GLint maxWidth = 0;
        gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &maxWidth);
        if (n > maxWidth)  // the texture would not be created and every light would be lost silently
            throw Error("renderer: " + std::to_string(n) + " lights; this GL driver takes at most " + std::to_string(maxWidth));
        std::vector<float> texels(std::size_t(n) * 2 * 4, 0.0f);
        for (int i = 0; i < n; ++i) {
            const glm::dvec3 w = probeToWorld(d->lights.lights[i].direction, placement, s.probeRotation);
            const glm::dvec3& p = d->lights.lights[i].power;
            for (int c = 0; c < 3; ++c) {
                texels[std::size_t(i) * 4 + c] = float(w[c]);
                texels[(std::size_t(n) + i) * 4 + c] = float(p[c]);
            }
        }
        if (d->lightTex) gl.DeleteTextures(1, &d->lightTex);
        gl.CreateTextures(GL_TEXTURE_2D, 1, &d->lightTex);
        gl.TextureStorage2D(d->lightTex, 1, GL_RGBA32F, n, 2);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
        gl.TextureSubImage2D(d->lightTex, 0, 0, 0, n, 2, GL_RGBA, GL_FLOAT, texels.data());
        d->lightsDirty = false;
        d->uploadedFloor = s.probeOnFloor;
        d->uploadedRotation = s.probeRotation;
    }

    GLuint prog = d->program(s.method);
    gl.UseProgram(prog);
    auto loc = [&](const char* n) { return gl.GetUniformLocation(prog, n); };
    gl.UniformMatrix4fv(loc("u_viewProj"), 1, GL_FALSE, glm::value_ptr(viewProj));
    gl.Uniform1f(loc("u_aspect"), float(aspect));
    gl.Uniform3f(loc("u_eye"), float(cam.eye.x), float(cam.eye.y), float(cam.eye.z));
    gl.Uniform1f(loc("u_depthScale"), float(s.depthScale));
    gl.Uniform1i(loc("u_linearSteps"), s.steps.linear);
    gl.Uniform1i(loc("u_binarySteps"), s.steps.binary);
    gl.Uniform1i(loc("u_secantSteps"), s.steps.secant);
    gl.Uniform1i(loc("u_iterations"), s.steps.iterations);
    gl.Uniform1i(loc("u_coneSteps"), s.steps.cone);
    gl.Uniform1i(loc("u_cone"), 3);
    gl.Uniform1i(loc("u_tiling"), s.tiling);
    gl.Uniform1i(loc("u_shadows"), s.shadows);
    gl.Uniform1f(loc("u_shadowEpsilon"), float(eps));
    gl.Uniform4f(loc("u_light"), light.x, light.y, light.z, light.w);
    gl.Uniform3f(loc("u_lightColor"), s.light.color.r, s.light.color.g, s.light.color.b);
    gl.Uniform1f(loc("u_ambient"), s.material.ambient);
    gl.Uniform1f(loc("u_specular"), s.material.specular);
    gl.Uniform1f(loc("u_shininess"), s.material.shininess);
    gl.Uniform1i(loc("u_hasColor"), d->hasColor);
    gl.Uniform1i(loc("u_display"), int(s.display));
    const int lighting = s.lighting == LightingMode::LightSet && d->lightTex && !d->lights.lights.empty() ? 1
                         : s.lighting == LightingMode::SH9                                         ? 2
                                                                                                   : 0;
    gl.Uniform1i(loc("u_lighting"), lighting);
    gl.Uniform1i(loc("u_lightCount"), lighting == 1 ? int(d->lights.lights.size()) : 0);
    gl.Uniform1i(loc("u_lights"), 4);
    {
        // SH9 in the world frame's terms: the shader turns the normal into the probe frame.
        float shc[27];
        for (int i = 0; i < 9; ++i)
            for (int c = 0; c < 3; ++c) shc[i * 3 + c] = float(d->sh.coefficients[i][c]);
        gl.Uniform3fv(loc("u_sh"), 9, shc);
        float m[9];
        worldToProbeColumns(s, m);
        gl.UniformMatrix3fv(loc("u_worldToProbe"), 1, GL_FALSE, m);
    }
    gl.Uniform1i(loc("u_depth"), 0);
    gl.Uniform1i(loc("u_normals"), 1);
    gl.Uniform1i(loc("u_color"), 2);
    const GLuint sampler = s.tiling ? d->samplerRepeat : d->samplerClamp;
    gl.BindTextureUnit(0, d->depthTex);
    gl.BindTextureUnit(1, d->normalTex);
    gl.BindTextureUnit(2, d->hasColor ? d->colorTex : d->depthTex);
    gl.BindTextureUnit(3, cone ? cone : d->depthTex);
    for (GLuint unit = 0; unit < 3; ++unit) gl.BindSampler(unit, sampler);
    // Cone ratios are read from the nearest texel: each holds over its texel's square (ConeMap.hpp).
    gl.BindSampler(3, s.tiling ? d->samplerNearestRepeat : d->samplerNearest);
    gl.BindTextureUnit(4, d->lightTex ? d->lightTex : d->depthTex);
    gl.BindSampler(4, d->samplerNearest);
    gl.BindVertexArray(d->vao);

    const GLenum colorOnly[] = {GL_COLOR_ATTACHMENT0, GL_NONE, GL_NONE, GL_NONE};
    gl.NamedFramebufferDrawBuffers(d->fbo, 4, colorOnly);
    gl.Uniform1i(loc("u_hitsPass"), 0);
    gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    if (withHits) {
        const GLenum hitsOnly[] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
        gl.NamedFramebufferDrawBuffers(d->fbo, 4, hitsOnly);
        gl.Uniform1i(loc("u_hitsPass"), 1);
        gl.DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        gl.NamedFramebufferDrawBuffers(d->fbo, 4, colorOnly);
    }

    // Display pass into the caller's framebuffer.
    gl.BindFramebuffer(GL_FRAMEBUFFER, target);
    gl.Viewport(rect.x, rect.y, rect.width, rect.height);
    gl.UseProgram(d->tonemapProgram);
    auto tloc = [&](const char* n) { return gl.GetUniformLocation(d->tonemapProgram, n); };
    gl.Uniform1i(tloc("u_hdr"), 0);
    // Exposure and tone curve apply to radiance only, not to the diagnostic display modes.
    const bool shaded = s.display == DisplayMode::Shaded;
    gl.Uniform1f(tloc("u_exposureScale"), shaded ? std::exp2(s.exposure) : 1.0f);
    gl.Uniform1i(tloc("u_toneMap"), shaded ? int(s.toneMap) : 0);
    gl.Uniform3f(tloc("u_background"), s.background.r, s.background.g, s.background.b);
    {
        const bool env = s.environmentBackground && d->envTex != 0;
        gl.Uniform1i(tloc("u_envBackground"), env);
        gl.Uniform1i(tloc("u_env"), 1);
        const glm::mat4 inv = glm::mat4(glm::inverse(cam.projection * cam.view));
        gl.UniformMatrix4fv(tloc("u_invViewProj"), 1, GL_FALSE, glm::value_ptr(inv));
        float m[9];
        worldToProbeColumns(s, m);
        gl.UniformMatrix3fv(tloc("u_worldToProbe"), 1, GL_FALSE, m);
        gl.BindTextureUnit(1, env ? d->envTex : d->hdrTex);
        gl.BindSampler(1, d->samplerClamp);
    }
    gl.Uniform2f(tloc("u_offset"), float(rect.x), float(rect.y));
    gl.Uniform2f(tloc("u_size"), float(rect.width), float(rect.height));
    // Full resolution reads texel for texel; a reduced frame is upscaled bilinearly.
    gl.BindSampler(0, renderScale < 1.0 ? d->samplerClamp : d->samplerNearest);
    gl.BindTextureUnit(0, d->hdrTex);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.EndQuery(GL_TIME_ELAPSED);

    GLuint64 ns = 0;
    gl.GetQueryObjectui64v(d->timer, GL_QUERY_RESULT, &ns);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    return FrameStats{double(ns) * 1e-6};
}

void Renderer::clearTarget(unsigned framebuffer, const glm::vec3& c) {
    auto enc = [](float v) { return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f; };
    const GLfloat colour[4] = {enc(c.r), enc(c.g), enc(c.b), 1.0f};
    d->gl.ClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, colour);
}

Image Renderer::readRadiance() const { return d->readTexture(d->hdrTex, 4); }
Image Renderer::readRays() const { return d->readTexture(d->rayTex, 4); }
Image Renderer::readHits() const { return d->readTexture(d->hitTex, 4); }
Image Renderer::readFetches() const { return d->readTexture(d->statsTex, 1); }

Image Renderer::readDisplay(unsigned framebuffer) const {
    auto& gl = d->gl;
    const int w = d->fboW, h = d->fboH;
    std::vector<unsigned char> raw(std::size_t(w) * h * 4);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = raw[(std::size_t(h - 1 - y) * w + x) * 4 + c] / 255.0f;
    return img;
}

void Renderer::release() {
    if (!d->ready) return;
    auto& gl = d->gl;
    d->releaseFramebuffer();
    for (auto& [m, p] : d->programs) gl.DeleteProgram(p);
    d->programs.clear();
    gl.DeleteProgram(d->tonemapProgram);
    GLuint texs[] = {d->depthTex, d->normalTex, d->colorTex, d->coneTex[0], d->coneTex[1], d->lightTex, d->envTex};
    gl.DeleteTextures(7, texs);
    d->lightTex = d->envTex = 0;
    d->lightsDirty = true;
    d->depthTex = d->normalTex = d->colorTex = d->coneTex[0] = d->coneTex[1] = 0;
    GLuint samplers[] = {d->samplerClamp, d->samplerRepeat, d->samplerNearest, d->samplerNearestRepeat};
    gl.DeleteSamplers(4, samplers);
    gl.DeleteVertexArrays(1, &d->vao);
    gl.DeleteQueries(1, &d->timer);
    d->ready = false;
}

struct OffscreenTarget::Impl {
    Renderer& renderer;
    GLuint fbo = 0, tex = 0;
    int w = 0, h = 0;
};

OffscreenTarget::OffscreenTarget(Renderer& r) : d(std::make_unique<Impl>(Impl{r})) {}

OffscreenTarget::~OffscreenTarget() {
    auto& gl = d->renderer.d->gl;
    if (d->fbo && gl.DeleteFramebuffers) {
        gl.DeleteFramebuffers(1, &d->fbo);
        gl.DeleteTextures(1, &d->tex);
    }
}

void OffscreenTarget::resize(int w, int h) {
    if (d->fbo && w == d->w && h == d->h) return;
    auto& gl = d->renderer.d->gl;
    if (d->fbo) {
        gl.DeleteFramebuffers(1, &d->fbo);
        gl.DeleteTextures(1, &d->tex);
    }
    gl.CreateFramebuffers(1, &d->fbo);
    gl.CreateTextures(GL_TEXTURE_2D, 1, &d->tex);
    gl.TextureStorage2D(d->tex, 1, GL_RGBA8, w, h);
    gl.NamedFramebufferTexture(d->fbo, GL_COLOR_ATTACHMENT0, d->tex, 0);
    if (gl.CheckNamedFramebufferStatus(d->fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("the offscreen display framebuffer is incomplete on this GL driver");
    d->w = w;
    d->h = h;
}

unsigned OffscreenTarget::framebuffer() const { return d->fbo; }

}  // namespace relievo::render
