// relievo-cli mesh: the macrostructure of a whole model (issue 11) from a geometry image at a
// triangle size, or from an imported mesh, with tangent frames and optional adaptive sampling,
// written as .obj, .ply or .glb.
#include "cli/Commands.hpp"
#include "cli/Common.hpp"

#include "core/Error.hpp"
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/MeshExport.hpp"
#include "core/geometry/MeshImport.hpp"
#include "core/geometry/Simplify.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace relievo::cli {

namespace {

struct MeshArgs {
    std::string geometry, mesh, output;
    int triangleSize = 20;
    double adaptive = 0.0;
    double aspect = 0.0;  // 0: the geometry image's height / width, or 1 for an imported mesh
};

std::string fixed(double value, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, value);
    return buf;
}

std::string number(double value) {
    std::ostringstream s;
    s.precision(3);
    s << value;
    return s.str();
}

// Adaptive sampling with the bound checked against `reference` (the full-resolution surface):
// simplifyMesh bounds the distance to its own input; the input's own distance from the reference
// (a grid at k > 1) is taken off the budget, and the budget is tightened until the check holds.
// Returns the input unchanged (with a warning) when no simplification keeps the bound.
Mesh adaptiveMesh(const Mesh& mesh, const Mesh& reference, double maxError, const std::string& inputName,
                  double& achieved, std::vector<std::string>& warnings) {
    const double base = &mesh == &reference ? 0.0 : maxDistanceToReference(mesh, reference);
    if (!(base <= maxError))
        throw Error(quotedPath(inputName) + ": the mesh at this triangle size is already " + number(base) +
                    " world units from the full-resolution surface, over --adaptive " + number(maxError) +
                    "; use a smaller --triangle-size or a larger --adaptive");
    double budget = maxError - base > 0.5 * maxError ? maxError - base : 0.5 * maxError;
    for (int attempt = 0; attempt < 8; ++attempt, budget *= 0.5) {
        MeshStats stats;
        Mesh simplified = simplifyMesh(mesh, budget, &stats);
        const double d = maxDistanceToReference(simplified, reference);
        if (d <= maxError) {
            achieved = d;
            for (auto& w : stats.warnings) warnings.push_back(w);
            return simplified;
        }
    }
    warnings.push_back("adaptive sampling could not keep the surface within " + number(maxError) +
                       " world units; the mesh is written unsimplified");
    achieved = base;
    return mesh;
}

// The full-resolution surface that the grid mesh at k > 1 stands for: the k = 1 grid over the
// pixels of the cells the coarse grid kept (cells touching a hole drop out of the coarse grid, and
// the full-resolution surface there is not the coarse mesh's to approximate).
Mesh fullResolutionReference(const GeometryImage& geometry, const Mesh& coarse) {
    GeometryImage covered = geometry;
    std::fill(covered.valid.begin(), covered.valid.end(), std::uint8_t(0));
    const auto pixelOf = [&](std::uint32_t vertex, int& i, int& j) {
        const glm::vec2 uv = coarse.uvs[vertex];
        i = std::clamp(int(std::lround(double(uv.x) * geometry.width - 0.5)), 0, geometry.width - 1);
        j = std::clamp(int(std::lround((1.0 - double(uv.y)) * geometry.height - 0.5)), 0, geometry.height - 1);
    };
    for (std::size_t f = 0; f < coarse.triangleCount(); ++f) {
        int i0 = geometry.width, i1 = -1, j0 = geometry.height, j1 = -1;
        for (int c = 0; c < 3; ++c) {
            int i = 0, j = 0;
            pixelOf(coarse.indices[3 * f + c], i, j);
            i0 = std::min(i0, i), i1 = std::max(i1, i), j0 = std::min(j0, j), j1 = std::max(j1, j);
        }
        for (int j = j0; j <= j1; ++j)
            for (int i = i0; i <= i1; ++i) covered.valid[covered.index(i, j)] = geometry.valid[geometry.index(i, j)];
    }
    covered.invalidPixels = 0;
    for (std::uint8_t v : covered.valid) covered.invalidPixels += v ? 0 : 1;
    return buildGridMesh(covered, 1);
}

