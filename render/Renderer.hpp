#pragma once
// The OpenGL 4.5 core renderer. Context-agnostic: it loads GL entry points from whatever context
// is current (Qt's or OSMesa's) through the loader it is given, and draws into the framebuffer
// it is told to; it never assumes framebuffer 0.
#include "core/cones/ConeMap.hpp"
#include "core/geometry/Mesh.hpp"
#include "core/image/Image.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/relief/HorizonMap.hpp"
#include "render/RenderSettings.hpp"

#include <map>
#include <memory>
#include <string>

namespace relievo {
class MaxMipPyramid;  // core/relief/MaxMip.hpp
}

namespace relievo::render {

using ProcLoader = void* (*)(const char* name);
// Answers an opaque handle of the context current on this thread (e.g. OSMesaGetCurrentContext,
// or a captureless lambda returning QOpenGLContext::currentContext()).
using CurrentContextQuery = void* (*)();

struct GlContext;  // render-internal (GlObjects.hpp): a context's entry points

// The textures of one relief: depth (1 channel), normals (3 channels, signed), colour (RGBA
// linear with A = data mask, or empty for a neutral grey).
struct SceneTextures {
    Image depth;
    Image normals;
    Image color;
    Image cone;  // optional cone ratios (1 channel), for the cone methods
    ConeKind coneKind = ConeKind::Relaxed;
    // Optional: the minimum-depth pyramid (method maxmip) of exactly this `depth`, built
    // beforehand (the studio builds it in the scene's background job); without it the renderer
    // builds it. Only its size is checked.
    std::shared_ptr<const MaxMipPyramid> maxmip;
    SceneTextures() = default;
    SceneTextures(Image d, Image n, Image c = {}, Image cones = {}, ConeKind kind = ConeKind::Relaxed)
        : depth(std::move(d)), normals(std::move(n)), color(std::move(c)), cone(std::move(cones)), coneKind(kind) {}
};

struct FrameStats {
    // GL_TIME_ELAPSED of the relief and display passes of the frame `gpuFramesAgo` render()
    // calls back (0: this one); -1 (and 0 ms) while no timed frame has finished yet.
    double gpuMilliseconds = 0.0;
    int gpuFramesAgo = -1;
};

// When render() learns its GPU time. Deferred never waits: it reports the newest timed frame
// whose result is available (usually one or two frames back). Wait finishes the frame and
// reports its own time (benchmarks, headless use), at the cost of a pipeline stall.
enum class GpuTiming { Deferred, Wait };

class Renderer {
public:
    Renderer();
    // Releases the GL objects like release(). GL objects can only be deleted in their context:
    // with a `currentContext` query given to initialize(), the destructor deletes them only when
    // that query answers the context they were made in (otherwise they are left to the driver,
    // which frees them with the context); without one, destroy the renderer with its context
    // current or call release() first.
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // With the target context current. Throws relievo::Error when GL 4.5 core is missing (and
    // then holds no GL objects).
    void initialize(ProcLoader loader, CurrentContextQuery currentContext = nullptr);
    std::string glRendererName() const;
    std::string glVersion() const;

