// relievo-cli: batch and headless front end (OSMesa, no display needed).
#include "cli/Parsing.hpp"
#include "core/image/Albedo.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/image/ColorMap.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/Error.hpp"
#include "core/relief/HitAccuracy.hpp"
#include "core/image/ImageIO.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/image/NormalMap.hpp"
#include "core/lighting/Probe.hpp"
#include "core/project/Project.hpp"
#include "core/relief/ReliefInputs.hpp"
#include "render/HeadlessContext.hpp"
#include "render/Renderer.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <unistd.h>

#include <mutex>

namespace fs = std::filesystem;
using namespace relievo;

namespace {

// A progress bar on stderr when it is a terminal.
class TerminalProgress : public Progress {
public:
    explicit TerminalProgress(std::string label) : label_(std::move(label)), tty_(::isatty(2)) {}
    ~TerminalProgress() override {
        if (tty_ && shown_) std::fprintf(stderr, "\n");
    }
    void report(double f) override {
        if (!tty_) return;
        const int pct = int(f * 100.0);
        if (pct == last_) return;
        last_ = pct;
        shown_ = true;
        const int bars = pct * 30 / 100;
        std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), bars, "==============================", 30 - bars, "", pct);
        std::fflush(stderr);
    }
    bool cancelled() const override { return false; }

private:
    std::string label_;
    bool tty_;
    bool shown_ = false;
    int last_ = -1;
};

void warn(const std::vector<std::string>& warnings) {
    for (const auto& w : warnings) std::cerr << "relievo-cli: warning: " << w << "\n";
}

void requireExtension(const std::string& option, const std::string& path, std::initializer_list<const char*> allowed) {
    const std::string ext = fileExtension(path);
    for (const char* a : allowed)
        if (ext == a) return;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : " or ") + std::string(a);
    throw Error(option + ": '" + path + "' must end in " + list);
}

struct DepthFlags {
    bool invert = false, normalise = false;
    std::string channel;
    int maxSize = 16384;
    void add(CLI::App* app) {
        app->add_flag("--invert", invert, "Depth = 1 - value (for white-is-high height maps)");
        app->add_flag("--normalise", normalise, "Rescale the depth's min..max to [0,1] instead of clamping");
        app->add_option("--channel", channel, "Depth channel by name or index (R, G, B, A, Y, 0..)");
        app->add_option("--max-size", maxSize, "Refuse images with a side over this many pixels")
            ->check(CLI::Range(1, 1 << 20))
            ->capture_default_str();
    }
    DepthOptions options() const {
        DepthOptions o;
        o.invert = invert;
        o.normalise = normalise;
        o.channel = channel;
        o.limits.maxDimension = maxSize;
        return o;
    }
};

struct RenderArgs {
    ReliefInputOptions inputs;
    DepthFlags depth;
    std::string method = "relief";
    StepCounts steps;
    std::string camera = "30,60,1.6";
    double fov = 45.0;
    std::string light = "135,45";
    std::string lightColor = "1,1,1";
    float ambient = 0.1f, specular = 0.3f, shininess = 32.0f;
    std::string shadows = "on";
    float exposure = 0.0f;
    std::string toneMap = "clamp";
    std::string size = "800x800";
    std::string output, hits;
    std::string project;
    std::string cone;
    // Environment lighting
    std::string probe, lightSet, placement = "floor";
    bool sky = false, sh9 = false;
    int lights = 128;
    double probeRotation = 0.0;
    SkyParameters skyParameters;
    std::string sun;
    bool probeBackground = false;
};

// The probe of --probe (a file) or --sky (the procedural demo sky, 1024 x 512).
Image probeImageFor(const std::string& path, bool sky, std::vector<std::string>& warnings, const SkyParameters& sp = {}) {
    if (sky) return makeSkyProbe(2 * demoSkyHeight, demoSkyHeight, sp);
    Probe p = loadProbe(path);
    warnings = p.warnings;
    return std::move(p.radiance);
}



void addStepOptions(CLI::App* app, StepCounts& steps) {
    app->add_option("--linear", steps.linear, "Linear search steps")->check(CLI::Range(1, maxStepCount))->capture_default_str();
    app->add_option("--binary", steps.binary, "Binary search halvings")->check(CLI::Range(0, 30))->capture_default_str();
    app->add_option("--secant", steps.secant, "Secant steps (interval mapping)")->check(CLI::Range(0, maxStepCount))->capture_default_str();
    app->add_option("--iterations", steps.iterations, "Iterative parallax iterations")->check(CLI::Range(0, maxStepCount))->capture_default_str();
    app->add_option("--cone-steps", steps.cone, "Cone steps (cone methods)")->check(CLI::Range(0, maxStepCount))->capture_default_str();
}

