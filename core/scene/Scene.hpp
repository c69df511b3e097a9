#pragma once
// The scene pipeline (docs/ARCHITECTURE.md, "Scene pipeline"): every derived product of a
// project — the loaded model, its normals, cone maps, the lighting environment, the probe
// preview — has a value key computed from the project and a pure builder. `relievo-cli render
// --project`, `bench` and the studio's scheduler all call these builders, so nothing about
// models or lighting is decided twice. A product must be rebuilt exactly when its key changes.
//
// Builders are Qt-free, may run on any thread, report progress and honour cancellation through
// Progress, and throw relievo::Error naming the file and the problem.
#include "core/Progress.hpp"
#include "core/cones/ConeMap.hpp"
#include "core/cones/ConeMapFile.hpp"
#include "core/geometry/Mesh.hpp"
#include "core/image/Image.hpp"
#include "core/lighting/LightSet.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/project/Project.hpp"

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relievo::scene {

// ---- Model: the images and how they are read (depth options, the exported cone map). ----
struct ModelKey {
    ModelInputs inputs;
    bool operator==(const ModelKey&) const = default;
};
ModelKey modelKey(const Project& project);

struct Model {
    Image depth;            // 1 channel in [0, 1]
    Image suppliedNormals;  // from a normal map or a packed relief texture; empty: computed
    Image color;            // RGBA linear, A = data mask; empty for a neutral grey
    // An exported cone map the project names (already checked against the depth map).
    Image exportedCone;
    ConeKind exportedConeKind = ConeKind::Relaxed;
    bool exportedConeTiling = false;
    std::uint64_t depthHash = 0;  // hashDepth(depth), computed by the builder (never on a GUI thread)
    std::string bits;             // "16-bit", "32-bit float", "procedural"
    std::vector<std::string> warnings;
    std::string info() const;     // "W × H, 16-bit, depth lo … hi" plus warnings
};
Model buildModel(const ModelKey& key, Progress* progress = nullptr);

// ---- Macrostructure: the mesh the relief is drawn on (docs/ALGORITHMS.md §7). ----
// No key (std::nullopt) means the plane, which the renderer makes itself from the depth map's
// aspect. The maps are not part of the key: checkMacroMaps() holds the two products together.
struct MacroKey {
    bool demoModel = false;
    std::string geometryPath, meshPath;
    int triangleSize = 20;     // geometry images only
    double adaptiveError = 0;  // world units; 0 = the full grid / the mesh as imported
    bool operator==(const MacroKey&) const = default;
};
std::optional<MacroKey> macroKey(const Project& project);

struct Macro {
    std::shared_ptr<const Mesh> mesh;  // with normals, tangents and uvToWorld
    MeshStats stats;
    // Geometry images: 1 channel at the image's size, row 0 at the top, 1 = surface, 0 = hole;
    // a relief hit landing on a hole is a silhouette. Empty for meshes.
    Image holeMask;
    glm::dvec3 centre{0.0};  // bounding sphere of the positions (world units)
    double radius = 0.0;
    std::string source;       // "demo model", "geometry image" or "mesh"
    std::string path;         // the geometry image or mesh file (empty for the demo model)
    std::string texturePath;  // meshes: the base-colour texture the file names (may be empty)
    int mapWidth = 0, mapHeight = 0;  // geometry images: the size the maps must have
    std::string info() const;  // "1 234 triangles (grid 5 000), 17 hole pixels" plus warnings
};
// Loads the geometry image (or the demo model's) and builds its grid at the triangle size, or
// imports the mesh; then tangent frames and, with an adaptive error, simplification. Throws
// Error naming the file.
Macro buildMacro(const MacroKey& key, Progress* progress = nullptr);
struct Model;
// A geometry image's maps must have its size: throws Error naming the geometry image, the map
// and both sizes otherwise (meshes and the plane take maps of any size).
void checkMacroMaps(const Macro& macro, const Model& model, const ModelInputs& inputs);

// ---- Normals: Sobel normals at the project's depth scale and tiling (or the supplied map). ----
struct NormalsKey {
    ModelKey model;
    double depthScale = 0.075;
    bool tiling = false;
    bool operator==(const NormalsKey&) const = default;
};
// Supplied normals (a normal map or a relief texture) do not depend on depth scale or tiling:
// the key says so, so that changing them rebuilds nothing.
NormalsKey normalsKey(const Project& project);
Image buildNormals(const Model& model, const NormalsKey& key, Progress* progress = nullptr);

// ---- Cone maps: one per kind the shown methods need. ----
struct ConeKey {
    ModelKey model;
    ConeKind kind = ConeKind::Relaxed;
    bool tiling = false;
    bool operator==(const ConeKey&) const = default;
};
// The cone maps the project's shown methods need (the split view's second method included),
// relaxed first. Empty when no shown method steps by cones.
std::vector<ConeKey> coneKeys(const Project& project);

struct ConeProduct {
    Image cone;
    ConeKind kind = ConeKind::Relaxed;
    std::string cacheKey;    // the ConeCache entry (empty when taken from an exported file)
    bool fromCache = false;
    bool fromExportedFile = false;
};
// From the model's exported cone map when it serves this kind (a conservative map serves every
// cone method; a relaxed one only the relaxed methods), else from `cache` or computed.
ConeProduct buildConeMap(const Model& model, const ConeKey& key, ConeCache* cache, Progress* progress = nullptr);

// ---- Environment: light set + SH9 + the probe image (background). ----
struct EnvironmentKey {
    std::string probePath;
    bool demoSky = false;
    double sunAzimuth = 0.0, sunElevation = 0.0, turbidity = 0.0;
    std::string lightSetPath;
    int lightCount = 0;
    bool operator==(const EnvironmentKey&) const = default;
};
// Empty when the project names no probe, sky or light set. The key does not depend on the
// lighting mode: the studio shows the probe panel's preview in every mode, and the renderer
// uses what the mode asks for (lights, SH9, background).
std::optional<EnvironmentKey> environmentKey(const Project& project);
// Whether a frame of the project uses the environment at all (lights, SH9 or background). A
// batch render builds it only then; the studio builds it whenever there is a source.
bool environmentUsed(const Project& project);

struct Environment {
    std::shared_ptr<const LightSet> lights;  // probe frame; may be empty (a probe of no lights)
    SH9 sh;                                  // of the probe, or of the saved light set alone
    std::shared_ptr<const Image> probe;      // lat-long RGB; null for a light set without probe
    std::vector<CutRegion> regions;          // median-cut regions (for the preview)
    int requestedLights = 0, usedLights = 0; // the count is clamped to the probe's pixel count
    std::vector<std::string> warnings;
    std::vector<std::string> notes;          // one line each: source, lights, integral
};
Environment buildEnvironment(const EnvironmentKey& key, Progress* progress = nullptr);

// ---- Probe preview: the probe with its median-cut regions at the preview exposure. ----
struct ProbePreviewKey {
    EnvironmentKey environment;
    double exposure = 0.0;
    bool operator==(const ProbePreviewKey&) const = default;
};
std::optional<ProbePreviewKey> probePreviewKey(const Project& project);
// RGB in [0, 1] (display-referred), at most `maxWidth` wide (box-filtered down); empty when the
// environment has no probe.
Image buildProbePreview(const Environment& environment, double exposure, int maxWidth = 1024);

}  // namespace relievo::scene