    void setScene(const SceneTextures& scene);
    bool hasScene() const;
    // The same in steps, for a caller that must not wait (the studio's view: a 4096² scene is
    // hundreds of megabytes of uploads and mip levels): beginScene() keeps `scene` and creates the
    // textures; each continueScene() uploads for about `budgetMs` (at least one band of rows or
    // one mip chain) and returns true once the scene is in, which then is as after setScene().
    // Until then the previous scene, if any, stays as it was. A new beginScene() drops an
    // unfinished one; setScene() = beginScene() and continueScene() with no budget.
    void beginScene(std::shared_ptr<const SceneTextures> scene);
    bool continueScene(double budgetMs);
    bool sceneUploading() const;
    double sceneUploadFraction() const;  // of the upload in progress (bytes), 0..1
    // The macrostructure (docs/ALGORITHMS.md §7): a mesh with its tangent frames and uv-to-world
    // scale, and for a geometry image its hole mask (1 channel at the maps' size, row 0 at the
    // top; below 0.5 = no surface: a relief hit there is a silhouette). Null (the default): the
    // plane of the depth map's aspect, drawn as a two-triangle mesh by the same program. The
    // mesh is kept (shared) until replaced. Restarts progressive pictures.
    void setMesh(std::shared_ptr<const Mesh> mesh, const Image& holeMask = {});
    bool hasMesh() const;  // a model's mesh rather than the plane
    std::size_t meshTriangles() const;
    // Sets one kind's cone map (e.g. when a background job finishes); empty removes it. A cone
    // method uses the map of its kind, or the other one when only that exists (a conservative
    // map is safe for every cone method, merely slower).
    void setConeMap(const Image& cone, ConeKind kind = ConeKind::Relaxed);
    bool hasConeMap(ConeKind kind) const;
    // The same in steps (as beginScene): beginConeMap() keeps `cone` (null or empty: the kind's
    // map is removed at once) and pairs it with the scene that is in (not one still being
    // uploaded); each continueConeMap() uploads bands of rows for about `budgetMs` and returns
    // true once the map is in (or when none is under way). Meanwhile the kind's previous map, if
    // any, stays. A new scene drops an unfinished one.
    void beginConeMap(std::shared_ptr<const Image> cone, ConeKind kind);
    bool continueConeMap(ConeKind kind, double budgetMs);
    // The horizon map of the scene's depth (HorizonMap.hpp; e.g. when its background job lands);
    // empty removes it. Light sets with ShadowMethod::Horizon read it; without one they march.
    // setScene() removes it. Restart progressive pictures after it.
    void setHorizonMap(const HorizonMap& map);
    bool hasHorizonMap() const;
    // Environment lighting: lights in the probe frame (placement and rotation are applied when
    // drawing, from the settings) and the probe's SH9 irradiance.
    void setLightSet(const LightSet& lights);
    void setSH9(const SH9& sh);
    // The probe itself (lat-long RGB), drawn as background when the settings ask; empty removes it.
    void setEnvironmentImage(const Image& probe);
    std::size_t lightCount() const;
    // Whether `method` can be drawn now (cone methods need a usable cone map).
    bool canRender(Method method) const;
    double sceneAspect() const;  // H/W of the depth map

    // Renders one frame into `targetFramebuffer` (width x height, display-referred sRGB).
    // With `withHits`, also fills the ray/hit buffers (a second pass without discards).
    // Headless form: waits for the frame's own GPU time (GpuTiming::Wait).
    FrameStats render(const RenderSettings& settings, unsigned targetFramebuffer, int width, int height,
                      bool withHits = false);

    // The general form: draws into `rect` of the target (x, y from the bottom-left, GL style),
    // tracing rays at `renderScale` of its resolution (< 1 while the user drags) and upscaling.
    // Interactive form: by default it never stalls on the GPU timer (GpuTiming::Deferred).
    struct Rect {
        int x = 0, y = 0, width = 0, height = 0;
    };
    FrameStats render(const RenderSettings& settings, unsigned targetFramebuffer, const Rect& rect, double renderScale,
                      bool withHits = false, GpuTiming timing = GpuTiming::Deferred);

