#pragma once
// Private to render/: Renderer's implementation object, shared by Renderer.cpp (GL resources,
// uploads, passes, the one-shot frame) and RendererProgressive.cpp (the progressive frames:
// light order, batches, tiles, the cost model and the preview). Not installed, not for ui/.
#include "render/Renderer.hpp"

#include "core/Error.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/relief/MaxMip.hpp"
#include "render/Camera.hpp"
#include "render/GlObjects.hpp"
#include "render/GpuTimer.hpp"
#include "render/MeshBuffers.hpp"
#include "render/ShaderInterface.hpp"
#include "render/ShaderLibrary.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>
#include <utility>
#include <vector>

namespace relievo::render {

namespace renderer_detail {
// Columns: the world axes in the probe frame (placement and rotation), padded for std140.
inline void worldToProbeColumns(const RenderSettings& s, float m[12]) {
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
inline void copyVec(float (&dst)[N], const float* src) {
    std::copy(src, src + N, dst);
}

// Plain uniforms beside the frame block (explicit locations, set per pass): the light range of
// relief.frag and the radiance scale of tonemap.frag.
constexpr GLint lightFirstLocation = 1, lightEndLocation = 2;
constexpr GLint radianceScaleLocation = 0;

inline std::string progressiveDefines() {
    return "#define LIGHT_FIRST_LOCATION " + std::to_string(lightFirstLocation) + "\n#define LIGHT_END_LOCATION " +
           std::to_string(lightEndLocation) + "\n#define RADIANCE_SCALE_LOCATION " + std::to_string(radianceScaleLocation) +
           "\n";
}

// --- The progressive frames' cost model (ARCHITECTURE.md, "Progressive frames") ---
// Work is counted in units per pixel: the view ray is 1, each light of a light set 1 with shadows
// (a shadow search costs about what the view ray does) or 0.1 without.
constexpr double shadowlessLightUnits = 0.1;
// Before anything is measured: llvmpipe on a busy 2-core VM (100-500 ns per pixel per shadowed
// light). A faster GPU is measured within the first chunks.
constexpr double priorNanosecondsPerUnit = 300.0;
constexpr double previewBudgetMs = 20.0;  // the preview after a change, at most
constexpr double minPreviewScale = 0.25;
// Tiles are bands across the picture, at least this many rows (multiples of it): llvmpipe bins
// the screen in 64-pixel squares, one thread each, so a band keeps every thread busy where a
// small square would leave all but one idle.
constexpr int bandRows = 8;
constexpr int minBandSegment = 128;  // a band split across, where even bandRows full rows are too many
constexpr int maxBatchLights = 64;  // the display copy is refreshed at least every 64 lights

// The light set's order in a progressive frame: the strongest first (a sun is in the first
// batch), without the lights below the horizon (relief.frag skips them: they add nothing).
struct ProgressiveLight {
    float data[8];  // as the light buffer: direction, power
    double power;   // r + g + b
};

// Horizon-map shadows cost a few multiplications per light (the map is read once per pixel).
constexpr double horizonLightUnits = 0.15;

inline double lightUnits(const RenderSettings& s) {
    if (s.shadows && methodSearches(s.method) && s.shadowMethod == ShadowMethod::Horizon && s.lighting == LightingMode::LightSet)
        return horizonLightUnits;
    return s.shadows && methodSearches(s.method) ? 1.0 : shadowlessLightUnits;
}

// A light's luminance (Rec. 709 weights) and the set's largest: the power cutoff's measure.
inline double lightLuminance(const glm::dvec3& power) { return 0.2126 * power.x + 0.7152 * power.y + 0.0722 * power.z; }
inline double maxLightLuminance(const LightSet& set) {
    double m = 0;
    for (const auto& l : set.lights) m = std::max(m, lightLuminance(l.power));
    return m;
}

}  // namespace renderer_detail

struct Renderer::Impl {
    using Clock = std::chrono::steady_clock;
    // Declared first, destroyed last: every GL owner below points at it.
    std::shared_ptr<GlContext> context;
    bool ready = false;

