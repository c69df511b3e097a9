// relievo-cli normals: a normal map from a depth map.
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"
#include "core/io/OutputSet.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace relievo::cli {

namespace {

struct NormalsArgs {
    std::string depth, output;
    double depthScale = 0.075;
    bool tiling = false;
    DepthFlags flags;
};

int runNormals(const NormalsArgs& a) {
    requireExtension("-o", a.output, {".png", ".exr"});
    OutputSet outputs;
    outputs.add(a.output);
    DepthMap dm = loadDepthMap(a.depth, a.flags.options());
    warn(dm.warnings);
    const Image n = computeNormals(dm.depth, a.depthScale, a.tiling);
    outputs.write(a.output, [&](const std::string& tmp) {
        if (fileExtension(a.output) == ".png") writeImage(tmp, encodeNormalsUnsigned(n), {PixelFormat::UInt16, {}});
        else writeImage(tmp, n, {PixelFormat::Float, {"R", "G", "B"}});
    });
    outputs.commit();
    std::cout << "wrote " << a.output << "\n";
    return 0;
}

}  // namespace

void addNormalsCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<NormalsArgs>();
    auto* sub = app.add_subcommand("normals", "Normal map from a depth map (Sobel, ALGORITHMS.md §2)");
    sub->add_option("--depth", a->depth, "Depth map")->required();
    a->flags.add(sub);
    sub->add_option("--depth-scale", a->depthScale, "Relief depth in plane widths")->check(CLI::PositiveNumber)->capture_default_str();
    sub->add_flag("--tiling", a->tiling, "Wrap at the edges (tiling texture)");
    sub->add_option("-o,--output", a->output, "Output: .png (16-bit (n+1)/2) or .exr (float n)")->required();
    commands.push_back({sub, [a] { return runNormals(*a); }, [a] { return std::vector<std::string>{a->depth}; }});
}

}  // namespace relievo::cli
