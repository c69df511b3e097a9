// relievo-cli demo: the demo scene's depth and colour images (-o), or the demo model (--model):
// a curved wall with an arched opening as a geometry image, its maps and an OBJ with an MTL.
#include "cli/Commands.hpp"

#include "core/Error.hpp"
#include "core/geometry/DemoModel.hpp"
#include "core/geometry/GeometryImage.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"
#include "core/relief/DemoScene.hpp"
#include "core/relief/RoughMaps.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace relievo::cli {

namespace fs = std::filesystem;

namespace {

// The demo model's maps (square texels on the wall) and the OBJ's triangle size.
constexpr int kModelWidth = 704, kModelHeight = 256, kModelTriangleSize = 8;

void createFolder(const std::string& folder) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw Error(quotedPath(folder) + ": cannot create the folder (" + ec.message() + ")");
}

int runDemo(const std::string& folder) {
    createFolder(folder);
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

// A rough depth map of our own making (core/relief/RoughMaps): rough_<name>_depth.png, 16-bit.
int runRough(const std::string& folder, const std::string& name, int size) {
    const RoughMap map = roughMapFromName(name);
    createFolder(folder);
    const Image depth = makeRoughMap(map, size);
    const std::string path = (fs::path(folder) / ("rough_" + name + "_depth.png")).string();
    OutputSet outputs;
    outputs.addAndWrite(path, [&](const std::string& tmp) { writeImage(tmp, depth, {PixelFormat::UInt16, {}}); });
    outputs.commit();
    std::cout << "wrote " << path << " (" << size << "x" << size << ")\n";
    return 0;
}

void appendNumber(std::string& out, float value) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);  // shortest text that reads back exactly
    out.push_back(' ');
    out.append(buf, r.ptr);
}

// OBJ text with positions, uv and normals, naming `mtl` and its one material.
std::string objText(const Mesh& mesh, const std::string& mtl) {
    std::string out = "# Relievo demo model: a curved wall with an arched opening\nmtllib " + mtl + "\nusemtl wall\n";
    out.reserve(out.size() + mesh.vertexCount() * 100 + mesh.triangleCount() * 40);
    for (const auto& p : mesh.positions) {
        out += 'v';
        appendNumber(out, p.x), appendNumber(out, p.y), appendNumber(out, p.z);
        out += '\n';
    }
    for (const auto& t : mesh.uvs) {
        out += "vt";
        appendNumber(out, t.x), appendNumber(out, t.y);
        out += '\n';
    }
    for (const auto& n : mesh.normals) {
        out += "vn";
        appendNumber(out, n.x), appendNumber(out, n.y), appendNumber(out, n.z);
        out += '\n';
    }
    const bool normals = mesh.normals.size() == mesh.vertexCount();
    for (std::size_t f = 0; f < mesh.triangleCount(); ++f) {
        out += 'f';
        for (int c = 0; c < 3; ++c) {
            const std::string i = std::to_string(mesh.indices[3 * f + c] + 1);
            out += ' ' + i + '/' + i;
            if (normals) out += '/' + i;
        }
        out += '\n';
    }
    return out;
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(text.data(), std::streamsize(text.size()));
    f.close();
    if (!f) throw Error(quotedPath(path) + ": cannot write the file");
}

int runDemoModel(const std::string& folder) {
    createFolder(folder);
    const DemoModel model = makeDemoModel(kModelWidth, kModelHeight);
    Image srgb = model.color;
    for (float& v : srgb.pixels) v = linearToSrgb(v);
    const auto in = [&](const char* name) { return (fs::path(folder) / name).string(); };
    const std::string geometryPath = in("model_geometry.exr"), depthPath = in("model_depth.png"),
                      colorPath = in("model_color.png"), objPath = in("model.obj"), mtlPath = in("model.mtl");

    // The OBJ is the same geometry image's grid mesh, so it shares the maps' uv.
    const GeometryImage geometry = geometryFromImage(model.geometry, geometryPath);
    MeshStats stats;
    const Mesh mesh = buildGridMesh(geometry, kModelTriangleSize, &stats);

    OutputSet outputs;  // all five or none
    for (const std::string* p : {&geometryPath, &depthPath, &colorPath, &objPath, &mtlPath}) outputs.add(*p);
    outputs.write(geometryPath, [&](const std::string& tmp) {
        writeImage(tmp, model.geometry, {PixelFormat::Float, {"R", "G", "B", "A"}});
    });
    outputs.write(depthPath, [&](const std::string& tmp) { writeImage(tmp, model.depth, {PixelFormat::UInt16, {}}); });
    outputs.write(colorPath, [&](const std::string& tmp) { writeImage(tmp, srgb, {PixelFormat::UInt8, {}}); });
    outputs.write(objPath, [&](const std::string& tmp) { writeText(tmp, objText(mesh, "model.mtl")); });
    outputs.write(mtlPath, [&](const std::string& tmp) {
        writeText(tmp, "# Relievo demo model\nnewmtl wall\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd model_color.png\n");
    });
    outputs.commit();
    std::cout << "wrote " << geometryPath << ", " << depthPath << ", " << colorPath << ", " << objPath << " and " << mtlPath
              << " (" << kModelWidth << "x" << kModelHeight << " maps, " << geometry.invalidPixels << " hole pixels; OBJ at triangle size "
              << kModelTriangleSize << ": " << mesh.vertexCount() << " vertices, " << mesh.triangleCount() << " triangles)\n";
    return 0;
}

}  // namespace

void addDemoCommand(CLI::App& app, Commands& commands) {
    auto folder = std::make_shared<std::string>();
    auto modelFolder = std::make_shared<std::string>();
    auto* sub = app.add_subcommand("demo", "Write the demo scene's depth and colour images, or the demo model");
    auto* out = sub->add_option("-o,--output", *folder, "Folder for the plane demo's demo_depth.png and demo_color.png (created if missing)");
    auto* model = sub->add_option("--model", *modelFolder,
                                  "Folder for the demo model (created if missing): model_geometry.exr, model_depth.png, "
                                  "model_color.png, model.obj and model.mtl");
    auto rough = std::make_shared<std::string>();
    auto roughSize = std::make_shared<int>(512);
    auto* roughOption = sub->add_option("--rough", *rough, "With -o: a rough depth map of our making instead, rock or cracks")->needs(out);
    sub->add_option("--size", *roughSize, "With --rough: its side in pixels (a multiple of 16)")->needs(roughOption)->capture_default_str();
    out->excludes(model);
    sub->require_option(1, 3);
    commands.push_back({sub, [folder, modelFolder, model, rough, roughSize] {
                            if (model->count()) return runDemoModel(*modelFolder);
                            return rough->empty() ? runDemo(*folder) : runRough(*folder, *rough, *roughSize);
                        },
                        {}});
}

}  // namespace relievo::cli