    GlVertexArray vao;
    // The macrostructure: the model's mesh, or the plane of the depth map's aspect.
    MeshBuffers mesh;
    std::shared_ptr<const Mesh> modelMesh;  // null: the plane
    GlTexture maskTex;                      // a geometry image's hole mask
    double planeAspect = -1.0;              // the aspect of the plane in `mesh` (< 0: not the plane)
    GlTexture depthTex, normalTex, colorTex;
    GlTexture coneTex[2];  // relaxed, conservative: (depth, cone ratio) per texel
    // The depth map of the scene, for the cone textures: the scene itself when the renderer
    // holds it (beginScene), else a copy (setScene, whose caller keeps the scene).
    std::shared_ptr<const SceneTextures> sceneHold;
    Image sceneDepthCopy;
    const Image& sceneDepth() const { return sceneHold ? sceneHold->depth : sceneDepthCopy; }
    // A scene being uploaded in steps (beginScene, continueScene).
    struct SceneUpload {
        std::shared_ptr<const SceneTextures> scene;
        bool held = true;  // false: setScene's caller holds the scene (the depth is copied at the end)
        std::shared_ptr<const MaxMipPyramid> pyramid;
        GlTexture depth, maxmip, normal, color;
        int step = 0;            // the texture or mip chain being uploaded (continueScene's list)
        int level = 0, row = 0;  // where in it
        double done = 0.0, total = 0.0;  // bytes
    };
    std::optional<SceneUpload> upload;
    // A cone map being uploaded in steps (beginConeMap, continueConeMap), per kind.
    struct ConeUpload {
        std::shared_ptr<const Image> cone;
        GlTexture tex;  // made in the first step
        int row = 0;
    };
    std::optional<ConeUpload> coneUpload[2];
    // The minimum-depth pyramid of the depth map (method maxmip): one R32F texture whose GL mip
    // level L is pyramid level L (level 0 padded to powers of two, so every halving is exact).
    GlTexture maxmipTex;
    GlTexture horizonTex;  // the horizon map: S/4 RGBA16F layers (HorizonMap.hpp)
    int horizonSectors = 0;
    int uploadedLightCount = 0;     // lights in lightBuffer (after the cutoff and, on the plane, the horizon)
    double uploadedCutoff = -1.0;
    bool uploadedLayered = false;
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

    // --- Progressive frames ---
    // What a progressive picture depends on; a different key starts it afresh.
    struct ProgressiveKey {
        RenderSettings settings;  // exposure, tone curve and background zeroed: the display pass applies them
        int width = 0, height = 0;
        std::uint64_t content = 0;       // contentGeneration
        std::array<GLuint, 5> textures{};  // the scene's textures: a guard beside restartProgressive()
        bool operator==(const ProgressiveKey&) const = default;
    };
    enum class Showing { Nothing, Preview, Sum };
    struct ProgressiveView {
        std::optional<ProgressiveKey> key;
        RenderSettings settings;  // of the picture (method etc.)
        GlFramebuffer workFbo, previewFbo;
        GlTexture work, shown, preview;  // work: the sum so far; shown: its copy after the last whole batch
        GlRenderbuffer workDepth, previewDepth;  // meshes: the nearest surface of each pixel
        bool depthReady = false;                 // the work target's depth is this picture's
        int w = 0, h = 0, pw = 0, ph = 0;
        Showing showing = Showing::Nothing;
        double previewScale = 1.0;
        bool lightSet = false;
        int lightsTotal = 0, lightsSkipped = 0, lightsDrawable = 0;
        double totalPower = 0.0, shownPower = 0.0, batchPower = 0.0;
        int shownLights = 0;  // drawable lights summed in `shown`
        // The batch being drawn: lights [batchFirst, batchEnd) of the ordered set over a grid of tiles.
        int batchIndex = 0, batchFirst = 0, batchEnd = 0;
        int tileW = 0, tileH = 0, tilesX = 0, tilesY = 0, nextTile = 0;
        bool batchPlanned = false;
        bool complete = false;
        double pictureMs = 0.0;
    };
    std::array<ProgressiveView, 2> progressive;
    std::uint64_t contentGeneration = 1;
    double nsPerUnit = renderer_detail::priorNanosecondsPerUnit;
    // The ordered light set (ProgressiveLight), for the generation and placement it was made for.
    GlBuffer orderedLightBuffer;
    std::vector<double> orderedPower;
    int orderedSkipped = 0;
    std::optional<std::tuple<std::uint64_t, bool, double, double>> orderedFor;
    std::uint64_t lightsGeneration = 0;

    const GladGLContext& gl() const { return context->gl; }

    GlShader compileShader(GLenum type, const std::string& source, const std::string& name);

    GlProgram link(const std::string& vs, const std::string& fs, const std::string& name);

    GLuint program(Method m);

    GlSampler makeSampler(GLint minFilter, GLint magFilter, GLint wrapS, GLint wrapT);

    // `levels` > 1: a mip chain generated from the image.
    GlTexture uploadTexture(const Image& img, GLenum internalFormat, int levels = 1);
    // Image rows [row, ...) into level 0 of `tex` (rows top first, GL's row 0 at the bottom),
    // 16 at a time until `deadline`; true when every row is in.
    bool uploadRows(const GlTexture& tex, const Image& img, int& row, Clock::time_point deadline);
    // The scene upload's finish: its textures become the scene (setScene's effects).
    void finishScene(Renderer& r);

    void ensureFramebuffer(int w, int h);

    void releaseFramebuffer();