render::RenderSettings settingsFrom(const RenderArgs& a, int& width, int& height) {
    render::RenderSettings s;
    auto m = parseMethod(a.method);
    if (!m) throw Error("--method: unknown method '" + a.method + "' (one of: " + methodList() + ")");
    s.method = *m;
    s.steps = a.steps;
    s.depthScale = a.inputs.depthScale;
    s.tiling = a.inputs.tiling;
    auto cam = cli::parseNumberList("--camera", a.camera, 3, 3, "AZ,EL,DIST (degrees, degrees, plane widths)");
    if (cam[1] <= 0.0 || cam[1] > 90.0) throw Error("--camera: elevation must be in (0, 90] degrees, got '" + a.camera + "'");
    if (cam[2] <= 0.0) throw Error("--camera: distance must be positive, got '" + a.camera + "'");
    s.camera.azimuth = cam[0], s.camera.elevation = cam[1], s.camera.distance = cam[2];
    if (a.fov <= 0.0 || a.fov >= 180.0) throw Error("--fov: must be between 0 and 180 degrees");
    s.camera.fovY = a.fov;
    auto light = cli::parseNumberList("--light", a.light, 2, 3, "AZ,EL or AZ,EL,DIST");
    s.light.azimuth = light[0], s.light.elevation = light[1];
    if (light.size() == 3) {
        if (light[2] <= 0.0) throw Error("--light: distance must be positive, got '" + a.light + "'");
        s.light.isPoint = true;
        s.light.distance = light[2];
    }
    auto lc = cli::parseNumberList("--light-color", a.lightColor, 3, 3, "R,G,B (linear, >= 0)");
    for (double c : lc)
        if (c < 0) throw Error("--light-color: components must be >= 0, got '" + a.lightColor + "'");
    s.light.color = glm::vec3(float(lc[0]), float(lc[1]), float(lc[2]));
    s.material = {a.ambient, a.specular, a.shininess};
    if (a.shadows != "on" && a.shadows != "off") throw Error("--shadows: expected on or off, got '" + a.shadows + "'");
    s.shadows = a.shadows == "on";
    s.exposure = a.exposure;
    if (a.toneMap == "clamp") s.toneMap = render::ToneMap::Clamp;
    else if (a.toneMap == "reinhard") s.toneMap = render::ToneMap::Reinhard;
    else if (a.toneMap == "aces") s.toneMap = render::ToneMap::Aces;
    else throw Error("--tonemap: expected clamp, reinhard or aces, got '" + a.toneMap + "'");
    cli::parseSize("--size", a.size, 16384, width, height);
    return s;
}

Image hitsImage(const Image& rays, const Image& hits) {
    Image out(rays.width, rays.height, 8);
    for (int y = 0; y < rays.height; ++y)
        for (int x = 0; x < rays.width; ++x)
            for (int c = 0; c < 4; ++c) {
                out.at(x, y, c) = rays.at(x, y, c);
                out.at(x, y, 4 + c) = hits.at(x, y, c);
            }
    return out;
}
const std::vector<std::string> hitChannelNames = {"entry.u", "entry.v", "step.u", "step.v",
                                                  "hit.u",   "hit.v",   "hit.depth", "hit.valid"};

int renderWith(const RenderArgs& a, const render::RenderSettings& s, const ReliefInputs& inputs, const Image& cone,
               ConeKind kind, int width, int height);

int runRender(RenderArgs& a) {
    int width = 0, height = 0;
    render::RenderSettings s;
    if (!a.project.empty()) {
        // The project supplies the model and every parameter; only the outputs and size are ours.
        Project project = loadProjectFile(a.project);
        for (const MissingInput& m : missingInputs(project))
            throw Error("'" + a.project + "': its " + m.role + " image '" + m.path + "' was not found");
        s = project.render;
        a.inputs = reliefInputOptions(project);
        if (project.render.lighting != LightingMode::PointLight && project.probe.hasSource()) {
            a.probe = project.probe.demoSky ? std::string() : project.probe.probePath;
            a.sky = project.probe.demoSky;
            a.skyParameters.sunAzimuth = project.probe.sunAzimuth;
            a.skyParameters.sunElevation = project.probe.sunElevation;
            a.skyParameters.turbidity = project.probe.turbidity;
            a.lightSet = project.probe.lightSetPath;
            a.lights = project.probe.lightCount;
            a.sh9 = project.render.lighting == LightingMode::SH9;
            a.placement = project.render.probeOnFloor ? "floor" : "wall";
            a.probeBackground = project.render.environmentBackground;
            a.probeRotation = project.render.probeRotation;
        }
        cli::parseSize("--size", a.size, 16384, width, height);
    } else {
        s = settingsFrom(a, width, height);
        a.inputs.depth = a.depth.options();
        if (!a.sun.empty()) {
            auto sun = cli::parseNumberList("--sun", a.sun, 2, 2, "AZ,EL in degrees");
            a.skyParameters.sunAzimuth = sun[0], a.skyParameters.sunElevation = sun[1];
        }
    }
    requireExtension("-o", a.output, {".png", ".exr"});
    checkOutputPath(a.output);
    if (!a.hits.empty()) {
        requireExtension("--hits", a.hits, {".exr"});
        checkOutputPath(a.hits);
    }
    if (!a.cone.empty()) requireExtension("--cone", a.cone, {".exr"});
    Image cone;
    if (methodUsesConeMap(s.method) && !a.cone.empty()) {
        // Depth and cones from the file; normals are recomputed at this render's depth scale.
        ConeMapFile file = readConeMapFile(a.cone);
        const bool wantRelaxed = methodNeedsRelaxedCones(s.method);
        if (!wantRelaxed && file.kind == ConeKind::Relaxed)
            throw Error("--cone: '" + a.cone + "' holds relaxed cones, which are unsafe for cone-conservative");
        if (wantRelaxed && file.kind == ConeKind::Conservative)
            warn({"'" + a.cone + "' holds conservative cones: " + std::string(methodName(s.method)) +
                  " will be correct but slower than with relaxed cones"});
        if (!a.inputs.depthPath.empty() || a.inputs.demo) {
            ReliefInputs given = loadReliefInputs(a.inputs);
            if (hashDepth(given.depth) != file.sourceHash)
                throw Error("--cone: '" + a.cone + "' was not made from this depth map (its source hash differs)");
        }
        a.inputs.depthPath.clear();
        a.inputs.demo = false;
        ReliefInputs in;
        in.depth = file.depth;
        in.normals = computeNormals(file.depth, s.depthScale, s.tiling);
        if (!a.inputs.colorPath.empty()) {
            ColorMap cm = loadColorMap(a.inputs.colorPath, a.inputs.depth.limits);
            if (!sameAspect(in.depth.width, in.depth.height, cm.rgba.width, cm.rgba.height))
                throw Error("'" + a.inputs.colorPath + "': the colour map's aspect differs from the cone map's");
            in.color = std::move(cm.rgba);
        }
        cone = std::move(file.cone);
        return renderWith(a, s, in, cone, file.kind, width, height);
    }
    ReliefInputs inputs = loadReliefInputs(a.inputs);
    warn(inputs.warnings);
    if (methodUsesConeMap(s.method)) {
        ConeCache cache;
        ConeMapOptions co;
        co.kind = methodNeedsRelaxedCones(s.method) ? ConeKind::Relaxed : ConeKind::Conservative;
        co.tiling = s.tiling;
        TerminalProgress bar("cone map");
        cone = coneMapFor(inputs.depth, co, &cache, &bar);
        return renderWith(a, s, inputs, cone, co.kind, width, height);
    }
    return renderWith(a, s, inputs, cone, ConeKind::Relaxed, width, height);
}

