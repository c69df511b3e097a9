// relievo-cli relief: a packed relief texture (RGB = normal, A = depth).
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/io/InputFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"
#include "core/io/OutputSet.hpp"
#include "core/relief/ReliefInputs.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

namespace relievo::cli {

namespace {

struct ReliefArgs {
    std::string depth, normals, output;
    double depthScale = 0.075;
    bool tiling = false;
    DepthFlags flags;
};

int runRelief(const ReliefArgs& a) {
    requireExtension("-o", a.output, {".png", ".exr"});
    OutputSet outputs;
    outputs.add(a.output);
    ReliefInputOptions io;
    io.depthPath = a.depth;
    io.normalsPath = a.normals;
    io.depth = a.flags.options();
    io.depthScale = a.depthScale;
    io.tiling = a.tiling;
    ReliefInputs in = loadReliefInputs(io);
    warn(in.warnings);
    if (in.normals.width != in.depth.width || in.normals.height != in.depth.height)
        throw Error(quotedPath(a.normals) + ": the normal map must have the depth map's size to be packed with it");
    const bool png = fileExtension(a.output) == ".png";
    outputs.write(a.output, [&](const std::string& tmp) {
        writeImage(tmp, packRelief(in.normals, in.depth, png), {png ? PixelFormat::UInt16 : PixelFormat::Float, {}});
    });
    outputs.commit();
    std::cout << "wrote " << a.output << "\n";
    return 0;
}

}  // namespace

void addReliefCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<ReliefArgs>();
    auto* sub = app.add_subcommand("relief", "Packed relief texture: RGB = normal, A = depth (ALGORITHMS.md §2)");
    sub->add_option("--depth", a->depth, "Depth map")->required();
    a->flags.add(sub);
    sub->add_option("--normals", a->normals, "Supplied normal map (default: Sobel normals of the depth)");
    sub->add_option("--depth-scale", a->depthScale, "Relief depth in plane widths (for Sobel normals)")->check(CLI::PositiveNumber)->capture_default_str();
    sub->add_flag("--tiling", a->tiling, "Wrap at the edges (tiling texture)");
    sub->add_option("-o,--output", a->output, "Output: .png (16-bit, RGB = (n+1)/2) or .exr (float, RGB = n)")->required();
    commands.push_back({sub, [a] { return runRelief(*a); }, [a] { return std::vector<std::string>{a->depth, a->normals}; }});
}

}  // namespace relievo::cli