int runMesh(const MeshArgs& a) {
    const auto start = std::chrono::steady_clock::now();
    requireExtension("-o", a.output, {".obj", ".ply", ".glb"});
    OutputSet outputs;
    outputs.add(a.output);  // a bad folder fails before any work

    Mesh mesh, fullResolution;
    MeshStats stats;
    std::vector<std::string> warnings;
    const bool fromImage = !a.geometry.empty();
    const std::string input = fromImage ? a.geometry : a.mesh;
    double aspect = a.aspect;
    if (fromImage) {
        const GeometryImage geometry = loadGeometryImage(a.geometry);
        checkTriangleSize(geometry, a.triangleSize);
        mesh = buildGridMesh(geometry, a.triangleSize, &stats);
        if (mesh.empty()) throw Error(quotedPath(a.geometry) + ": no triangle at triangle size " + std::to_string(a.triangleSize) +
                                      " avoids the holes; use a smaller --triangle-size");
        if (aspect <= 0) aspect = geometry.aspect();
        computeTangentFrames(mesh, aspect);
        stats.gridTriangles = mesh.triangleCount();
        if (a.adaptive > 0 && a.triangleSize > 1) fullResolution = fullResolutionReference(geometry, mesh);
    } else {
        ImportedMesh imported = importMesh(a.mesh);
        mesh = std::move(imported.mesh);
        stats = imported.stats;
        for (auto& w : stats.warnings) warnings.push_back(w);
        if (aspect > 0) computeTangentFrames(mesh, aspect);  // importMesh computed them for aspect 1
        else aspect = 1.0;
        stats.gridTriangles = 0;
    }
    const std::size_t before = mesh.triangleCount();
    double achieved = 0.0;
    if (a.adaptive > 0) {
        const Mesh& reference = fullResolution.empty() ? mesh : fullResolution;
        Mesh simplified = adaptiveMesh(mesh, reference, a.adaptive, input, achieved, warnings);
        mesh = std::move(simplified);
    }
    warn(warnings);
    outputs.write(a.output, [&](const std::string& tmp) { writeMesh(mesh, tmp); });
    outputs.commit();

    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "wrote " << a.output << ": " << mesh.vertexCount() << " vertices, " << mesh.triangleCount() << " triangles";
    if (fromImage) std::cout << " (grid at triangle size " << a.triangleSize << ": " << before << " triangles";
    else std::cout << " (imported: " << before << " triangles";
    if (a.adaptive > 0)
        std::cout << "; adaptive " << number(a.adaptive) << ": ratio " << fixed(double(mesh.triangleCount()) / double(before), 3)
                  << ", max distance " << number(achieved);
    std::cout << ")";
    if (fromImage) std::cout << ", " << stats.holePixels << " hole pixels";
    std::cout << ", uv aspect " << number(aspect) << ", " << fixed(seconds, 2) << " s\n";
    return 0;
}

}  // namespace

void addMeshCommand(CLI::App& app, Commands& commands) {
    auto a = std::make_shared<MeshArgs>();
    auto* sub = app.add_subcommand("mesh", "Macrostructure mesh (uv, normals, tangents) from a geometry image or a mesh (ALGORITHMS.md §7)");
    auto* geometry = sub->add_option("--geometry", a->geometry, "Geometry image (float EXR or TIFF: RGB = xyz, alpha 0 / NaN = hole)");
    auto* mesh = sub->add_option("--mesh", a->mesh, "Textured mesh to import (.obj, .ply, .gltf, .glb)");
    geometry->excludes(mesh);
    sub->add_option("--triangle-size", a->triangleSize, "Grid spacing in pixels for --geometry")
        ->check(CLI::Range(1, 1 << 16))
        ->capture_default_str()
        ->needs(geometry);
    sub->add_option("--adaptive", a->adaptive,
                    "Merge flat regions under this geometric error (world units), checked against the full-resolution surface")
        ->check(CLI::PositiveNumber);
    sub->add_option("--aspect", a->aspect,
                    "The maps' height / width for the uv-to-world scale (default: the geometry image's, 1 for --mesh)")
        ->check(CLI::PositiveNumber);
    sub->add_option("-o,--output", a->output, "Output: .obj, .ply or .glb (written atomically)")->required();
    addMaxPixelsOption(sub);
    sub->callback([a, sub] {
        if (sub->count("--geometry") + sub->count("--mesh") != 1)
            throw CLI::RequiredError("mesh: exactly one of --geometry GI.exr or --mesh IN");
    });
    commands.push_back({sub, [a] { return runMesh(*a); }, [a] { return std::vector<std::string>{a->geometry, a->mesh}; }});
}

}  // namespace relievo::cli
