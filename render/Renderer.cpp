#include "render/Renderer.hpp"

#include "core/Error.hpp"
#include "core/lighting/LightSet.hpp"
#include "render/Camera.hpp"
#include "render/GlObjects.hpp"
#include "render/GpuTimer.hpp"
#include "render/ShaderInterface.hpp"
#include "render/ShaderLibrary.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <utility>

namespace relievo::render {

namespace {

// Columns: the world axes in the probe frame (placement and rotation), padded for std140.
void worldToProbeColumns(const RenderSettings& s, float m[12]) {
    const ProbePlacement pl = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    for (int col = 0; col < 3; ++col) {
        glm::dvec3 e(0.0);
        e[col] = 1.0;
        const glm::dvec3 p = worldToProbe(e, pl, s.probeRotation);
        for (int row = 0; row < 3; ++row) m[col * 4 + row] = float(p[row]);
        m[col * 4 + 3] = 0.0f;
    }
}

template <std::size_t N>
void copyVec(float (&dst)[N], const float* src) {
    std::copy(src, src + N, dst);
}

}  // namespace

struct Renderer::Impl {
    // Declared first, destroyed last: every GL owner below points at it.
    std::shared_ptr<GlContext> context;
    bool ready = false;

    GlVertexArray vao;
    GlTexture depthTex, normalTex, colorTex;
    GlTexture coneTex[2];  // relaxed, conservative
    GlSampler samplerClamp, samplerRepeat, samplerNearest, samplerNearestRepeat, samplerEnvironment;
    bool hasColor = false;
    int sceneW = 0, sceneH = 0;
    // Offscreen HDR target with the ray/hit attachments.
    GlFramebuffer fbo;
    GlTexture hdrTex, rayTex, hitTex, statsTex;
    GlRenderbuffer depthRb;
    int fboW = 0, fboH = 0;
    GlProgram tonemapProgram;
    std::map<Method, GlProgram> programs;
    GpuTimer timer;
    // A few frame blocks used in turn, so that rewriting one does not wait for the frame before.
    std::array<GlBuffer, 3> frameBlocks;
    int nextFrameBlock = 0;
    // Environment lights in the world (tangent) frame, std430: vec4 direction, vec4 power each.
    LightSet lights;
    GlBuffer lightBuffer;
    bool lightsDirty = true;
    bool uploadedFloor = true;
    double uploadedRotation = 0.0;
    SH9 sh;
    GlTexture envTex;
    Rect lastDisplay;  // where the last frame was drawn

    const GladGLContext& gl() const { return context->gl; }

    GlShader compileShader(GLenum type, const std::string& source, const std::string& name) {
        GlShader sh = createShader(*context, type);
        const char* src = source.c_str();
        gl().ShaderSource(sh.get(), 1, &src, nullptr);
        gl().CompileShader(sh.get());
        GLint ok = 0;
        gl().GetShaderiv(sh.get(), GL_COMPILE_STATUS, &ok);
        if (!ok) {
            char log[4096];
            gl().GetShaderInfoLog(sh.get(), sizeof log, nullptr, log);
            throw Error("shader " + name + " did not compile: " + log);
        }
        return sh;
    }

    GlProgram link(const std::string& vs, const std::string& fs, const std::string& name) {
        GlShader v = compileShader(GL_VERTEX_SHADER, vs, name + " (vertex)");
        GlShader f = compileShader(GL_FRAGMENT_SHADER, fs, name + " (fragment)");
        GlProgram p = createProgram(*context);
        gl().AttachShader(p.get(), v.get());
        gl().AttachShader(p.get(), f.get());
        gl().LinkProgram(p.get());
        GLint ok = 0;
        gl().GetProgramiv(p.get(), GL_LINK_STATUS, &ok);
        if (!ok) {
            char log[4096];
            gl().GetProgramInfoLog(p.get(), sizeof log, nullptr, log);
            throw Error("shader program " + name + " did not link: " + log);
        }
        return p;  // v and f are deleted here; attached, they live on until the program goes
    }