    // Deletes every GL object (when the context is current) and forgets the scene's textures.
    void releaseAll();

    Image readTexture(const GlTexture& tex, int channels) const { return readTexture(tex, channels, fboW, fboH); }
    Image readTexture(const GlTexture& tex, int channels, int w, int h) const;

    // --- The passes of one frame ---

    // Environment lights in the world (tangent) frame, re-uploaded when the set or placement changes.
    void uploadLights(const RenderSettings& s);

    // Horizon-map shadows: asked for, shadows on, a light set, and the map there (else: march).
    bool horizonShadowsOn(const RenderSettings& s) const;

    // What the shader's u_lighting says: a light set only when one is loaded.
    int lightingMode(const RenderSettings& s) const;

    FrameBlock frameParameters(const RenderSettings& s, const Rect& rect, double aspect) const;

    void uploadFrameParameters(const FrameBlock& b);

    // The relief into the HDR target: colour (alpha = coverage), or with `hits` the rays, hits
    // and fetch counts of every pixel (no discards).
    // Sums lights [first, end) of `lightsSsbo` (default: every light of the set's buffer), into
    // `framebuffer` (default: the frame's HDR target).
    // `pass`: what relief.frag writes (PASS_COLOR 0, PASS_HITS 1, PASS_DEPTH 2).
    enum Pass : int { ColorPass = 0, HitsPass = 1, DepthPass = 2 };
    void reliefPass(Method method, bool tiling, Pass pass, int first = 0, int end = std::numeric_limits<int>::max(),
                    GLuint lightsSsbo = 0, GLuint framebuffer = 0);

    GLuint coneFor(Method m) const;

    // Whether triangles can cover one another: a model's mesh (the plane is one layer).
    bool layered() const { return planeAspect < 0.0; }

    // Depth testing for a model's mesh: the nearest fragment a pass keeps wins; `func` LEQUAL
    // with writes off for the added passes of a progressive picture over its depth pre-pass.
    void depthState(bool on, GLenum func = GL_LESS, bool write = true);

    void clearDepth(GLuint framebuffer);

    void clearHdrTarget(int width, int height);

    // HDR -> the caller's framebuffer: exposure, tone curve, sRGB, and the background (flat or
    // the probe) where the relief does not cover.
    // `radiance` is the HDR texture shown (the frame's, or a progressive picture's), its
    // radiance multiplied by `radianceScale`.
    void displayPass(unsigned target, const Rect& rect, bool upscaled, bool environmentBackground, GLuint radiance = 0,
                     float radianceScale = 1.0f);

    // The probe background: wraps in φ, clamps at the poles, trilinear over its mip chain.
    void backgroundBinding(bool environmentBackground, GLuint unused);

    // --- Progressive frames (ARCHITECTURE.md, "Progressive frames") ---
    static double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

    ProgressiveKey progressiveKey(const RenderSettings& s, int w, int h) const;

    // The light set, strongest first, without the lights relief.frag skips (below the horizon).
    void orderLights(const RenderSettings& s);

    GlTexture makeFloatTarget(int w, int h);

    GlFramebuffer makeFramebufferFor(const GlTexture& tex, GlRenderbuffer& depth, int w, int h);

    void clearColor(GLuint framebuffer);

    // Units per pixel of one pass over the picture: the view ray, and what is lit with it.
    double passUnits(const ProgressiveView& v, int batchLights) const;

    void startPicture(ProgressiveView& v, const ProgressiveKey& key, const RenderSettings& s);

    // The GL time the rest of the picture is expected to take.
    double predictRemainingMs(const ProgressiveView& v) const;

    // The next batch: lights outer (1, 2, 4, ... up to maxBatchLights of them, fewer when the
    // smallest tile of that many would exceed a chunk's time), tiles inner, each tile sized so
    // that one chunk takes about `chunkMs`.
    void planBatch(ProgressiveView& v, double chunkMs);

    // The next chunk's tile, GL style (rows from the top of the picture down).
    Rect nextTileRect(const ProgressiveView& v) const;

    double predictChunkMs(const ProgressiveView& v) const;

    // Measured chunks move the estimate: up at once (the next chunk must not overrun), down by
    // at most half a chunk (a tile of background costs little and says little of the next).
    void calibrate(double ms, double pixels, double units);

    // One chunk: a tile of the picture, the batch's lights added into the work texture (RGB
    // summed, alpha = coverage kept by MAX). Finished before it returns, so its time is known.
    void drawChunk(ProgressiveView& v);

    // The cheap picture shown at once after a change: a light set's SH9 irradiance (unshadowed),
    // other frames as they are; at the scale whose expected cost fits min(budget, 20 ms).
    void drawPreview(ProgressiveView& v, const Rect& rect, double budgetMs);
};

}  // namespace relievo::render
