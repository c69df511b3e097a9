// relievo-cli demo: the demo scene's depth and colour images.
#include "cli/Commands.hpp"

#include "core/Error.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"
#include "core/relief/DemoScene.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

namespace relievo::cli {

namespace fs = std::filesystem;

namespace {

int runDemo(const std::string& folder) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw Error(quotedPath(folder) + ": cannot create the folder (" + ec.message() + ")");
    DemoScene scene = makeDemoScene();
    Image srgb = scene.color;
    for (float& v : srgb.pixels) v = linearToSrgb(v);
    const std::string depthPath = (fs::path(folder) / "demo_depth.png").string();
    const std::string colorPath = (fs::path(folder) / "demo_color.png").string();
    OutputSet outputs;  // both or neither
    outputs.addAndWrite(depthPath, [&](const std::string& tmp) { writeImage(tmp, scene.depth, {PixelFormat::UInt16, {}}); });
    outputs.addAndWrite(colorPath, [&](const std::string& tmp) { writeImage(tmp, srgb, {PixelFormat::UInt8, {}}); });
    outputs.commit();
    std::cout << "wrote " << depthPath << " and " << colorPath << "\n";
    return 0;
}

}  // namespace

void addDemoCommand(CLI::App& app, Commands& commands) {
    auto folder = std::make_shared<std::string>();
    auto* sub = app.add_subcommand("demo", "Write the demo scene's depth and colour images");
    sub->add_option("-o,--output", *folder, "Folder (created if missing)")->required();
    commands.push_back({sub, [folder] { return runDemo(*folder); }, {}});
}

}  // namespace relievo::cli
