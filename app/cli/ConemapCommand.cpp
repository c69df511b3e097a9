// relievo-cli conemap: a cone map exported as a float EXR or an 8-bit cone relief texture.
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/cones/ConeMap.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"
#include "core/io/OutputSet.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

namespace relievo::cli {

namespace {

struct ConemapArgs {
    std::string depth, output, kind = "relaxed";
    double depthScale = 0.075;
    bool tiling = false;
    int threads = 0;
    DepthFlags flags;
};

int runConemap(const ConemapArgs& a) {
    requireExtension("-o", a.output, {".exr", ".png"});
    OutputSet outputs;
    outputs.add(a.output);
    if (a.kind != "relaxed" && a.kind != "conservative")
        throw Error("--kind: expected relaxed or conservative, got '" + a.kind + "'");
    DepthMap dm = loadDepthMap(a.depth, a.flags.options());
    warn(dm.warnings);
    ConeMapOptions co;
    co.kind = a.kind == "relaxed" ? ConeKind::Relaxed : ConeKind::Conservative;
    co.tiling = a.tiling;
    co.threads = a.threads;
    TerminalProgress bar("cone map");
    const auto t0 = std::chrono::steady_clock::now();
    ConeMapFile file;
    file.cone = computeConeMap(dm.depth, co, &bar);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    file.depth = dm.depth;
    file.normals = computeNormals(dm.depth, a.depthScale, a.tiling);
    file.kind = co.kind;
    file.tiling = a.tiling;
    file.sourceHash = hashDepth(dm.depth);
    outputs.write(a.output, [&](const std::string& tmp) {
        if (fileExtension(a.output) == ".png")  // 8-bit cone relief texture (ALGORITHMS.md §2)
            writeImage(tmp, packConeRelief8(file), {PixelFormat::UInt8});
        else
            writeConeMapFile(tmp, file);
    });
    outputs.commit();
    std::printf("%s cones for %dx%d in %.3f s; wrote %s\n", coneKindName(co.kind), dm.depth.width, dm.depth.height,
                seconds, a.output.c_str());
    return 0;
}

}  // namespace

void addConemapCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<ConemapArgs>();
    auto* sub = app.add_subcommand("conemap", "Cone map (ALGORITHMS.md §4) as a float EXR: normal.x normal.y cone depth");
    sub->add_option("--depth", a->depth, "Depth map")->required();
    a->flags.add(sub);
    sub->add_option("--kind", a->kind, "relaxed or conservative")->capture_default_str();
    sub->add_flag("--tiling", a->tiling, "Tiling texture (cones wrap)");
    sub->add_option("--depth-scale", a->depthScale, "Depth scale for the stored normals")->check(CLI::PositiveNumber)->capture_default_str();
    sub->add_option("--threads", a->threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, limits::maxThreads))
        ->capture_default_str();
    sub->add_option("-o,--output", a->output,
                    ".exr (float: normal.x normal.y cone depth) or .png (8-bit: RG = (n.xy+1)/2, B = sqrt(cone) rounded down, A = depth)")
        ->required();
    commands.push_back({sub, [a] { return runConemap(*a); }, [a] { return std::vector<std::string>{a->depth}; }});
}

}  // namespace relievo::cli