    GLuint program(Method m) {
        auto it = programs.find(m);
        if (it != programs.end()) return it->second.get();
        const std::string header = programHeader(m);
        const std::string vs = header + shaderSource("plane.vert");
        const std::string fs = header + shaderSource("relief_search.glsl") + shaderSource("relief.frag");
        return programs.emplace(m, link(vs, fs, std::string(methodName(m)))).first->second.get();
    }

    GlSampler makeSampler(GLint minFilter, GLint magFilter, GLint wrapS, GLint wrapT) {
        GlSampler s = createSampler(*context);
        gl().SamplerParameteri(s.get(), GL_TEXTURE_MIN_FILTER, minFilter);
        gl().SamplerParameteri(s.get(), GL_TEXTURE_MAG_FILTER, magFilter);
        gl().SamplerParameteri(s.get(), GL_TEXTURE_WRAP_S, wrapS);
        gl().SamplerParameteri(s.get(), GL_TEXTURE_WRAP_T, wrapT);
        return s;
    }

    // `levels` > 1: a mip chain generated from the image.
    GlTexture uploadTexture(const Image& img, GLenum internalFormat, int levels = 1) {
        GlTexture tex = createTexture(*context, GL_TEXTURE_2D);
        gl().TextureStorage2D(tex.get(), levels, internalFormat, img.width, img.height);
        const GLenum formats[] = {GL_RED, GL_RED, GL_RG, GL_RGB, GL_RGBA};
        gl().PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        // Image rows are stored top first; GL's row 0 is v = 0, the bottom.
        const std::size_t rowFloats = std::size_t(img.width) * img.channels;
        for (int y = 0; y < img.height; ++y)
            gl().TextureSubImage2D(tex.get(), 0, 0, img.height - 1 - y, img.width, 1, formats[img.channels], GL_FLOAT,
                                   img.pixels.data() + rowFloats * y);
        if (levels > 1) gl().GenerateTextureMipmap(tex.get());
        return tex;
    }

