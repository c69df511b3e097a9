#include "render/RendererImpl.hpp"

namespace relievo::render {

using namespace renderer_detail;

GlShader Renderer::Impl::compileShader(GLenum type, const std::string& source, const std::string& name) {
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

GlProgram Renderer::Impl::link(const std::string& vs, const std::string& fs, const std::string& name) {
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

GLuint Renderer::Impl::program(Method m) {
    auto it = programs.find(m);
    if (it != programs.end()) return it->second.get();
    const std::string header = programHeader(m);
    const std::string vs = header + shaderSource("mesh.vert");
    const std::string fs = header + progressiveDefines() + shaderSource("relief_search.glsl") +
                           shaderSource("maxmip.glsl") + shaderSource("relief.frag");
    return programs.emplace(m, link(vs, fs, std::string(methodName(m)))).first->second.get();
}

GlSampler Renderer::Impl::makeSampler(GLint minFilter, GLint magFilter, GLint wrapS, GLint wrapT) {
    GlSampler s = createSampler(*context);
    gl().SamplerParameteri(s.get(), GL_TEXTURE_MIN_FILTER, minFilter);
    gl().SamplerParameteri(s.get(), GL_TEXTURE_MAG_FILTER, magFilter);
    gl().SamplerParameteri(s.get(), GL_TEXTURE_WRAP_S, wrapS);
    gl().SamplerParameteri(s.get(), GL_TEXTURE_WRAP_T, wrapT);
    return s;
}

GlTexture Renderer::Impl::uploadTexture(const Image& img, GLenum internalFormat, int levels) {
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

void Renderer::Impl::ensureFramebuffer(int w, int h) {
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

void Renderer::Impl::releaseFramebuffer() {
    fbo.reset();
    hdrTex.reset();
    rayTex.reset();
    hitTex.reset();
    statsTex.reset();
    depthRb.reset();
    fboW = fboH = 0;
}

void Renderer::Impl::releaseAll() {
    releaseFramebuffer();
    upload.reset();
    for (auto& c : coneUpload) c.reset();
    sceneHold.reset();
    sceneDepthCopy = Image{};
    for (ProgressiveView& v : progressive) v = ProgressiveView{};
    orderedLightBuffer.reset();
    orderedFor.reset();
    ++contentGeneration;
    programs.clear();
    tonemapProgram.reset();
    for (GlTexture* t : {&depthTex, &normalTex, &colorTex, &coneTex[0], &coneTex[1], &envTex, &maskTex}) t->reset();
    maxmipTex.reset();
    mesh.release();
    modelMesh.reset();
    planeAspect = -1.0;
    lightBuffer.reset();
    lightsDirty = true;
    for (GlBuffer& b : frameBlocks) b.reset();
    for (GlSampler* s : {&samplerClamp, &samplerRepeat, &samplerNearest, &samplerNearestRepeat, &samplerEnvironment})
        s->reset();
    vao.reset();
    timer.release();
    ready = false;
}

Image Renderer::Impl::readTexture(const GlTexture& tex, int channels, int w, int h) const {
    Image img(w, h, channels);
    if (!tex) return img;
    Image raw(w, h, 4);
    gl().GetTextureImage(tex.get(), 0, GL_RGBA, GL_FLOAT, GLsizei(raw.pixels.size() * sizeof(float)), raw.pixels.data());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) img.at(x, y, c) = raw.at(x, h - 1 - y, c);
    return img;
}

void Renderer::Impl::uploadLights(const RenderSettings& s) {
    if (s.lighting != LightingMode::LightSet || lights.lights.empty()) return;
    if (!lightsDirty && uploadedFloor == s.probeOnFloor && uploadedRotation == s.probeRotation &&
        uploadedCutoff == s.lightCutoff && uploadedLayered == layered())
        return;
    const std::size_t n = lights.lights.size();
    GLint64 maxBytes = 0;
    gl().GetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBytes);
    if (GLint64(n * 8 * sizeof(float)) > maxBytes)  // the buffer would not bind and every light would be lost
        throw Error("renderer: " + std::to_string(n) + " lights; this GL driver takes at most " +
                    std::to_string(maxBytes / GLint64(8 * sizeof(float))));
    const ProbePlacement placement = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    // Only the lights the shader would not skip: on the plane those below its horizon go
    // (a mesh's tangent planes face every way), and those under the power cutoff.
    const double floorLuminance = s.lightCutoff * maxLightLuminance(lights);
    std::vector<float> data;
    data.reserve(n * 8);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 w = probeToWorld(lights.lights[i].direction, placement, s.probeRotation);
        const glm::dvec3& p = lights.lights[i].power;
        if (!layered() && float(w.z) <= 1e-4f) continue;  // common.glsl's HORIZON_EPSILON
        if (s.lightCutoff > 0 && lightLuminance(p) < floorLuminance) continue;
        const float light[8] = {float(w.x), float(w.y), float(w.z), 0.0f, float(p.x), float(p.y), float(p.z), 0.0f};
        data.insert(data.end(), std::begin(light), std::end(light));
    }
    uploadedLightCount = int(data.size() / 8);
    if (data.empty()) data.assign(8, 0.0f);  // a buffer is never empty
    uploadedCutoff = s.lightCutoff;
    uploadedLayered = layered();
    lightBuffer = createBuffer(*context);
    gl().NamedBufferStorage(lightBuffer.get(), GLsizeiptr(data.size() * sizeof(float)), data.data(), 0);
    lightsDirty = false;
    uploadedFloor = s.probeOnFloor;
    uploadedRotation = s.probeRotation;
}

bool Renderer::Impl::horizonShadowsOn(const RenderSettings& s) const {
    return s.shadowMethod == ShadowMethod::Horizon && s.shadows && methodSearches(s.method) && horizonTex &&
           lightingMode(s) == int(LightingMode::LightSet);
}

int Renderer::Impl::lightingMode(const RenderSettings& s) const {
    if (s.lighting == LightingMode::LightSet && lightBuffer && !lights.lights.empty()) return int(LightingMode::LightSet);
    if (s.lighting == LightingMode::SH9) return int(LightingMode::SH9);
    return int(LightingMode::PointLight);
}

FrameBlock Renderer::Impl::frameParameters(const RenderSettings& s, const Rect& rect, double aspect) const {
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
    // Adaptive steps never go below the smaller of the two counts: its resolution sizes ε.
    StepCounts coarsest = s.steps;
    if (s.adaptiveSteps) coarsest.linear = std::max(1, std::min(s.steps.linear, s.grazingLinearSteps));
    b.shadowEpsilon = float(s.shadowEpsilon >= 0 ? s.shadowEpsilon : shadowEpsilon(s.method, coarsest));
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
    b.lightCount = b.lighting == int(LightingMode::LightSet) ? uploadedLightCount : 0;
    b.tiling = s.tiling;
    b.shadows = s.shadows;
    b.hasColor = hasColor;
    b.envBackground = s.environmentBackground && envTex;
    b.grazingLinearSteps = s.adaptiveSteps ? std::max(1, s.grazingLinearSteps) : 0;
    b.filtering = s.filtering;
    b.hasMask = bool(maskTex);
    b.horizonShadows = horizonShadowsOn(s);
    b.horizonSectors = horizonSectors;
    return b;
}

void Renderer::Impl::uploadFrameParameters(const FrameBlock& b) {
    // Filtering on: trilinear over the mip chains; off: bilinear on level 0. Sampler state
    // changes only when the setting does. (No anisotropy: these samplers also serve the depth
    // search, and Mesa's llvmpipe applies its anisotropic filter to explicit-LOD and magnified
    // lookups too, which would move level 0's surface; see ALGORITHMS.md §3.10.)
    GLint minFilter = 0;
    gl().GetSamplerParameteriv(samplerClamp.get(), GL_TEXTURE_MIN_FILTER, &minFilter);
    const GLint wanted = b.filtering ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR;
    if (minFilter != wanted)
        for (const GlSampler* sampler : {&samplerClamp, &samplerRepeat})
            gl().SamplerParameteri(sampler->get(), GL_TEXTURE_MIN_FILTER, wanted);
    const GlBuffer& buffer = frameBlocks[std::size_t(nextFrameBlock)];
    nextFrameBlock = (nextFrameBlock + 1) % int(frameBlocks.size());
    gl().NamedBufferSubData(buffer.get(), 0, sizeof b, &b);
    gl().BindBufferBase(GL_UNIFORM_BUFFER, frameBlockBinding, buffer.get());
}

void Renderer::Impl::reliefPass(Method method, bool tiling, Pass pass, int first, int end,
                                GLuint lightsSsbo, GLuint framebuffer) {
    if (!framebuffer) framebuffer = fbo.get();
    const bool hits = pass == HitsPass;
    const GLuint prog = program(method);
    const GLenum colorOnly[] = {GL_COLOR_ATTACHMENT0, GL_NONE, GL_NONE, GL_NONE};
    const GLenum hitsOnly[] = {GL_NONE, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    gl().UseProgram(prog);
    gl().ProgramUniform1i(prog, hitsPassLocation, pass);
    gl().ProgramUniform1i(prog, lightFirstLocation, first);
    gl().ProgramUniform1i(prog, lightEndLocation, end);
    const GLuint cone = coneFor(method);
    const GLuint sampler = tiling ? samplerRepeat.get() : samplerClamp.get();
    gl().BindTextureUnit(DepthUnit, depthTex.get());
    gl().BindTextureUnit(NormalUnit, normalTex.get());
    gl().BindTextureUnit(ColorUnit, hasColor ? colorTex.get() : depthTex.get());
    gl().BindTextureUnit(ConeUnit, cone ? cone : depthTex.get());
    for (GLuint unit : {DepthUnit, NormalUnit, ColorUnit}) gl().BindSampler(unit, sampler);
    // Cone texels are read with texelFetch (the sampler does not matter): each cone's apex is its texel's centre.
    gl().BindSampler(ConeUnit, tiling ? samplerNearestRepeat.get() : samplerNearest.get());
    gl().BindTextureUnit(MaskUnit, maskTex ? maskTex.get() : depthTex.get());
    gl().BindSampler(MaskUnit, samplerNearest.get());
    gl().BindTextureUnit(MaxMipUnit, maxmipTex ? maxmipTex.get() : depthTex.get());
    gl().BindSampler(MaxMipUnit, samplerNearest.get());  // texelFetch only
    // The horizon map: bilinear between texel centres (level 0 only), wrapped when tiling.
    if (horizonTex) {
        gl().BindTextureUnit(HorizonUnit, horizonTex.get());
        gl().BindSampler(HorizonUnit, tiling ? samplerRepeat.get() : samplerClamp.get());
    }
    if (!lightsSsbo) lightsSsbo = lightBuffer.get();
    if (lightsSsbo) gl().BindBufferBase(GL_SHADER_STORAGE_BUFFER, lightsBinding, lightsSsbo);
    const GLenum none[] = {GL_NONE, GL_NONE, GL_NONE, GL_NONE};
    gl().NamedFramebufferDrawBuffers(framebuffer, 4, hits ? hitsOnly : pass == DepthPass ? none : colorOnly);
    mesh.draw(gl());
    if (pass != ColorPass) gl().NamedFramebufferDrawBuffers(framebuffer, 4, colorOnly);
}

GLuint Renderer::Impl::coneFor(Method m) const {
    if (!methodUsesConeMap(m)) return 0;
    return methodNeedsRelaxedCones(m) && coneTex[0] ? coneTex[0].get() : coneTex[1].get();
}

void Renderer::Impl::depthState(bool on, GLenum func, bool write) {
    if (!on) {
        gl().Disable(GL_DEPTH_TEST);
        gl().DepthMask(GL_TRUE);
        gl().DepthFunc(GL_LESS);
        return;
    }
    gl().Enable(GL_DEPTH_TEST);
    gl().DepthFunc(func);
    gl().DepthMask(write ? GL_TRUE : GL_FALSE);
}

void Renderer::Impl::clearDepth(GLuint framebuffer) {
    const GLfloat one = 1.0f;
    gl().DepthMask(GL_TRUE);
    gl().ClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &one);
}

void Renderer::Impl::clearHdrTarget(int width, int height) {
    gl().BindFramebuffer(GL_FRAMEBUFFER, fbo.get());
    gl().Viewport(0, 0, width, height);
    gl().Disable(GL_SCISSOR_TEST);
    clearDepth(fbo.get());
    gl().Disable(GL_DEPTH_TEST);
    gl().Disable(GL_BLEND);
    gl().Disable(GL_CULL_FACE);
    // Clearing addresses draw buffers, not attachments: enable all four first.
    const GLenum all[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
    gl().NamedFramebufferDrawBuffers(fbo.get(), 4, all);
    const GLfloat zero[4] = {0, 0, 0, 0};
    for (int b = 0; b < 4; ++b) gl().ClearNamedFramebufferfv(fbo.get(), GL_COLOR, b, zero);
}

void Renderer::Impl::displayPass(unsigned target, const Rect& rect, bool upscaled, bool environmentBackground, GLuint radiance,
                                 float radianceScale) {
    if (!radiance) radiance = hdrTex.get();
    gl().BindFramebuffer(GL_FRAMEBUFFER, target);
    gl().Viewport(rect.x, rect.y, rect.width, rect.height);
    gl().UseProgram(tonemapProgram.get());
    gl().ProgramUniform1f(tonemapProgram.get(), radianceScaleLocation, radianceScale);
    // Full resolution reads texel for texel; a reduced frame is upscaled bilinearly.
    gl().BindTextureUnit(HdrUnit, radiance);
    gl().BindSampler(HdrUnit, upscaled ? samplerClamp.get() : samplerNearest.get());
    backgroundBinding(environmentBackground, radiance);
    gl().DrawArrays(GL_TRIANGLES, 0, 3);
}

void Renderer::Impl::backgroundBinding(bool environmentBackground, GLuint unused) {
    gl().BindTextureUnit(EnvironmentUnit, environmentBackground ? envTex.get() : unused);
    gl().BindSampler(EnvironmentUnit, samplerEnvironment.get());
}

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
        // The scene's samplers (depth, normals, colour): bilinear on level 0 until the first frame
        // says whether filtering is on (uploadFrameParameters).
        d->samplerClamp = d->makeSampler(GL_LINEAR, GL_LINEAR, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
        d->samplerRepeat = d->makeSampler(GL_LINEAR, GL_LINEAR, GL_REPEAT, GL_REPEAT);
        d->samplerNearest = d->makeSampler(GL_NEAREST, GL_NEAREST, GL_CLAMP_TO_EDGE, GL_CLAMP_TO_EDGE);
        d->samplerNearestRepeat = d->makeSampler(GL_NEAREST, GL_NEAREST, GL_REPEAT, GL_REPEAT);
        d->samplerEnvironment = d->makeSampler(GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR, GL_REPEAT, GL_CLAMP_TO_EDGE);
        const std::string header = programHeader(Method::Texture);
        d->tonemapProgram = d->link(header + shaderSource("fullscreen.vert"),
                                    header + progressiveDefines() + shaderSource("tonemap.frag"), "tonemap");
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

void Renderer::setMesh(std::shared_ptr<const Mesh> mesh, const Image& holeMask) {
    if (!d->ready) throw Error("renderer used before initialize()");
    if (!holeMask.empty() && holeMask.channels != 1) throw Error("renderer: the hole mask needs 1 channel");
    if (mesh && mesh->empty()) throw Error("renderer: the mesh has no triangles");
    d->modelMesh = std::move(mesh);
    if (d->modelMesh) {
        d->mesh.upload(*d->context, d->vao, *d->modelMesh);
        d->planeAspect = -1.0;
    } else {
        d->mesh.upload(*d->context, d->vao, planeMesh(sceneAspect()));
        d->planeAspect = sceneAspect();
    }
    if (d->modelMesh && !holeMask.empty()) d->maskTex = d->uploadTexture(holeMask, GL_R8);
    else d->maskTex.reset();
    ++d->contentGeneration;
}

bool Renderer::hasMesh() const { return bool(d->modelMesh); }
std::size_t Renderer::meshTriangles() const { return d->mesh.triangles(); }

void Renderer::setLightSet(const LightSet& lights) {
    d->lights = lights;
    d->lightsDirty = true;
    ++d->lightsGeneration;
    ++d->contentGeneration;
}

void Renderer::setSH9(const SH9& sh) {
    d->sh = sh;
    ++d->contentGeneration;  // the light-set preview, and SH9 frames
}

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

void Renderer::setHorizonMap(const HorizonMap& map) {
    if (map.empty()) {
        d->horizonTex.reset();
        d->horizonSectors = 0;
        return;
    }
    if (!d->ready) throw Error("renderer used before initialize()");
    const Image& s = map.slopes;
    if (s.channels % 4 || s.channels < 4 || s.channels > 64) throw Error("renderer: the horizon map needs 4 to 64 sectors, a multiple of 4");
    if (s.width != d->sceneW || s.height != d->sceneH)
        throw Error("renderer: the horizon map is " + std::to_string(s.width) + "x" + std::to_string(s.height) + ", the depth map " +
                    std::to_string(d->sceneW) + "x" + std::to_string(d->sceneH));
    const int layers = s.channels / 4;
    GlTexture tex = createTexture(*d->context, GL_TEXTURE_2D_ARRAY);
    d->gl().TextureStorage3D(tex.get(), 1, GL_RGBA16F, s.width, s.height, layers);
    d->gl().PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    std::vector<float> layer(std::size_t(s.width) * s.height * 4);
    for (int l = 0; l < layers; ++l) {
        // Image rows are stored top first; GL's row 0 is v = 0, the bottom.
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                for (int c = 0; c < 4; ++c)
                    layer[(std::size_t(s.height - 1 - y) * s.width + x) * 4 + c] = s.at(x, y, 4 * l + c);
        d->gl().TextureSubImage3D(tex.get(), 0, 0, 0, l, s.width, s.height, 1, GL_RGBA, GL_FLOAT, layer.data());
    }
    d->horizonTex = std::move(tex);
    d->horizonSectors = s.channels;
}

bool Renderer::hasHorizonMap() const { return bool(d->horizonTex); }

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
    d->depthState(d->layered());
    d->reliefPass(s.method, s.tiling, Impl::ColorPass);
    if (withHits) {
        d->clearDepth(d->fbo.get());  // the hits pass keeps the nearest fragment, silhouettes included
        d->reliefPass(s.method, s.tiling, Impl::HitsPass);
    }
    d->depthState(false);
    d->displayPass(target, rect, renderScale < 1.0, params.envBackground != 0, d->hdrTex.get(), 1.0f);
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
Image Renderer::readMeshHits() const {
    const Image stats = d->readTexture(d->statsTex, 4);
    Image out(stats.width, stats.height, 3);
    for (std::size_t i = 0, n = std::size_t(stats.width) * stats.height; i < n; ++i)
        for (int c = 0; c < 3; ++c) out.pixels[i * 3 + c] = stats.pixels[i * 4 + 1 + c];
    return out;
}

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
