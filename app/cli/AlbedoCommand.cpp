// relievo-cli albedo: albedo from a flash / no-flash pair and a calibration image.
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/image/Albedo.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/OutputSet.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace relievo::cli {

namespace {

struct AlbedoArgs {
    std::string flash, noFlash, calibration, output;
};

int runAlbedo(const AlbedoArgs& a) {
    requireExtension("-o", a.output, {".exr", ".png", ".tif", ".tiff"});
    // Integer inputs are sRGB-decoded, integer outputs sRGB-encoded (docs/ALGORITHMS.md §2).
    OutputSet outputs;
    outputs.add(a.output);
    const Image f = readColorImage(a.flash), d = readColorImage(a.noFlash), c = readColorImage(a.calibration);
    const AlbedoResult res = albedoFromFlash(f, d, c, a.flash, a.noFlash, a.calibration);
    outputs.write(a.output, [&](const std::string& tmp) { saveAlbedo(tmp, res.albedo); });
    outputs.commit();
    if (res.undefinedPixels)
        std::cerr << "relievo-cli: warning: '" << a.calibration << "': " << res.undefinedPixels
                  << " pixels have no calibration signal (<= 0); their albedo is 0\n";
    std::cout << "wrote " << a.output << "\n";
    return 0;
}

}  // namespace

void addAlbedoCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<AlbedoArgs>();
    auto* sub = app.add_subcommand("albedo", "Albedo from a flash / no-flash pair and a calibration image");
    sub->add_option("--flash", a->flash, "Image lit by the flash (EXR linear; integer files are sRGB)")->required();
    sub->add_option("--noflash", a->noFlash, "Image without flash (EXR linear; integer files are sRGB)")->required();
    sub->add_option("--calibration", a->calibration, "Flash image of a white Lambertian target")->required();
    sub->add_option("-o,--output", a->output, "Output albedo (.exr linear float, or .png/.tif 16-bit sRGB)")->required();
    addMaxPixelsOption(sub);
    commands.push_back({sub, [a] { return runAlbedo(*a); }, [a] { return std::vector<std::string>{a->flash, a->noFlash, a->calibration}; }});
}

}  // namespace relievo::cli