    void ensureFramebuffer(int w, int h) {
        if (fbo && w == fboW && h == fboH) return;
        releaseFramebuffer();
        fbo = createFramebuffer(*context);
        auto attach = [&](GLenum format, GLenum attachment) {
            GlTexture tex = createTexture(*context, GL_TEXTURE_2D);
            gl().TextureStorage2D(tex.get(), 1, format, w, h);
            gl().TextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            gl().TextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
            gl().NamedFramebufferTexture(fbo.get(), attachment, tex.get(), 0);
            return tex;
        };
        hdrTex = attach(GL_RGBA32F, GL_COLOR_ATTACHMENT0);
        rayTex = attach(GL_RGBA32F, GL_COLOR_ATTACHMENT1);
        hitTex = attach(GL_RGBA32F, GL_COLOR_ATTACHMENT2);
        statsTex = attach(GL_RGBA32F, GL_COLOR_ATTACHMENT3);
        depthRb = createRenderbuffer(*context);
        gl().NamedRenderbufferStorage(depthRb.get(), GL_DEPTH_COMPONENT24, w, h);
        gl().NamedFramebufferRenderbuffer(fbo.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthRb.get());
        if (gl().CheckNamedFramebufferStatus(fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            throw Error("the offscreen HDR framebuffer is incomplete on this GL driver");
        fboW = w;
        fboH = h;
    }

    void releaseFramebuffer() {
        fbo.reset();
        hdrTex.reset();
        rayTex.reset();
        hitTex.reset();
        statsTex.reset();
        depthRb.reset();
        fboW = fboH = 0;
    }

    // Deletes every GL object (when the context is current) and forgets the scene's textures.
    void releaseAll() {
        releaseFramebuffer();
        programs.clear();
        tonemapProgram.reset();
        for (GlTexture* t : {&depthTex, &normalTex, &colorTex, &coneTex[0], &coneTex[1], &envTex}) t->reset();
        lightBuffer.reset();
        lightsDirty = true;
        for (GlBuffer& b : frameBlocks) b.reset();
        for (GlSampler* s : {&samplerClamp, &samplerRepeat, &samplerNearest, &samplerNearestRepeat, &samplerEnvironment})
            s->reset();
        vao.reset();
        timer.release();
        ready = false;
    }

    Image readTexture(const GlTexture& tex, int channels) const {
        Image img(fboW, fboH, channels);
        if (!tex) return img;
        Image raw(fboW, fboH, 4);
        gl().GetTextureImage(tex.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(raw.pixels.size() * sizeof(float)), raw.pixels.data());
        for (int y = 0; y < fboH; ++y)
            for (int x = 0; x < fboW; ++x)
                for (int c = 0; c < channels; ++c) img.at(x, y, c) = raw.at(x, fboH - 1 - y, c);
        return img;
    }

    // --- The passes of one frame ---

    // Environment lights in the world (tangent) frame, re-uploaded when the set or placement changes.
    void uploadLights(const RenderSettings& s) {
        if (s.lighting != LightingMode::LightSet || lights.lights.empty()) return;
        if (!lightsDirty && uploadedFloor == s.probeOnFloor && uploadedRotation == s.probeRotation) return;
        const std::size_t n = lights.lights.size();
        GLint64 maxBytes = 0;
        gl().GetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBytes);
        if (GLint64(n * 8 * sizeof(float)) > maxBytes)  // the buffer would not bind and every light would be lost
            throw Error("renderer: " + std::to_string(n) + " lights; this GL driver takes at most " +
                        std::to_string(maxBytes / GLint64(8 * sizeof(float))));
        const ProbePlacement placement = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
        std::vector<float> data(n * 8, 0.0f);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 w = probeToWorld(lights.lights[i].direction, placement, s.probeRotation);
            const glm::dvec3& p = lights.lights[i].power;
            for (int c = 0; c < 3; ++c) {
                data[i * 8 + c] = float(w[c]);
                data[i * 8 + 4 + c] = float(p[c]);
            }
        }
        lightBuffer = createBuffer(*context);
        gl().NamedBufferStorage(lightBuffer.get(), GLsizeiptr(data.size() * sizeof(float)), data.data(), 0);
        lightsDirty = false;
        uploadedFloor = s.probeOnFloor;
        uploadedRotation = s.probeRotation;
    }

    // What the shader's u_lighting says: a light set only when one is loaded.
    int lightingMode(const RenderSettings& s) const {
        if (s.lighting == LightingMode::LightSet && lightBuffer && !lights.lights.empty()) return int(LightingMode::LightSet);
        if (s.lighting == LightingMode::SH9) return int(LightingMode::SH9);
        return int(LightingMode::PointLight);
    }

