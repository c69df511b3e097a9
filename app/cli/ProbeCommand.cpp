// relievo-cli probe sky: the procedural clear sky as a lat-long EXR (the probe-building
// subcommands are in ProbeBuildCommand.cpp).
#include "cli/Commands.hpp"
#include "cli/Common.hpp"
#include "cli/Parsing.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/OutputSet.hpp"
#include "core/lighting/Probe.hpp"
#include "core/project/Parameters.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>

namespace relievo::cli {

namespace {

struct SkyArgs {
    std::string sun = "40,35", size = "1024x512", output;
    double turbidity = 3.0;
};

int runSky(const SkyArgs& a) {
    requireExtension("-o", a.output, {".exr"});
    OutputSet outputs;
    outputs.add(a.output);
    auto sun = parseNumberList("--sun", a.sun, 2, 2, "AZ,EL in degrees");
    if (sun[1] < -90.0 || sun[1] > 90.0)
        throw Error("--sun: the elevation must be between -90 and 90 degrees, got '" + a.sun + "'");
    int w = 0, h = 0;
    parseSize("--size", a.size, limits::maxImageSide, w, h);
    if (w != 2 * h) throw Error("--size: a lat-long probe is twice as wide as tall, got '" + a.size + "'");
    SkyParameters sp;
    sp.sunAzimuth = sun[0], sp.sunElevation = sun[1], sp.turbidity = a.turbidity;
    const Image sky = makeSkyProbe(w, h, sp);
    outputs.write(a.output, [&](const std::string& tmp) { writeImage(tmp, sky, {PixelFormat::Float, {"R", "G", "B"}}); });
    outputs.commit();
    std::printf("wrote %s\n", a.output.c_str());
    return 0;
}

}  // namespace

void addProbeCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<SkyArgs>();
    auto* probe = app.add_subcommand("probe", "Light probes");
    auto* sky = probe->add_subcommand("sky", "Procedural clear sky with a sun (lat-long EXR)");
    probe->require_subcommand(1);
    sky->add_option("--sun", a->sun, "Sun azimuth,elevation in degrees (azimuth 0 = the centre column)")->capture_default_str();
    sky->add_option("--turbidity", a->turbidity, "Haze (2 clear .. 10 hazy)")->check(CLI::Range(parameter(Param::Turbidity).min, parameter(Param::Turbidity).max))->capture_default_str();
    sky->add_option("--size", a->size, "WxH, W = 2H")->capture_default_str();
    sky->add_option("-o,--output", a->output, "Output .exr")->required();
    commands.push_back({sky, [a] { return runSky(*a); }, {}});
}

}  // namespace relievo::cli