int renderWith(const RenderArgs& a, const render::RenderSettings& s, const ReliefInputs& inputs, const Image& cone,
               ConeKind kind, int width, int height) {
    render::HeadlessContext context;
    render::Renderer renderer;
    renderer.initialize(render::HeadlessContext::loader());
    renderer.setScene({inputs.depth, inputs.normals, inputs.color, cone, kind});
    render::RenderSettings settings = s;
    if (!a.probe.empty() || a.sky || !a.lightSet.empty()) {
        if (a.placement != "floor" && a.placement != "wall")
            throw Error("--placement: expected floor or wall, got '" + a.placement + "'");
        settings.probeOnFloor = a.placement == "floor";
        settings.probeRotation = a.probeRotation;
        std::vector<std::string> warnings;
        if (!a.lightSet.empty()) {
            renderer.setLightSet(loadLightSetFile(a.lightSet));
            settings.lighting = LightingMode::LightSet;
        }
        if (!a.probe.empty() || a.sky) {
            const Image probe = probeImageFor(a.probe, a.sky, warnings, a.skyParameters);
            warn(warnings);
            renderer.setSH9(projectSH9(probe));
            if (a.probeBackground) {
                renderer.setEnvironmentImage(probe);
                settings.environmentBackground = true;
            }
            if (a.sh9) {
                settings.lighting = LightingMode::SH9;
            } else if (a.lightSet.empty()) {
                renderer.setLightSet(medianCut(probe, a.lights).lights);
                settings.lighting = LightingMode::LightSet;
            }
        } else if (a.sh9) {
            throw Error("--sh9: needs --probe or --sky");
        }
    }
    render::OffscreenTarget target(renderer);
    target.resize(width, height);
    renderer.render(settings, target.framebuffer(), width, height, !a.hits.empty());
    // Both files are complete in memory before either is written.
    Image picture = fileExtension(a.output) == ".png" ? renderer.readDisplay(target.framebuffer()) : renderer.readRadiance();
    Image hits;
    if (!a.hits.empty()) hits = hitsImage(renderer.readRays(), renderer.readHits());
    writeImage(a.output, picture,
               {fileExtension(a.output) == ".png" ? PixelFormat::UInt8 : PixelFormat::Float,
                fileExtension(a.output) == ".png" ? std::vector<std::string>{} : std::vector<std::string>{"R", "G", "B", "A"}});
    if (!a.hits.empty()) {
        try {
            writeImage(a.hits, hits, {PixelFormat::Float, hitChannelNames});
        } catch (const Error&) {
            std::error_code ec;
            fs::remove(a.output, ec);  // a failed command leaves no output behind
            throw;
        }
    }
    renderer.release();
    std::cout << "wrote " << a.output << (a.hits.empty() ? "" : " and " + a.hits) << "\n";
    return 0;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

// Writes `doc` to `path` atomically.
void writeJsonFile(const std::string& path, const nlohmann::json& doc) { writeFileAtomically(path, doc.dump(2) + "\n"); }

// The benchmarks' scene: the demo wall with both kinds of cone map, in a headless context.
struct BenchScene {
    ReliefInputs inputs;
    HeightField field;
    render::HeadlessContext context;
    render::Renderer renderer;
    std::unique_ptr<render::OffscreenTarget> target;
    int width = 0, height = 0;

    BenchScene(const std::string& size, const std::string& jsonPath) {
        cli::parseSize("--size", size, 16384, width, height);
        if (!jsonPath.empty()) checkOutputPath(jsonPath);
        ReliefInputOptions io;
        io.demo = true;
        inputs = loadReliefInputs(io);
        field = HeightField(inputs.depth, false);
        ConeCache cache;
        ConeMapOptions conservative;
        conservative.kind = ConeKind::Conservative;
        renderer.initialize(render::HeadlessContext::loader());
        renderer.setScene({inputs.depth, inputs.normals, inputs.color, coneMapFor(inputs.depth, {}, &cache)});
        renderer.setConeMap(coneMapFor(inputs.depth, conservative, &cache), ConeKind::Conservative);
        renderer.compileAll();
        target = std::make_unique<render::OffscreenTarget>(renderer);
        target->resize(width, height);
    }
    ~BenchScene() {
        target.reset();
        renderer.release();
    }
};

int runBench(const std::string& size, int frames, const std::string& jsonPath) {
    BenchScene scene(size, jsonPath);
    const int width = scene.width, height = scene.height;
    ReliefInputs& inputs = scene.inputs;
    HeightField& field = scene.field;
    render::Renderer& renderer = scene.renderer;
    render::OffscreenTarget& target = *scene.target;
    nlohmann::json results = nlohmann::json::array();
    std::printf("Relievo bench: %dx%d, %d frames per method, one distant light, demo wall %dx%d\n", width, height,
                frames, inputs.depth.width, inputs.depth.height);
    std::printf("GL: %s | %s\n", renderer.glRendererName().c_str(), renderer.glVersion().c_str());
    std::printf("%-20s %12s %12s %10s %14s %14s\n", "method", "gpu ms", "wall ms", "fps", "hits<=1 texel", "mean err tx");
    for (Method m : allMethods) {
        render::RenderSettings s;
        s.method = m;
        for (int i = 0; i < 2; ++i) renderer.render(s, target.framebuffer(), width, height);  // warm-up
        std::vector<double> gpu, wall;
        for (int i = 0; i < frames; ++i) {
            auto t0 = std::chrono::steady_clock::now();
            auto st = renderer.render(s, target.framebuffer(), width, height);  // waits for the timer result
            auto t1 = std::chrono::steady_clock::now();
            gpu.push_back(st.gpuMilliseconds);
            wall.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        }
        renderer.render(s, target.framebuffer(), width, height, true);
        HitAccuracy acc = measureHits(renderer.readRays(), renderer.readHits(), field);
        const double g = median(gpu), w = median(wall);
        std::printf("%-20s %12.2f %12.2f %10.1f %13.1f%% %14.3f\n", std::string(methodName(m)).c_str(), g, w,
                    1000.0 / w, 100.0 * acc.fractionWithinOneTexel, acc.meanErrorTexels);
        results.push_back({{"method", methodName(m)},
                           {"gpu_ms_median", g},
                           {"wall_ms_median", w},
                           {"fps", 1000.0 / w},
                           {"hits_within_one_texel", acc.fractionWithinOneTexel},
                           {"mean_error_texels", acc.meanErrorTexels}});
    }
    if (!jsonPath.empty()) {
        nlohmann::json doc = {{"size", {width, height}},
                              {"frames", frames},
                              {"gl_renderer", renderer.glRendererName()},
                              {"gl_version", renderer.glVersion()},
                              {"methods", results}};
        writeJsonFile(jsonPath, doc);
        std::printf("wrote %s\n", jsonPath.c_str());
    }
    return 0;
}

// The cone methods' comparison: relief, interval and the cone methods at EL 15, 45 and 90, at the default
// steps and at equal numbers of depth fetches (each method's main step count tuned so its mean
// fetches per pixel match relief mapping's at the defaults).
int runCompare(const std::string& size, int frames, const std::string& jsonPath) {
    BenchScene scene(size, jsonPath);
    const int width = scene.width, height = scene.height;
    render::Renderer& renderer = scene.renderer;
    render::OffscreenTarget& target = *scene.target;
    const HeightField& field = scene.field;
    struct Result {
        double ms, within, meanError, fetches;
    };
    auto measure = [&](const render::RenderSettings& s, bool timed) {
        Result r{0, 0, 0, 0};
        if (timed) {
            std::vector<double> gpu;
            renderer.render(s, target.framebuffer(), width, height);
            for (int i = 0; i < frames; ++i) gpu.push_back(renderer.render(s, target.framebuffer(), width, height).gpuMilliseconds);
            r.ms = median(gpu);
        }
        renderer.render(s, target.framebuffer(), width, height, true);
        const Image rays = renderer.readRays(), hits = renderer.readHits(), fetches = renderer.readFetches();
        HitAccuracy acc = measureHits(rays, hits, field);
        r.within = acc.fractionWithinOneTexel;
        r.meanError = acc.meanErrorTexels;
        double sum = 0;
        for (const PixelHit& p : acc.pixels) sum += fetches.at(p.x, p.y);
        r.fetches = acc.pixels.empty() ? 0 : sum / acc.pixels.size();
        return r;
    };
    const Method methods[] = {Method::Relief, Method::Interval, Method::Cone, Method::ConeSecant, Method::ConeConservative};
    nlohmann::json rows = nlohmann::json::array();
    std::printf("Relievo comparison: %dx%d, %d frames, demo wall, shadows off (fetches of the view ray only)\n", width, height, frames);
    std::printf("%-5s %-18s %-8s %16s %9s %8s %9s | %-10s %9s %8s %9s\n", "EL", "method", "", "steps", "ms", "<=1 tx", "fetches",
                "eq. steps", "ms", "<=1 tx", "fetches");
    for (double el : {15.0, 45.0, 90.0}) {
        render::RenderSettings base;
        base.shadows = false;
        base.camera.elevation = el;
        base.method = Method::Relief;
        const double budget = measure(base, false).fetches;
        for (Method m : methods) {
            render::RenderSettings s = base;
            s.method = m;
            const Result def = measure(s, true);
            // Tune the method's main step count to relief's fetch budget (fetches grow with it).
            render::RenderSettings eq = s;
            int* knob = m == Method::Interval ? &eq.steps.linear : (m == Method::Relief ? &eq.steps.linear : &eq.steps.cone);
            if (m != Method::Relief) {
                int lo = 1, hi = 128;
                while (lo < hi) {
                    const int mid = (lo + hi) / 2;
                    *knob = mid;
                    if (measure(eq, false).fetches < budget) lo = mid + 1;
                    else hi = mid;
                }
                *knob = lo;
                if (lo > 1) {
                    *knob = lo - 1;
                    const double below = measure(eq, false).fetches;
                    *knob = lo;
                    if (std::fabs(below - budget) < std::fabs(measure(eq, false).fetches - budget)) *knob = lo - 1;
                }
            }
            const Result equal = m == Method::Relief ? def : measure(eq, true);
            auto stepsText = [&](const StepCounts& st) {
                if (methodUsesConeMap(m)) return "C" + std::to_string(st.cone);
                return "N" + std::to_string(st.linear);
            };
            std::printf("%-5.0f %-18s %-8s %16s %9.2f %7.1f%% %9.1f | %-10s %9.2f %7.1f%% %9.1f\n", el,
                        std::string(methodName(m)).c_str(), "default", stepsText(s.steps).c_str(), def.ms, 100 * def.within,
                        def.fetches, stepsText(eq.steps).c_str(), equal.ms, 100 * equal.within, equal.fetches);
            rows.push_back({{"elevation", el},
                            {"method", methodName(m)},
                            {"default", {{"gpu_ms", def.ms}, {"within_one_texel", def.within}, {"mean_error_texels", def.meanError}, {"fetches", def.fetches}}},
                            {"equal_fetches", {{"steps", stepsText(eq.steps)}, {"gpu_ms", equal.ms}, {"within_one_texel", equal.within},
                                               {"mean_error_texels", equal.meanError}, {"fetches", equal.fetches}}}});
        }
    }
    if (!jsonPath.empty()) {
        writeJsonFile(jsonPath, {{"size", {width, height}}, {"frames", frames}, {"gl_renderer", renderer.glRendererName()}, {"rows", rows}});
    }
    return 0;
}

// The seed's Table 1: frame time per number of median-cut lights (demo sky) for relief,
// interval and relaxed cone stepping, each light with its relief self-shadow.
int runLightsBench(const std::string& size, int frames, const std::string& jsonPath, const std::string& counts) {
    BenchScene scene(size, jsonPath);
    const Image sky = makeSkyProbe(1024, 512);
    std::vector<int> lightCounts;
    for (double c : cli::parseNumberList("--lights", counts, 1, 16, "a list of light counts"))
        if (c < 1 || c > 4096 || c != std::floor(c)) throw Error("--lights: counts must be whole numbers from 1 to 4096");
        else lightCounts.push_back(int(c));
    const Method methods[] = {Method::Relief, Method::Interval, Method::Cone};
    std::printf("Relievo lights bench: %dx%d, demo wall, procedural sky, floor placement, shadows on\n", scene.width, scene.height);
    std::printf("%8s %14s %14s %14s   (ms per frame, median)\n", "lights", "relief", "interval", "cone");
    nlohmann::json rows = nlohmann::json::array();
    for (int n : lightCounts) {
        scene.renderer.setLightSet(medianCut(sky, n).lights);
        std::printf("%8d", n);
        nlohmann::json row = {{"lights", n}};
        for (Method m : methods) {
            render::RenderSettings s;
            s.method = m;
            s.lighting = LightingMode::LightSet;
            scene.renderer.render(s, scene.target->framebuffer(), scene.width, scene.height);
            std::vector<double> gpu;
            const int runs = std::max(1, frames * 32 / n);
            for (int i = 0; i < runs; ++i)
                gpu.push_back(scene.renderer.render(s, scene.target->framebuffer(), scene.width, scene.height).gpuMilliseconds);
            const double ms = median(gpu);
            std::printf(" %14.1f", ms);
            std::fflush(stdout);
            row[std::string(methodName(m))] = ms;
        }
        std::printf("\n");
        rows.push_back(row);
    }
    if (!jsonPath.empty()) writeJsonFile(jsonPath, {{"size", {scene.width, scene.height}}, {"rows", rows}});
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Relievo command line: relief textures, headless rendering and benchmarks"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "relievo-cli 0.1.0");

    // normals
    std::string nDepth, nOut;
    double nScale = 0.075;
    bool nTiling = false;
    DepthFlags nFlags;
    auto* normals = app.add_subcommand("normals", "Normal map from a depth map (Sobel, ALGORITHMS.md §2)");
    normals->add_option("--depth", nDepth, "Depth map")->required();
    nFlags.add(normals);
    normals->add_option("--depth-scale", nScale, "Relief depth in plane widths")->check(CLI::PositiveNumber)->capture_default_str();
    normals->add_flag("--tiling", nTiling, "Wrap at the edges (tiling texture)");
    normals->add_option("-o,--output", nOut, "Output: .png (16-bit (n+1)/2) or .exr (float n)")->required();

    // relief (packed texture)
    std::string rDepth, rNormals, rOut;
    double rScale = 0.075;
    bool rTiling = false;
    DepthFlags rFlags;
    auto* relief = app.add_subcommand("relief", "Packed relief texture: RGB = normal, A = depth (ALGORITHMS.md §2)");
    relief->add_option("--depth", rDepth, "Depth map")->required();
    rFlags.add(relief);
    relief->add_option("--normals", rNormals, "Supplied normal map (default: Sobel normals of the depth)");
    relief->add_option("--depth-scale", rScale, "Relief depth in plane widths (for Sobel normals)")->check(CLI::PositiveNumber)->capture_default_str();
    relief->add_flag("--tiling", rTiling, "Wrap at the edges (tiling texture)");
    relief->add_option("-o,--output", rOut, "Output: .png (16-bit, RGB = (n+1)/2) or .exr (float, RGB = n)")->required();

    // lights
    std::string lProbe, lOut, lExr, lOverlay, lSampler = "median-cut";
    int lCount = 128;
    bool lSky = false;
    auto* lights = app.add_subcommand("lights", "Median-cut lights from an HDR probe (ALGORITHMS.md §5)");
    lights->add_option("--probe", lProbe, "Lat-long probe (EXR, HDR, float TIFF)");
    lights->add_flag("--sky", lSky, "Use the procedural demo sky");
    lights->add_option("--count", lCount, "Number of lights (1..4096)")->check(CLI::Range(1, 4096))->capture_default_str();
    lights->add_option("--sampler", lSampler, "median-cut")->capture_default_str();
    lights->add_option("-o,--output", lOut, "Light set as JSON")->required();
    lights->add_option("--exr", lExr, "Also as an n x 2 float EXR (row 0 directions, row 1 powers)");
    lights->add_option("--overlay", lOverlay, "Regions and lights drawn on the tone-mapped probe (PNG)");

    // probe sky
    std::string sSun = "40,35", sSize = "1024x512", sOut;
    double sTurbidity = 3.0;
    auto* probeCmd = app.add_subcommand("probe", "Light probes");
    auto* skyCmd = probeCmd->add_subcommand("sky", "Procedural clear sky with a sun (lat-long EXR)");
    probeCmd->require_subcommand(1);
    skyCmd->add_option("--sun", sSun, "Sun azimuth,elevation in degrees (azimuth 0 = the centre column)")->capture_default_str();
    skyCmd->add_option("--turbidity", sTurbidity, "Haze (2 clear .. 10 hazy)")->check(CLI::Range(1.7, 20.0))->capture_default_str();
    skyCmd->add_option("--size", sSize, "WxH, W = 2H")->capture_default_str();
    skyCmd->add_option("-o,--output", sOut, "Output .exr")->required();

    // conemap
    std::string cDepth, cOut, cKind = "relaxed";
    double cScale = 0.075;
    bool cTiling = false;
    int cThreads = 0;
    DepthFlags cFlags;
    auto* conemap = app.add_subcommand("conemap", "Cone map (ALGORITHMS.md §4) as a float EXR: normal.x normal.y cone depth");
    conemap->add_option("--depth", cDepth, "Depth map")->required();
    cFlags.add(conemap);
    conemap->add_option("--kind", cKind, "relaxed or conservative")->capture_default_str();
    conemap->add_flag("--tiling", cTiling, "Tiling texture (cones wrap)");
    conemap->add_option("--depth-scale", cScale, "Depth scale for the stored normals")->check(CLI::PositiveNumber)->capture_default_str();
    conemap->add_option("--threads", cThreads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 1024))->capture_default_str();
    conemap->add_option("-o,--output", cOut,
                        ".exr (float: normal.x normal.y cone depth) or .png (8-bit: RG = (n.xy+1)/2, B = sqrt(cone) rounded down, A = depth)")
        ->required();

    // albedo
    std::string aFlash, aNoFlash, aCal, aOut;
    auto* albedo = app.add_subcommand("albedo", "Albedo from a flash / no-flash pair and a calibration image");
    albedo->add_option("--flash", aFlash, "Linear image lit by the flash")->required();
    albedo->add_option("--noflash", aNoFlash, "Linear image without flash")->required();
    albedo->add_option("--calibration", aCal, "Flash image of a white Lambertian target")->required();
    albedo->add_option("-o,--output", aOut, "Output albedo (.exr, or .png/.tif 16-bit)")->required();

    // render
    RenderArgs r;
    auto* render = app.add_subcommand("render", "Render a relief headless (OSMesa)");
    auto* optProject = render->add_option("--project", r.project, "Render a saved .relievo project (its model and settings)");
    render->add_option("--depth", r.inputs.depthPath, "Depth map (0 = top, 1 = deepest)")->excludes(optProject);
    render->add_flag("--demo", r.inputs.demo, "Use the built-in demo wall instead of --depth/--color")->excludes(optProject);
    render->add_option("--color", r.inputs.colorPath, "Colour map (sRGB integer or linear float)")->excludes(optProject);
    auto* optN = render->add_option("--normals", r.inputs.normalsPath, "Supplied normal map instead of Sobel normals");
    render->add_option("--relief", r.inputs.reliefPath, "Packed relief texture (RGB = normal, A = depth)")->excludes(optN);
    r.depth.add(render);
    render->add_option("--method", r.method, "One of: " + methodList())->capture_default_str();
    addStepOptions(render, r.steps);
    render->add_option("--depth-scale", r.inputs.depthScale, "Relief depth in plane widths")->check(CLI::PositiveNumber)->capture_default_str();
    render->add_option("--camera", r.camera, "AZ,EL,DIST: degrees from +u toward +v, degrees above the plane, plane widths")->capture_default_str();
    render->add_option("--fov", r.fov, "Vertical field of view, degrees")->capture_default_str();
    render->add_option("--light", r.light, "AZ,EL toward a distant light, or AZ,EL,DIST for a point light")->capture_default_str();
    render->add_option("--light-color", r.lightColor, "Light colour R,G,B (linear)")->capture_default_str();
    render->add_option("--ambient", r.ambient, "Ambient term")->check(CLI::NonNegativeNumber)->capture_default_str();
    render->add_option("--specular", r.specular, "Specular strength")->check(CLI::NonNegativeNumber)->capture_default_str();
    render->add_option("--shininess", r.shininess, "Blinn-Phong exponent")->check(CLI::PositiveNumber)->capture_default_str();
    render->add_option("--shadows", r.shadows, "Self-shadows: on or off")->capture_default_str();
    render->add_option("--exposure", r.exposure, "Exposure in EV (PNG output)")->capture_default_str();
    render->add_option("--tonemap", r.toneMap, "Tone curve for PNG: clamp, reinhard or aces")->capture_default_str();
    render->add_flag("--tiling", r.inputs.tiling, "Tiling texture: wrap, no silhouettes");
    render->add_option("--size", r.size, "Image size WxH")->capture_default_str();
    render->add_option("-o,--output", r.output, "Output: .png (tone-mapped sRGB) or .exr (linear radiance, RGBA)")->required();
    render->add_option("--hits", r.hits, "Also write rays and hits as a float EXR");
    render->add_option("--probe", r.probe, "HDR light probe (lat-long EXR/HDR/TIFF): light with median-cut lights");
    render->add_flag("--sky", r.sky, "Light with the procedural demo sky (instead of --probe)");
    render->add_option("--sun", r.sun, "With --sky: sun azimuth,elevation in degrees (default 40,35)");
    render->add_option("--lights", r.lights, "Number of median-cut lights")->check(CLI::Range(1, 4096))->capture_default_str();
    render->add_option("--light-set", r.lightSet, "A saved light set (.json or .exr) instead of sampling the probe");
    render->add_option("--placement", r.placement, "Probe placement: floor (normal to the zenith) or wall")->capture_default_str();
    render->add_option("--probe-rotation", r.probeRotation, "Turn the probe about its z axis, degrees")->capture_default_str();
    render->add_flag("--sh9", r.sh9, "Unshadowed SH9 irradiance of the probe instead of lights");
    render->add_flag("--probe-background", r.probeBackground, "Draw the probe where no relief is");
    render->add_option("--cone", r.cone, "Cone map (from relievo-cli conemap) for the cone methods; default: computed or cached");

    // bench
    std::string bSize = "800x800", bJson;
    int bFrames = 20;
    auto* bench = app.add_subcommand("bench", "Median frame time and hit accuracy per method (demo wall)");
    bench->add_option("--size", bSize, "Viewport WxH")->capture_default_str();
    bench->add_option("--frames", bFrames, "Timed frames per method")->check(CLI::Range(1, 100000))->capture_default_str();
    bench->add_option("--json", bJson, "Also write the results as JSON");
    bool bCompare = false;
    std::string bLights;
    bench->add_option("--lights", bLights, "Light counts, e.g. 32,64,128,256,512,1024: the seed's Table 1 (sky probe)");
    bench->add_flag("--compare", bCompare, "Relief, interval and cone methods at EL 15/45/90, default and equal fetches");

    // demo
    std::string dOut;
    auto* demo = app.add_subcommand("demo", "Write the demo scene's depth and colour images");
    demo->add_option("-o,--output", dOut, "Folder (created if missing)")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 2;  // every usage error alike; failures of the work itself exit 1
    }

    try {
        if (*normals) {
            requireExtension("-o", nOut, {".png", ".exr"});
            checkOutputPath(nOut);
            DepthMap dm = loadDepthMap(nDepth, nFlags.options());
            warn(dm.warnings);
            Image n = computeNormals(dm.depth, nScale, nTiling);
            if (fileExtension(nOut) == ".png") writeImage(nOut, encodeNormalsUnsigned(n), {PixelFormat::UInt16, {}});
            else writeImage(nOut, n, {PixelFormat::Float, {"R", "G", "B"}});
            std::cout << "wrote " << nOut << "\n";
        } else if (*relief) {
            requireExtension("-o", rOut, {".png", ".exr"});
            checkOutputPath(rOut);
            ReliefInputOptions io;
            io.depthPath = rDepth;
            io.normalsPath = rNormals;
            io.depth = rFlags.options();
            io.depthScale = rScale;
            io.tiling = rTiling;
            ReliefInputs in = loadReliefInputs(io);
            warn(in.warnings);
            if (in.normals.width != in.depth.width || in.normals.height != in.depth.height)
                throw Error("'" + rNormals + "': the normal map must have the depth map's size to be packed with it");
            const bool png = fileExtension(rOut) == ".png";
            writeImage(rOut, packRelief(in.normals, in.depth, png), {png ? PixelFormat::UInt16 : PixelFormat::Float, {}});
            std::cout << "wrote " << rOut << "\n";
        } else if (*lights) {
            if (lSampler != "median-cut") throw Error("--sampler: only median-cut is available, got '" + lSampler + "'");
            if (lProbe.empty() && !lSky) throw Error("lights: give --probe or --sky");
            requireExtension("-o", lOut, {".json"});
            checkOutputPath(lOut);
            if (!lExr.empty()) requireExtension("--exr", lExr, {".exr"}), checkOutputPath(lExr);
            if (!lOverlay.empty()) requireExtension("--overlay", lOverlay, {".png"}), checkOutputPath(lOverlay);
            std::vector<std::string> warnings;
            const Image probe = probeImageFor(lProbe, lSky, warnings);
            warn(warnings);
            const auto t0 = std::chrono::steady_clock::now();
            MedianCutResult cut = medianCut(probe, lCount);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            cut.lights.probe = lSky ? "procedural sky" : lProbe;
            saveLightSetJson(cut.lights, lOut);
            if (!lExr.empty()) saveLightSetExr(cut.lights, lExr);
            if (!lOverlay.empty()) writeImage(lOverlay, medianCutOverlay(probe, cut, 0.0), {PixelFormat::UInt8});
            std::printf("%d lights from %dx%d in %.2f ms; wrote %s\n", lCount, probe.width, probe.height, ms, lOut.c_str());
        } else if (*probeCmd) {
            requireExtension("-o", sOut, {".exr"});
            checkOutputPath(sOut);
            auto sun = cli::parseNumberList("--sun", sSun, 2, 2, "AZ,EL in degrees");
            if (sun[1] < -90.0 || sun[1] > 90.0) throw Error("--sun: the elevation must be between -90 and 90 degrees, got '" + sSun + "'");
            int w = 0, h = 0;
            cli::parseSize("--size", sSize, 16384, w, h);
            if (w != 2 * h) throw Error("--size: a lat-long probe is twice as wide as tall, got '" + sSize + "'");
            SkyParameters sp;
            sp.sunAzimuth = sun[0], sp.sunElevation = sun[1], sp.turbidity = sTurbidity;
            r.skyParameters = sp;
            writeImage(sOut, makeSkyProbe(w, h, sp), {PixelFormat::Float, {"R", "G", "B"}});
            std::printf("wrote %s\n", sOut.c_str());
        } else if (*conemap) {
            requireExtension("-o", cOut, {".exr", ".png"});
            checkOutputPath(cOut);
            if (cKind != "relaxed" && cKind != "conservative")
                throw Error("--kind: expected relaxed or conservative, got '" + cKind + "'");
            DepthMap dm = loadDepthMap(cDepth, cFlags.options());
            warn(dm.warnings);
            ConeMapOptions co;
            co.kind = cKind == "relaxed" ? ConeKind::Relaxed : ConeKind::Conservative;
            co.tiling = cTiling;
            co.threads = cThreads;
            TerminalProgress bar("cone map");
            const auto t0 = std::chrono::steady_clock::now();
            ConeMapFile file;
            file.cone = computeConeMap(dm.depth, co, &bar);
            const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            file.depth = dm.depth;
            file.normals = computeNormals(dm.depth, cScale, cTiling);
            file.kind = co.kind;
            file.tiling = cTiling;
            file.sourceHash = hashDepth(dm.depth);
            if (fileExtension(cOut) == ".png")  // 8-bit cone relief texture (ALGORITHMS.md §2)
                writeImage(cOut, packConeRelief8(file), {PixelFormat::UInt8});
            else
                writeConeMapFile(cOut, file);
            std::printf("%s cones for %dx%d in %.3f s; wrote %s\n", coneKindName(co.kind), dm.depth.width, dm.depth.height,
                        seconds, cOut.c_str());
        } else if (*albedo) {
            requireExtension("-o", aOut, {".exr", ".png", ".tif", ".tiff"});
            checkOutputPath(aOut);
            Image f = readImage(aFlash), d = readImage(aNoFlash), c = readImage(aCal);
            AlbedoResult res = albedoFromFlash(f, d, c, aFlash, aNoFlash, aCal);
            if (res.undefinedPixels)
                std::cerr << "relievo-cli: warning: '" << aCal << "': " << res.undefinedPixels
                          << " pixels have no calibration signal (<= 0); their albedo is 0\n";
            writeImage(aOut, res.albedo, {fileExtension(aOut) == ".exr" ? PixelFormat::Float : PixelFormat::UInt16, {}});
            std::cout << "wrote " << aOut << "\n";
        } else if (*render) {
            if (r.project.empty() && r.cone.empty() && !r.inputs.demo && r.inputs.depthPath.empty() && r.inputs.reliefPath.empty())
                throw Error("render: give --depth (or --relief, --cone, --demo or --project)");
            if (!r.cone.empty() && !methodUsesConeMap(parseMethod(r.method).value_or(Method::Relief)))
                throw Error("--cone: the method '" + r.method + "' uses no cone map (choose cone, cone-secant or cone-conservative)");
            return runRender(r);
        } else if (*bench) {
            if (!bLights.empty()) return runLightsBench(bSize, bFrames, bJson, bLights);
            return bCompare ? runCompare(bSize, bFrames, bJson) : runBench(bSize, bFrames, bJson);
        } else if (*demo) {
            std::error_code ec;
            fs::create_directories(dOut, ec);
            if (ec) throw Error("'" + dOut + "': cannot create the folder (" + ec.message() + ")");
            DemoScene scene = makeDemoScene();
            Image srgb = scene.color;
            for (float& v : srgb.pixels) v = linearToSrgb(v);
            const std::string depthPath = (fs::path(dOut) / "demo_depth.png").string();
            const std::string colorPath = (fs::path(dOut) / "demo_color.png").string();
            writeImage(depthPath, scene.depth, {PixelFormat::UInt16, {}});
            writeImage(colorPath, srgb, {PixelFormat::UInt8, {}});
            std::cout << "wrote " << depthPath << " and " << colorPath << "\n";
        }
    } catch (const Error& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "relievo-cli: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