    FrameBlock frameParameters(const RenderSettings& s, const Rect& rect, double aspect) const {
        FrameBlock b{};
        const CameraMatrices cam = cameraMatrices(s.camera, double(rect.width) / double(rect.height));
        const glm::dmat4 viewProj = cam.projection * cam.view;
        copyVec(b.viewProj, glm::value_ptr(glm::mat4(viewProj)));
        copyVec(b.invViewProj, glm::value_ptr(glm::mat4(glm::inverse(viewProj))));
        worldToProbeColumns(s, b.worldToProbe);
        // SH9 in the world frame's terms: the shader turns the normal into the probe frame.
        for (int i = 0; i < 9; ++i)
            for (int c = 0; c < 3; ++c) b.sh[i][c] = float(sh.coefficients[i][c]);
        copyVec(b.eye, glm::value_ptr(glm::vec3(cam.eye)));
        b.aspect = float(aspect);
        copyVec(b.light, glm::value_ptr(glm::vec4(lightVector(s.light))));
        copyVec(b.lightColor, glm::value_ptr(s.light.color));
        b.depthScale = float(s.depthScale);
        copyVec(b.background, glm::value_ptr(s.background));
        b.shadowEpsilon = float(s.shadowEpsilon >= 0 ? s.shadowEpsilon : shadowEpsilon(s.method, s.steps));
        b.offset[0] = float(rect.x);
        b.offset[1] = float(rect.y);
        b.size[0] = float(rect.width);
        b.size[1] = float(rect.height);
        b.ambient = s.material.ambient;
        b.specular = s.material.specular;
        b.shininess = s.material.shininess;
        // Exposure and tone curve apply to radiance only, not to the diagnostic display modes.
        const bool shaded = s.display == DisplayMode::Shaded;
        b.exposureScale = shaded ? std::exp2(s.exposure) : 1.0f;
        b.toneMap = shaded ? int(s.toneMap) : int(ToneMap::Clamp);
        b.linearSteps = s.steps.linear;
        b.binarySteps = s.steps.binary;
        b.secantSteps = s.steps.secant;
        b.iterations = s.steps.iterations;
        b.coneSteps = s.steps.cone;
        b.display = int(s.display);
        b.lighting = lightingMode(s);
        b.lightCount = b.lighting == int(LightingMode::LightSet) ? int(lights.lights.size()) : 0;
        b.tiling = s.tiling;
        b.shadows = s.shadows;
        b.hasColor = hasColor;
        b.envBackground = s.environmentBackground && envTex;
        return b;
    }

    void uploadFrameParameters(const FrameBlock& b) {
        const GlBuffer& buffer = frameBlocks[std::size_t(nextFrameBlock)];
        nextFrameBlock = (nextFrameBlock + 1) % int(frameBlocks.size());
        gl().NamedBufferSubData(buffer.get(), 0, sizeof b, &b);
        gl().BindBufferBase(GL_UNIFORM_BUFFER, frameBlockBinding, buffer.get());
    }

    // The relief into the HDR target: colour (alpha = coverage), or with `hits` the rays, hits
    // and fetch counts of every pixel (no discards).
    void reliefPass(Method method, bool tiling, bool hits) {
        const GLuint prog = program(method);
        const GLenum colorOnly[] = {GL_COLOR_ATTACHMENT0, GL_NONE, GL_NONE, GL_NONE};
        const GLenum hitsOnly[] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
        gl().UseProgram(prog);
        gl().ProgramUniform1i(prog, hitsPassLocation, hits);
        const GLuint cone = coneFor(method);
        const GLuint sampler = tiling ? samplerRepeat.get() : samplerClamp.get();
        gl().BindTextureUnit(DepthUnit, depthTex.get());
        gl().BindTextureUnit(NormalUnit, normalTex.get());
        gl().BindTextureUnit(ColorUnit, hasColor ? colorTex.get() : depthTex.get());
        gl().BindTextureUnit(ConeUnit, cone ? cone : depthTex.get());
        for (GLuint unit : {DepthUnit, NormalUnit, ColorUnit}) gl().BindSampler(unit, sampler);
        // Cone ratios are read from the nearest texel: each holds over its texel's square (ConeMap.hpp).
        gl().BindSampler(ConeUnit, tiling ? samplerNearestRepeat.get() : samplerNearest.get());
        if (lightBuffer) gl().BindBufferBase(GL_SHADER_STORAGE_BUFFER, lightsBinding, lightBuffer.get());
        gl().NamedFramebufferDrawBuffers(fbo.get(), 4, hits ? hitsOnly : colorOnly);
        gl().DrawArrays(GL_TRIANGLE_STRIP, 0, 4);
        if (hits) gl().NamedFramebufferDrawBuffers(fbo.get(), 4, colorOnly);
    }

