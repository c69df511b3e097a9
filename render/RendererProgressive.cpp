// Renderer's progressive frames (ARCHITECTURE.md, "Progressive frames"): the light set in
// order, batches of lights over tiles sized by the measured cost, a preview after a change, and
// the display copy of the sum so far.
#include "render/RendererImpl.hpp"

namespace relievo::render {

using namespace renderer_detail;

Renderer::Impl::ProgressiveKey Renderer::Impl::progressiveKey(const RenderSettings& s, int w, int h) const {
    ProgressiveKey k;
    k.settings = s;
    k.settings.exposure = 0.0f;
    k.settings.toneMap = ToneMap::Clamp;
    k.settings.background = glm::vec3(0.0f);
    k.settings.environmentBackground = false;
    k.width = w;
    k.height = h;
    k.content = contentGeneration;
    // Only the cone map the method reads: another kind landing does not restart the picture.
    k.textures = {depthTex.get(), normalTex.get(), colorTex.get(), coneFor(s.method), horizonShadowsOn(s) ? horizonTex.get() : 0u};
    return k;
}

void Renderer::Impl::orderLights(const RenderSettings& s) {
    const auto want = std::make_tuple(lightsGeneration, s.probeOnFloor, s.probeRotation, s.lightCutoff);
    if (orderedFor == want && orderedLightBuffer) return;
    constexpr float horizonEpsilon = 1e-4f;  // common.glsl's HORIZON_EPSILON, compared as the shader does
    const ProbePlacement placement = s.probeOnFloor ? ProbePlacement::Floor : ProbePlacement::Wall;
    const double floorLuminance = s.lightCutoff * maxLightLuminance(lights);
    std::vector<ProgressiveLight> list;
    list.reserve(lights.lights.size());
    int skipped = 0;
    for (const auto& light : lights.lights) {
        ProgressiveLight l{};
        const glm::dvec3 w = probeToWorld(light.direction, placement, s.probeRotation);
        for (int c = 0; c < 3; ++c) {
            l.data[c] = float(w[c]);
            l.data[4 + c] = float(light.power[c]);
        }
        if (!layered() && l.data[2] <= horizonEpsilon) {  // a mesh's tangent planes face every way
            ++skipped;
            continue;
        }
        if (s.lightCutoff > 0 && lightLuminance(light.power) < floorLuminance) {  // under the power cutoff
            ++skipped;
            continue;
        }
        l.power = double(l.data[4]) + l.data[5] + l.data[6];
        list.push_back(l);
    }
    std::stable_sort(list.begin(), list.end(), [](const ProgressiveLight& a, const ProgressiveLight& b) { return a.power > b.power; });
    std::vector<float> data(std::max<std::size_t>(list.size(), 1) * 8, 0.0f);  // a buffer is never empty
    orderedPower.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
        std::copy(std::begin(list[i].data), std::end(list[i].data), data.begin() + std::ptrdiff_t(i * 8));
        orderedPower.push_back(list[i].power);
    }
    orderedLightBuffer = createBuffer(*context);
    gl().NamedBufferStorage(orderedLightBuffer.get(), GLsizeiptr(data.size() * sizeof(float)), data.data(), 0);
    orderedSkipped = skipped;
    orderedFor = want;
}

