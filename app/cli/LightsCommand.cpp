// relievo-cli lights: median-cut lights from a probe, through the scene's environment builder
// (the same light count clamp and the same lights as `render` and the studio).
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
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
    const auto t0 = std::chrono::steady_clock::now();
    const scene::Environment env = scene::buildEnvironment(*scene::environmentKey(project));
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
    std::printf("%d lights from %dx%d in %.2f ms; wrote %s\n", int(lights.lights.size()), env.probe->width,
                env.probe->height, ms, a.output.c_str());
    return 0;
}

}  // namespace

void addLightsCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<LightsArgs>();
    auto* sub = app.add_subcommand("lights", "Median-cut lights from an HDR probe (ALGORITHMS.md §5)");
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