    // --- Progressive frames (docs/ARCHITECTURE.md, "Progressive frames") ---
    // The interactive form for frames too heavy for one event-loop turn (a light set of
    // hundreds of lights on a CPU rasteriser takes seconds). Each call continues the picture of
    // `settings` at `rect`'s size, does at most about `budgetMilliseconds` of GL work (chunks of
    // screen tile x range of lights, added into a float work texture) and draws the best image
    // it has into `rect` of the target: the exact picture when complete, otherwise a cheap
    // preview (SH9, unshadowed, maybe at a reduced scale) or the light sum so far scaled by
    // total power / power drawn. A change of anything the picture depends on (settings other
    // than exposure, tone curve and background; the rect's size; lights, SH9, probe) starts it
    // afresh; after setScene() or setConeMap() call restartProgressive(). When complete, the
    // image equals the one-pass render() of the same settings (up to float summation order).
    struct ProgressiveOptions {
        double budgetMilliseconds = 40.0;  // +infinity: finish the picture in this call
        bool previewOnly = false;          // while the user drags: the preview, no refinement
        int view = 0;                      // 0 or 1: two independent pictures (a split view)
    };
    struct ProgressiveStatus {
        bool complete = false;   // what was drawn is the finished picture
        bool restarted = false;  // this call began a new picture
        bool preview = false;    // what was drawn is the cheap preview
        double previewScale = 1.0;  // of the preview, when shown
        int lightsDone = 0;      // light-set frames: lights summed in the image shown (those
        int lightsTotal = 0;     // below the horizon count as done: they add nothing); 0 / 0 otherwise
        double fraction = 0.0;   // estimated share of the picture's work done, 0..1
        double sliceMilliseconds = 0.0;    // wall time of this call's GL work (each chunk finished)
        double pictureMilliseconds = 0.0;  // the same, summed over the calls of this picture
        int chunks = 0;                    // chunks drawn in this call
    };
    ProgressiveStatus renderProgressive(const RenderSettings& settings, unsigned targetFramebuffer, const Rect& rect,
                                        const ProgressiveOptions& options);
    ProgressiveStatus renderProgressive(const RenderSettings& settings, unsigned targetFramebuffer, const Rect& rect) {
        return renderProgressive(settings, targetFramebuffer, rect, ProgressiveOptions{});
    }
    // Starts every progressive picture afresh on its next call (the scene or a cone map changed).
    void restartProgressive();
    // The cost model's current estimate: GL nanoseconds per pixel per work unit (a view ray or a
    // shadowed light), calibrated from the measured chunks.
    double progressiveCostNanoseconds() const;

    // Fills a target with a linear colour (shown before any scene is loaded).
    void clearTarget(unsigned framebuffer, const glm::vec3& linearColor);

    // Read-backs of the last frame, row 0 = top of the picture.
    Image readRadiance() const;                       // RGBA linear, A = coverage
    // The progressive picture of `view` once complete (RGBA linear, A = coverage, row 0 at the
    // top): the sum of every light, equal to render()'s radiance up to summation order. Empty
    // while it is not complete.
    Image readProgressiveRadiance(int view = 0) const;
    Image readDisplay(unsigned framebuffer) const;    // RGB in [0,1], sRGB-encoded: the last frame's rect
    Image readRays() const;                           // entry.u, entry.v, step.u, step.v
    Image readHits() const;                           // hit.u, hit.v, hit.t, valid
    Image readFetches() const;                        // depth fetches of each pixel's view ray
    // Of the hits pass: the triangle (index + 1; 0 where nothing was drawn) and the
    // barycentrics b1, b2 of each pixel's entry point (b0 = 1 − b1 − b2). Exact up to float
    // rounding, the triangle index below 2^24.
    Image readMeshHits() const;

    // Compiles every method's program now (otherwise they compile on first use).
    void compileAll();

    // Releases GL objects; call with the context current, before it is destroyed. Idempotent.
    void release();

    // The context the renderer was initialized in, for GL objects made beside it
    // (OffscreenTarget). Null before initialize().
    std::shared_ptr<const GlContext> glContext() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

// An offscreen RGBA8 framebuffer to render the display image into (headless use), made in the
// renderer's context (initialize() it first). Its GL objects follow the renderer's rule: they
// are deleted with the target when that context is current.
class OffscreenTarget {
public:
    explicit OffscreenTarget(Renderer& renderer);
    ~OffscreenTarget();
    OffscreenTarget(const OffscreenTarget&) = delete;
    OffscreenTarget& operator=(const OffscreenTarget&) = delete;
    void resize(int width, int height);
    unsigned framebuffer() const;

private:
    struct Impl;
    std::unique_ptr<Impl> d;
};

}  // namespace relievo::render