GlTexture Renderer::Impl::makeFloatTarget(int w, int h) {
    GlTexture tex = createTexture(*context, GL_TEXTURE_2D);
    gl().TextureStorage2D(tex.get(), 1, GL_RGBA32F, w, h);
    gl().TextureParameteri(tex.get(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl().TextureParameteri(tex.get(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return tex;
}

GlFramebuffer Renderer::Impl::makeFramebufferFor(const GlTexture& tex, GlRenderbuffer& depth, int w, int h) {
    GlFramebuffer f = createFramebuffer(*context);
    gl().NamedFramebufferTexture(f.get(), GL_COLOR_ATTACHMENT0, tex.get(), 0);
    depth = createRenderbuffer(*context);
    gl().NamedRenderbufferStorage(depth.get(), GL_DEPTH_COMPONENT24, w, h);
    gl().NamedFramebufferRenderbuffer(f.get(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.get());
    const GLenum colorOnly[] = {GL_COLOR_ATTACHMENT0, GL_NONE, GL_NONE, GL_NONE};
    gl().NamedFramebufferDrawBuffers(f.get(), 4, colorOnly);
    if (gl().CheckNamedFramebufferStatus(f.get(), GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("the progressive frame's framebuffer is incomplete on this GL driver");
    return f;
}

void Renderer::Impl::clearColor(GLuint framebuffer) {
    const GLfloat zero[4] = {0, 0, 0, 0};
    gl().Disable(GL_SCISSOR_TEST);  // clears honour the scissor
    gl().ClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, zero);
}

double Renderer::Impl::passUnits(const ProgressiveView& v, int batchLights) const {
    const RenderSettings& s = v.settings;
    if (v.lightSet) return 1.0 + batchLights * lightUnits(s);
    if (s.display != DisplayMode::Shaded) return 1.0;
    if (lightingMode(s) == int(LightingMode::SH9)) return 1.0 + shadowlessLightUnits;
    return 1.0 + lightUnits(s);
}

void Renderer::Impl::startPicture(ProgressiveView& v, const ProgressiveKey& key, const RenderSettings& s) {
    const int w = key.width, h = key.height;
    v.key = key;
    v.settings = s;
    v.showing = Showing::Nothing;
    v.complete = false;
    v.pictureMs = 0.0;
    v.lightSet = s.display == DisplayMode::Shaded && lightingMode(s) == int(LightingMode::LightSet);
    v.lightsTotal = v.lightsSkipped = v.lightsDrawable = 0;
    v.totalPower = v.shownPower = v.batchPower = 0.0;
    if (v.lightSet) {
        orderLights(s);
        v.lightsTotal = int(lights.lights.size());
        v.lightsSkipped = orderedSkipped;
        v.lightsDrawable = int(orderedPower.size());
        v.totalPower = std::accumulate(orderedPower.begin(), orderedPower.end(), 0.0);
    }
    v.shownLights = 0;
    v.batchIndex = v.batchFirst = v.batchEnd = 0;
    v.batchPlanned = false;
    if (!v.workFbo || v.w != w || v.h != h) {
        v.workFbo.reset();
        v.work = makeFloatTarget(w, h);
        v.shown = makeFloatTarget(w, h);
        v.workFbo = makeFramebufferFor(v.work, v.workDepth, w, h);
        v.w = w;
        v.h = h;
    }
    clearColor(v.workFbo.get());
    v.depthReady = false;
}

double Renderer::Impl::predictRemainingMs(const ProgressiveView& v) const {
    if (v.complete) return 0.0;
    const double pixels = double(v.w) * v.h;
    if (!v.lightSet) return pixels * passUnits(v, 0) * nsPerUnit * 1e-6;
    const int remaining = v.lightsDrawable - v.batchFirst;
    const double batches = 1.0 + std::ceil(double(remaining) / maxBatchLights);
    return pixels * (batches + remaining * lightUnits(v.settings)) * nsPerUnit * 1e-6;
}

void Renderer::Impl::planBatch(ProgressiveView& v, double chunkMs) {
    int batch = 0;
    const double smallestTile = double(std::min(v.w, 4 * minBandSegment)) * std::min(v.h, bandRows);
    if (v.lightSet) {
        const double lu = lightUnits(v.settings);
        const double unitsPerSmallTile = chunkMs * 1e6 / (nsPerUnit * smallestTile);
        const int forTile = int(std::clamp((unitsPerSmallTile - 1.0) / lu, 1.0, double(maxBatchLights)));
        const int growing = 1 << std::min(v.batchIndex, 20);
        batch = std::min({v.lightsDrawable - v.batchFirst, growing, maxBatchLights, forTile});
    }
    v.batchEnd = v.batchFirst + std::max(batch, 0);
    v.batchPower = std::accumulate(orderedPower.begin() + std::min<std::ptrdiff_t>(v.batchFirst, std::ptrdiff_t(orderedPower.size())),
                                   orderedPower.begin() + std::min<std::ptrdiff_t>(v.batchEnd, std::ptrdiff_t(orderedPower.size())), 0.0);
    if (!v.lightSet) v.batchPower = 0.0;
    const double tilePixels = chunkMs * 1e6 / (nsPerUnit * passUnits(v, v.batchEnd - v.batchFirst));
    // Whole rows where a band of bandRows fits, else band segments.
    const int rows = int(tilePixels / v.w) / bandRows * bandRows;
    if (rows >= bandRows) {
        v.tileW = v.w;
        v.tileH = std::min(rows, v.h);
    } else {
        v.tileH = std::min(bandRows, v.h);
        v.tileW = std::clamp(int(tilePixels / v.tileH) / 64 * 64, std::min(minBandSegment, v.w), v.w);
    }
    v.tilesX = (v.w + v.tileW - 1) / v.tileW;
    v.tilesY = (v.h + v.tileH - 1) / v.tileH;
    v.nextTile = 0;
    v.batchPlanned = true;
}

Renderer::Rect Renderer::Impl::nextTileRect(const ProgressiveView& v) const {
    const int tx = v.nextTile % v.tilesX, ty = v.nextTile / v.tilesX;
    const int x0 = tx * v.tileW, x1 = std::min(v.w, x0 + v.tileW);
    const int y1 = v.h - ty * v.tileH, y0 = std::max(0, y1 - v.tileH);
    return Rect{x0, y0, x1 - x0, y1 - y0};
}

double Renderer::Impl::predictChunkMs(const ProgressiveView& v) const {
    const Rect t = nextTileRect(v);
    return double(t.width) * t.height * passUnits(v, v.batchEnd - v.batchFirst) * nsPerUnit * 1e-6;
}

void Renderer::Impl::calibrate(double ms, double pixels, double units) {
    if (pixels * units <= 0.0 || !(ms > 0.0)) return;
    const double measured = ms * 1e6 / (pixels * units);
    nsPerUnit = measured > nsPerUnit ? measured : std::max(measured, 0.5 * nsPerUnit);
    nsPerUnit = std::clamp(nsPerUnit, 1e-4, 1e6);
}

void Renderer::Impl::drawChunk(ProgressiveView& v) {
    const Rect t = nextTileRect(v);
    const Clock::time_point start = Clock::now();
    gl().BindFramebuffer(GL_FRAMEBUFFER, v.workFbo.get());
    gl().Viewport(0, 0, v.w, v.h);
    gl().Disable(GL_CULL_FACE);
    if (layered() && !v.depthReady) {
        // The nearest kept surface of every pixel first, so that each added pass lights one.
        gl().Disable(GL_SCISSOR_TEST);
        gl().Disable(GL_BLEND);
        clearDepth(v.workFbo.get());
        depthState(true, GL_LESS, true);
        reliefPass(v.settings.method, v.settings.tiling, DepthPass, 0, 0, 0, v.workFbo.get());
        v.depthReady = true;
    }
    depthState(layered(), GL_LEQUAL, false);
    gl().Enable(GL_SCISSOR_TEST);
    gl().Scissor(t.x, t.y, t.width, t.height);
    gl().Disable(GL_BLEND);
    gl().Enablei(GL_BLEND, 0);
    gl().BlendFuncSeparatei(0, GL_ONE, GL_ONE, GL_ONE, GL_ONE);
    gl().BlendEquationSeparatei(0, GL_FUNC_ADD, GL_MAX);
    struct RestoreState {  // also when the pass throws: later passes expect GL's defaults
        const GladGLContext& g;
        ~RestoreState() {
            g.Disable(GL_BLEND);
            g.BlendFunc(GL_ONE, GL_ZERO);
            g.BlendEquation(GL_FUNC_ADD);
            g.Disable(GL_SCISSOR_TEST);
            g.Disable(GL_DEPTH_TEST);
            g.DepthMask(GL_TRUE);
            g.DepthFunc(GL_LESS);
        }
    } restore{gl()};
    reliefPass(v.settings.method, v.settings.tiling, ColorPass, v.batchFirst, v.batchEnd,
               v.lightSet ? orderedLightBuffer.get() : 0, v.workFbo.get());
    gl().Finish();
    calibrate(msSince(start), double(t.width) * t.height, passUnits(v, v.batchEnd - v.batchFirst));
    if (++v.nextTile < v.tilesX * v.tilesY) return;
    // The batch is in every tile.
    v.shownLights = v.batchEnd;
    v.shownPower += v.batchPower;
    v.batchFirst = v.batchEnd;
    ++v.batchIndex;
    v.batchPlanned = false;
    if (!v.lightSet || v.batchFirst >= v.lightsDrawable) {
        v.complete = true;
        return;
    }
    gl().CopyImageSubData(v.work.get(), GL_TEXTURE_2D, 0, 0, 0, 0, v.shown.get(), GL_TEXTURE_2D, 0, 0, 0, 0, v.w, v.h, 1);
    v.showing = Showing::Sum;
}

void Renderer::Impl::drawPreview(ProgressiveView& v, const Rect& rect, double budgetMs) {
    RenderSettings s = v.settings;
    if (v.lightSet) s.lighting = LightingMode::SH9;
    const double units = v.lightSet ? 1.0 + shadowlessLightUnits : passUnits(v, 0);
    const double fullMs = double(v.w) * v.h * units * nsPerUnit * 1e-6;
    const double scale = std::clamp(std::sqrt(std::min(previewBudgetMs, budgetMs) / std::max(fullMs, 1e-9)), minPreviewScale, 1.0);
    const int pw = std::max(1, int(std::lround(v.w * scale))), ph = std::max(1, int(std::lround(v.h * scale)));
    if (!v.previewFbo || v.pw != pw || v.ph != ph) {
        v.previewFbo.reset();
        v.preview = makeFloatTarget(pw, ph);
        v.previewFbo = makeFramebufferFor(v.preview, v.previewDepth, pw, ph);
        v.pw = pw;
        v.ph = ph;
    }
    const Clock::time_point start = Clock::now();  // the pass, not the target's allocation
    uploadFrameParameters(frameParameters(s, rect, sceneW ? double(sceneH) / sceneW : 1.0));
    clearColor(v.previewFbo.get());
    clearDepth(v.previewFbo.get());
    gl().BindFramebuffer(GL_FRAMEBUFFER, v.previewFbo.get());
    gl().Viewport(0, 0, pw, ph);
    depthState(layered());
    gl().Disable(GL_CULL_FACE);
    gl().Disable(GL_BLEND);
    reliefPass(s.method, s.tiling, ColorPass, 0, std::numeric_limits<int>::max(), 0, v.previewFbo.get());
    depthState(false);
    gl().Finish();
    calibrate(msSince(start), double(pw) * ph, units);
    v.showing = Showing::Preview;
    v.previewScale = double(pw) / v.w;
}

Renderer::ProgressiveStatus Renderer::renderProgressive(const RenderSettings& s, unsigned target, const Rect& rect,
                                                        const ProgressiveOptions& options) {
    if (!d->ready) throw Error("renderer used before initialize()");
    ProgressiveStatus status;
    if (rect.width <= 0 || rect.height <= 0) {
        status.complete = true;  // nothing to draw is drawn
        return status;
    }
    if (!hasScene()) throw Error("renderer has no scene");
    if (!canRender(s.method))
        throw Error(std::string("renderer: method '") + std::string(methodName(s.method)) + "' needs a cone map of its kind");
    const auto& gl = d->gl();
    Impl::ProgressiveView& v = d->progressive[options.view == 1 ? 1 : 0];
    const double budget = options.budgetMilliseconds > 0.0 ? options.budgetMilliseconds : 0.0;  // NaN: 0
    d->uploadLights(s);
    d->program(s.method);  // compiled outside the measured chunks
    const FrameBlock params = d->frameParameters(s, rect, sceneAspect());
    gl.BindVertexArray(d->vao.get());
    const Impl::Clock::time_point start = Impl::Clock::now();
    const Impl::ProgressiveKey key = d->progressiveKey(s, rect.width, rect.height);
    if (!(v.key == key)) {
        d->startPicture(v, key, s);
        status.restarted = true;
    }
    // A chunk is a third of the budget, so that a misjudged one still ends near it.
    const double chunkMs = std::clamp(budget / 3.0, 2.0, 250.0);
    const bool fits = d->predictRemainingMs(v) <= budget;
    bool drewSomething = false;
    if (status.restarted && !fits) {
        d->drawPreview(v, rect, budget);
        drewSomething = true;
    }
    d->uploadFrameParameters(params);
    // Dragging: the preview only, unless the whole picture fits the budget.
    if (!options.previewOnly || (status.restarted && fits)) {
        while (!v.complete) {
            if (!v.batchPlanned) d->planBatch(v, chunkMs);
            if (drewSomething && Impl::msSince(start) + d->predictChunkMs(v) > budget) break;
            d->drawChunk(v);
            drewSomething = true;
            ++status.chunks;
        }
    }
    if (!v.complete && v.showing == Impl::Showing::Nothing) {  // asked for no work, or none fitted
        d->drawPreview(v, rect, budget);
        d->uploadFrameParameters(params);
    }
    status.sliceMilliseconds = Impl::msSince(start);
    v.pictureMs += status.sliceMilliseconds;

    GLuint shown = v.work.get();
    bool upscaled = false;
    float radianceScale = 1.0f;
    if (!v.complete && v.showing == Impl::Showing::Sum) {
        shown = v.shown.get();
        if (v.shownPower > 0.0) radianceScale = float(v.totalPower / v.shownPower);
    } else if (!v.complete) {
        shown = v.preview.get();
        upscaled = v.pw != v.w || v.ph != v.h;
    }
    d->displayPass(target, rect, upscaled, params.envBackground != 0, shown, radianceScale);
    d->lastDisplay = rect;
    gl.BindVertexArray(0);
    gl.UseProgram(0);

    status.complete = v.complete;
    status.preview = !v.complete && v.showing == Impl::Showing::Preview;
    status.previewScale = status.preview ? v.previewScale : 1.0;
    status.pictureMilliseconds = v.pictureMs;
    if (v.lightSet) {
        status.lightsTotal = v.lightsTotal;
        status.lightsDone = v.complete ? v.lightsTotal : v.lightsSkipped + (v.showing == Impl::Showing::Sum ? v.shownLights : 0);
    }
    if (v.complete) {
        status.fraction = 1.0;
    } else if (v.batchPlanned) {
        const double tiles = double(v.nextTile) / std::max(1, v.tilesX * v.tilesY);
        status.fraction = v.lightSet && v.lightsDrawable > 0
                              ? (v.batchFirst + (v.batchEnd - v.batchFirst) * tiles) / v.lightsDrawable
                              : tiles;
    } else if (v.lightSet && v.lightsDrawable > 0) {
        status.fraction = double(v.batchFirst) / v.lightsDrawable;
    }
    return status;
}

void Renderer::restartProgressive() { ++d->contentGeneration; }

double Renderer::progressiveCostNanoseconds() const { return d->nsPerUnit; }

Image Renderer::readProgressiveRadiance(int view) const {
    if (view < 0 || view > 1) return {};
    const auto& v = d->progressive[std::size_t(view)];
    if (!v.complete || !v.work || v.w <= 0 || v.h <= 0) return {};
    return d->readTexture(v.work, 4, v.w, v.h);
}

}  // namespace relievo::render