    GLuint coneFor(Method m) const {
        if (!methodUsesConeMap(m)) return 0;
        return methodNeedsRelaxedCones(m) && coneTex[0] ? coneTex[0].get() : coneTex[1].get();
    }

    void clearHdrTarget(int width, int height) {
        gl().BindFramebuffer(GL_FRAMEBUFFER, fbo.get());
        gl().Viewport(0, 0, width, height);
        gl().Disable(GL_DEPTH_TEST);
        gl().Disable(GL_BLEND);
        gl().Disable(GL_CULL_FACE);
        // Clearing addresses draw buffers, not attachments: enable all four first.
        const GLenum all[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
        gl().NamedFramebufferDrawBuffers(fbo.get(), 4, all);
        const GLfloat zero[4] = {0, 0, 0, 0};
        for (int b = 0; b < 4; ++b) gl().ClearNamedFramebufferfv(fbo.get(), GL_COLOR, b, zero);
    }

    // HDR -> the caller's framebuffer: exposure, tone curve, sRGB, and the background (flat or
    // the probe) where the relief does not cover.
    void displayPass(unsigned target, const Rect& rect, bool upscaled, bool environmentBackground) {
        gl().BindFramebuffer(GL_FRAMEBUFFER, target);
        gl().Viewport(rect.x, rect.y, rect.width, rect.height);
        gl().UseProgram(tonemapProgram.get());
        // Full resolution reads texel for texel; a reduced frame is upscaled bilinearly.
        gl().BindTextureUnit(HdrUnit, hdrTex.get());
        gl().BindSampler(HdrUnit, upscaled ? samplerClamp.get() : samplerNearest.get());
        backgroundBinding(environmentBackground);
        gl().DrawArrays(GL_TRIANGLES, 0, 3);
    }

    // The probe background: wraps in φ, clamps at the poles, trilinear over its mip chain.
    void backgroundBinding(bool environmentBackground) {
        gl().BindTextureUnit(EnvironmentUnit, environmentBackground ? envTex.get() : hdrTex.get());
        gl().BindSampler(EnvironmentUnit, samplerEnvironment.get());
    }
};

Renderer::Renderer() : d(std::make_unique<Impl>()) {}
Renderer::~Renderer() { d->releaseAll(); }

void Renderer::initialize(ProcLoader loader, CurrentContextQuery currentContext) {
    d->releaseAll();  // a second initialize starts afresh, like release() then initialize()
    auto context = std::make_shared<GlContext>();
    auto load = reinterpret_cast<GLADloadfunc>(loader);
    int version = gladLoadGLContext(&context->gl, load);
    if (!version) throw Error("could not load OpenGL entry points from the current context");
    if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 45)
        throw Error("OpenGL 4.5 core is required; the current context offers " +
                    std::to_string(GLAD_VERSION_MAJOR(version)) + "." + std::to_string(GLAD_VERSION_MINOR(version)) +
                    " (for Mesa, set GALLIUM_DRIVER=llvmpipe)");
    context->query = currentContext;
    context->handle = currentContext ? currentContext() : nullptr;
    d->context = std::move(context);
    try {
        d->vao = createVertexArray(*d->context);
        d->samplerClamp = d->makeSampler(GL_LINEAR, GL_LINEAR, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
        d->samplerRepeat = d->makeSampler(GL_LINEAR, GL_LINEAR, GL_REPEAT, GL_REPEAT);
        d->samplerNearest = d->makeSampler(GL_NEAREST, GL_NEAREST, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
        d->samplerNearestRepeat = d->makeSampler(GL_NEAREST, GL_NEAREST, GL_REPEAT, GL_REPEAT);
        d->samplerEnvironment = d->makeSampler(GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR, GL_REPEAT, GL_CLAMP_TO_EDGE);
        const std::string header = programHeader(Method::Texture);
        d->tonemapProgram = d->link(header + shaderSource("fullscreen.vert"), header + shaderSource("tonemap.frag"), "tonemap");
        checkFrameBlockLayout(d->gl(), d->tonemapProgram.get());
        for (GlBuffer& b : d->frameBlocks) {
            b = createBuffer(*d->context);
            d->gl().NamedBufferStorage(b.get(), sizeof(FrameBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
        }
        d->timer.create(*d->context);
    } catch (...) {
        d->releaseAll();  // a failed initialize holds no GL objects
        throw;
    }
    d->ready = true;
}

std::shared_ptr<const GlContext> Renderer::glContext() const { return d->context; }

std::string Renderer::glRendererName() const {
    const GLubyte* s = d->context && d->gl().GetString ? d->gl().GetString(GL_RENDERER) : nullptr;
    return s ? reinterpret_cast<const char*>(s) : "";
}

std::string Renderer::glVersion() const {
    const GLubyte* s = d->context && d->gl().GetString ? d->gl().GetString(GL_VERSION) : nullptr;
    return s ? reinterpret_cast<const char*>(s) : "";
}

void Renderer::setScene(const SceneTextures& scene) {
    if (!d->ready) throw Error("renderer used before initialize()");
    if (scene.depth.empty() || scene.depth.channels != 1) throw Error("renderer: the depth texture needs 1 channel");
    if (scene.normals.empty() || scene.normals.channels != 3) throw Error("renderer: the normal texture needs 3 channels");
    d->depthTex = d->uploadTexture(scene.depth, GL_R32F);
    d->normalTex = d->uploadTexture(scene.normals, GL_RGBA16F);
    d->hasColor = !scene.color.empty();
    if (d->hasColor) d->colorTex = d->uploadTexture(scene.color, GL_RGBA16F);
    else d->colorTex.reset();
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
        d->envTex.reset();
        return;
    }
    if (!d->ready) throw Error("renderer used before initialize()");
    // Mipmaps: a large probe seen small is its mean, not a sparkle of single texels.
    const int levels = 1 + int(std::floor(std::log2(double(std::max(probe.width, probe.height)))));
    d->envTex = d->uploadTexture(probe, GL_RGB32F, levels);  // float: a sun of 1e5 would overflow half floats
}
std::size_t Renderer::lightCount() const { return d->lights.lights.size(); }

void Renderer::setConeMap(const Image& cone, ConeKind kind) {
    GlTexture& tex = d->coneTex[kind == ConeKind::Relaxed ? 0 : 1];
    if (cone.empty()) {
        tex.reset();
        return;
    }
    if (cone.channels != 1) throw Error("renderer: the cone map needs 1 channel");
    if (!d->ready) throw Error("renderer used before initialize()");
    tex = d->uploadTexture(cone, GL_R32F);
}

bool Renderer::hasConeMap(ConeKind kind) const { return bool(d->coneTex[kind == ConeKind::Relaxed ? 0 : 1]); }

bool Renderer::canRender(Method m) const {
    if (!methodUsesConeMap(m)) return true;
    return methodNeedsRelaxedCones(m) ? (d->coneTex[0] || d->coneTex[1]) : bool(d->coneTex[1]);
}

bool Renderer::hasScene() const { return bool(d->depthTex); }
double Renderer::sceneAspect() const { return d->sceneW ? double(d->sceneH) / d->sceneW : 1.0; }

void Renderer::compileAll() {
    if (!d->ready) throw Error("renderer used before initialize()");
    for (Method m : allMethods) d->program(m);
}

FrameStats Renderer::render(const RenderSettings& s, unsigned target, int width, int height, bool withHits) {
    return render(s, target, Rect{0, 0, width, height}, 1.0, withHits, GpuTiming::Wait);
}

FrameStats Renderer::render(const RenderSettings& s, unsigned target, const Rect& rect, double renderScale,
                            bool withHits, GpuTiming timing) {
    if (!d->ready) throw Error("renderer used before initialize()");
    if (rect.width <= 0 || rect.height <= 0) return d->timer.stats();
    renderScale = std::clamp(renderScale, 0.05, 1.0);
    const int width = std::max(1, int(std::lround(rect.width * renderScale)));
    const int height = std::max(1, int(std::lround(rect.height * renderScale)));
    if (!hasScene()) throw Error("renderer has no scene");
    if (!canRender(s.method))
        throw Error(std::string("renderer: method '") + std::string(methodName(s.method)) + "' needs a cone map of its kind");
    const auto& gl = d->gl();
    d->ensureFramebuffer(width, height);
    d->uploadLights(s);
    const FrameBlock params = d->frameParameters(s, rect, sceneAspect());
    d->program(s.method);  // compiled outside the timed span

    const bool timed = d->timer.begin(gl, timing == GpuTiming::Wait);
    d->uploadFrameParameters(params);
    d->clearHdrTarget(width, height);
    gl.BindVertexArray(d->vao.get());
    d->reliefPass(s.method, s.tiling, false);
    if (withHits) d->reliefPass(s.method, s.tiling, true);
    d->displayPass(target, rect, renderScale < 1.0, params.envBackground != 0);
    if (timed) d->timer.end(gl);
    d->lastDisplay = rect;

    if (timing == GpuTiming::Wait) d->timer.wait(gl);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    return d->timer.stats();
}

void Renderer::clearTarget(unsigned framebuffer, const glm::vec3& c) {
    if (!d->ready) return;
    auto enc = [](float v) { return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f; };
    const GLfloat colour[4] = {enc(c.r), enc(c.g), enc(c.b), 1.0f};
    d->gl().ClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, colour);
}

Image Renderer::readRadiance() const { return d->readTexture(d->hdrTex, 4); }
Image Renderer::readRays() const { return d->readTexture(d->rayTex, 4); }
Image Renderer::readHits() const { return d->readTexture(d->hitTex, 4); }
Image Renderer::readFetches() const { return d->readTexture(d->statsTex, 1); }

Image Renderer::readDisplay(unsigned framebuffer) const {
    const Rect r = d->lastDisplay;
    if (!d->ready || r.width <= 0 || r.height <= 0) return Image(std::max(r.width, 0), std::max(r.height, 0), 3);
    const auto& gl = d->gl();
    const int w = r.width, h = r.height;
    std::vector<unsigned char> raw(std::size_t(w) * h * 4);
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl.ReadPixels(r.x, r.y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, raw.data());
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.at(x, y, c) = raw[(std::size_t(h - 1 - y) * w + x) * 4 + c] / 255.0f;
    return img;
}

void Renderer::release() { d->releaseAll(); }

struct OffscreenTarget::Impl {
    std::shared_ptr<const GlContext> context;  // declared first, destroyed last
    GlTexture tex;
    GlFramebuffer fbo;
    int w = 0, h = 0;
};

OffscreenTarget::OffscreenTarget(Renderer& r) : d(std::make_unique<Impl>()) {
    d->context = r.glContext();
    if (!d->context) throw Error("offscreen target made before the renderer's initialize()");
}

OffscreenTarget::~OffscreenTarget() = default;

void OffscreenTarget::resize(int w, int h) {
    if (d->fbo && w == d->w && h == d->h) return;
    const GlContext& c = *d->context;
    d->fbo.reset();
    d->tex = createTexture(c, GL_TEXTURE_2D);
    c.gl.TextureStorage2D(d->tex.get(), 1, GL_RGBA8, w, h);
    d->fbo = createFramebuffer(c);
    c.gl.NamedFramebufferTexture(d->fbo.get(), GL_COLOR_ATTACHMENT0, d->tex.get(), 0);
    if (c.gl.CheckNamedFramebufferStatus(d->fbo.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("the offscreen display framebuffer is incomplete on this GL driver");
    d->w = w;
    d->h = h;
}

unsigned OffscreenTarget::framebuffer() const { return d->fbo.get(); }

}  // namespace relievo::render
