// relievo-cli lights: median-cut lights from a probe, through the scene's environment builder
// (the same light count clamp and the same lights as `render` and the studio).
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/Progress.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/OutputSet.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/scene/Scene.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

namespace relievo::cli {

namespace {

// Times the median cut inside the environment build: medianCut reports 0 as it starts and 1 once
// its lights are summed, after the probe is decoded and before the SH9 and integral passes. The
// last 0 before the first 1 starts the clock.
class CutClock : public Progress {
public:
    void report(double fraction) override {
        const auto now = std::chrono::steady_clock::now();
        if (ended_) return;
        if (fraction == 0.0) start_ = now, started_ = true;
        else if (fraction == 1.0 && started_) end_ = now, ended_ = true;
    }
    bool cancelled() const override { return false; }
    bool measured() const { return ended_; }
    double milliseconds() const { return std::chrono::duration<double, std::milli>(end_ - start_).count(); }

private:
    std::chrono::steady_clock::time_point start_, end_;
    bool started_ = false, ended_ = false;
};

struct LightsArgs {
    std::string probe, output, exr, overlay, sampler = "median-cut";
    int count = 128;
    bool sky = false;
};

int runLights(const LightsArgs& a) {
    if (a.sampler != "median-cut") throw Error("--sampler: only median-cut is available, got '" + a.sampler + "'");
    if (a.probe.empty() && !a.sky) throw Error("lights: give --probe or --sky");
    requireExtension("-o", a.output, {".json"});
    if (!a.exr.empty()) requireExtension("--exr", a.exr, {".exr"});
    if (!a.overlay.empty()) requireExtension("--overlay", a.overlay, {".png"});
    // All or nothing: the JSON, the EXR and the overlay are renamed into place together.
    OutputSet outputs;
    outputs.add(a.output);
    if (!a.exr.empty()) outputs.add(a.exr);
    if (!a.overlay.empty()) outputs.add(a.overlay);
    Project project;  // the probe panel's inputs: the sky at its default sun, or the file
    project.probe.demoSky = a.sky;
    project.probe.probePath = a.sky ? std::string() : a.probe;
    project.probe.lightCount = a.count;
    CutClock clock;
    const scene::Environment env = scene::buildEnvironment(*scene::environmentKey(project), &clock);
    warn(env.warnings);
    LightSet lights = *env.lights;
    lights.probe = a.sky ? "procedural sky" : a.probe;
    outputs.write(a.output, [&](const std::string& tmp) { saveLightSetJson(lights, tmp); });
    if (!a.exr.empty()) outputs.write(a.exr, [&](const std::string& tmp) { saveLightSetExr(lights, tmp); });
    if (!a.overlay.empty())
        outputs.write(a.overlay, [&](const std::string& tmp) {
            writeImage(tmp, scene::buildProbePreview(env, 0.0, env.probe->width), {PixelFormat::UInt8});
        });
    outputs.commit();
    // The time is the median cut's alone (band table, splits, per-region sums), not the decoding.
    if (clock.measured())
        std::printf("%d lights from %dx%d: median cut in %.2f ms (the probe's decoding not included); wrote %s\n",
                    int(lights.lights.size()), env.probe->width, env.probe->height, clock.milliseconds(), a.output.c_str());
    else
        std::printf("%d lights from %dx%d; wrote %s\n", int(lights.lights.size()), env.probe->width, env.probe->height,
                    a.output.c_str());
    return 0;
}

}  // namespace

void addLightsCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<LightsArgs>();
    auto* sub = app.add_subcommand("lights", "Median-cut lights from an HDR probe (ALGORITHMS.md §5); prints the median cut's "
                                              "time (band table, splits, region sums; not the probe's decoding)");
    sub->add_option("--probe", a->probe, "Lat-long probe (EXR, HDR, float TIFF)");
    sub->add_flag("--sky", a->sky, "Use the procedural demo sky");
    sub->add_option("--count", a->count, "Number of lights (1.." + std::to_string(limits::maxMedianCutLights) + ")")
        ->check(rangeOf(Param::LightCount))
        ->capture_default_str();
    sub->add_option("--sampler", a->sampler, "median-cut")->capture_default_str();
    sub->add_option("-o,--output", a->output, "Light set as JSON")->required();
    sub->add_option("--exr", a->exr, "Also as an n x 2 float EXR (row 0 directions, row 1 powers)");
    sub->add_option("--overlay", a->overlay, "Regions and lights drawn on the tone-mapped probe (PNG)");
    addMaxPixelsOption(sub);
    commands.push_back({sub, [a] { return runLights(*a); }, [a] { return std::vector<std::string>{a->probe}; }});
}

}  // namespace relievo::cli
