#include "core/scene/Scene.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/geometry/DemoModel.hpp"
#include "core/geometry/GeometryImage.hpp"
#include "core/geometry/MeshImport.hpp"
#include "core/geometry/Simplify.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/image/ColorMap.hpp"
#include "core/image/ImageIO.hpp"
#include "core/image/NormalMap.hpp"
#include "core/lighting/Probe.hpp"
#include "core/relief/Method.hpp"
#include "core/relief/ReliefInputs.hpp"

#include <glm/geometric.hpp>
#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace relievo::scene {

namespace {

std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

std::string general(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

ReliefInputOptions loadOptions(const ModelKey& key) {
    Project p;
    p.model = key.inputs;
    ReliefInputOptions o = reliefInputOptions(p);
    o.computeNormals = false;  // the normals product computes them at the project's scale
    return o;
}

}  // namespace

ModelKey modelKey(const Project& project) {
    ModelKey key{project.model};
    // The macrostructure has its own product: changing it reloads no map.
    key.inputs.geometryPath.clear();
    key.inputs.meshPath.clear();
    key.inputs.triangleSize = ModelInputs{}.triangleSize;
    key.inputs.adaptiveError = 0.0;
    return key;
}

std::optional<MacroKey> macroKey(const Project& project) {
    const ModelInputs& m = project.model;
    if (!m.hasMacro()) return std::nullopt;
    MacroKey k;
    k.demoModel = m.demoModel;
    k.geometryPath = m.demoModel ? std::string() : m.geometryPath;
    k.meshPath = m.demoModel || !m.geometryPath.empty() ? std::string() : m.meshPath;
    if (k.meshPath.empty()) k.triangleSize = m.triangleSize;  // meshes have no grid
    k.adaptiveError = m.adaptiveError;
    return k;
}

namespace {

std::string grouped(std::size_t n) {
    std::string digits = std::to_string(n), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += "\u202f";  // narrow no-break space
        out += digits[i];
    }
    return out;
}

void boundingSphere(const Mesh& mesh, glm::dvec3& centre, double& radius) {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, glm::dvec3(p));
        hi = glm::max(hi, glm::dvec3(p));
    }
    centre = mesh.positions.empty() ? glm::dvec3(0.0) : 0.5 * (lo + hi);
    radius = 0.0;
    for (const glm::vec3& p : mesh.positions) radius = std::max(radius, glm::length(glm::dvec3(p) - centre));
}

}  // namespace

std::string Macro::info() const {
    std::string s = grouped(stats.triangles) + " triangles";
    if (stats.gridTriangles && stats.gridTriangles != stats.triangles)
        s += " (" + std::string(stats.holePixels || source != "mesh" ? "grid " : "imported ") + grouped(stats.gridTriangles) + ")";
    if (holeMask.width) s += ", " + grouped(stats.holePixels) + " hole pixels";
    for (const std::string& w : stats.warnings) s += "\n⚠ " + w;
    return s;
}

Macro buildMacro(const MacroKey& key, Progress* progress) {
    Macro m;
    step(progress, 0.0);
    Mesh mesh;
    if (key.demoModel || !key.geometryPath.empty()) {
        GeometryImage g;
        if (key.demoModel) {
            m.source = "demo model";
            g = geometryFromImage(makeDemoModel().geometry, "demo model");
        } else {
            m.source = "geometry image";
            m.path = key.geometryPath;
            g = loadGeometryImage(key.geometryPath);
        }
        step(progress, 0.3);
        mesh = buildGridMesh(g, key.triangleSize, &m.stats);
        computeTangentFrames(mesh, g.aspect());
        m.mapWidth = g.width, m.mapHeight = g.height;
        if (g.invalidPixels > 0) {
            m.holeMask = Image(g.width, g.height, 1);
            for (std::size_t i = 0; i < g.valid.size(); ++i) m.holeMask.pixels[i] = g.valid[i] ? 1.0f : 0.0f;
        }
        m.stats.gridTriangles = m.stats.triangles;
    } else {
        m.source = "mesh";
        m.path = key.meshPath;
        ImportedMesh im = importMesh(key.meshPath);
        mesh = std::move(im.mesh);
        m.texturePath = im.texturePath;
        m.stats = std::move(im.stats);
        m.stats.gridTriangles = mesh.triangleCount();
    }
    step(progress, 0.6);
    if (key.adaptiveError > 0.0) {
        const std::size_t before = mesh.triangleCount();
        MeshStats simplified;
        mesh = simplifyMesh(mesh, key.adaptiveError, &simplified);
        m.stats.gridTriangles = before;
        for (std::string& w : simplified.warnings) m.stats.warnings.push_back(std::move(w));
    }
    m.stats.triangles = mesh.triangleCount();
    boundingSphere(mesh, m.centre, m.radius);
    m.mesh = std::make_shared<const Mesh>(std::move(mesh));
    step(progress, 1.0);
    return m;
}

std::string Model::info() const {
    std::string s = std::to_string(depth.width) + " × " + std::to_string(depth.height);
    if (!bits.empty()) s += ", " + bits;
    if (!depth.empty()) {
        const auto [lo, hi] = std::minmax_element(depth.pixels.begin(), depth.pixels.end());
        s += ", depth " + fixed(*lo, 3) + " … " + fixed(*hi, 3);
    }
    for (const std::string& w : warnings) s += "\n⚠ " + w;
    return s;
}

void checkMacroMaps(const Macro& macro, const Model& model, const ModelInputs& inputs) {
    if (!macro.mapWidth || macro.path.empty()) return;  // a mesh, or the demo model's own maps
    const std::string gi = "'" + macro.path + "'";
    auto check = [&](const Image& map, const std::string& path, const char* role) {
        if (map.empty() || (map.width == macro.mapWidth && map.height == macro.mapHeight)) return;
        throw Error(gi + ": the geometry image is " + std::to_string(macro.mapWidth) + " × " + std::to_string(macro.mapHeight) +
                    " pixels but the " + role + (path.empty() ? std::string() : " '" + path + "'") + " is " +
                    std::to_string(map.width) + " × " + std::to_string(map.height) + "; the maps must share its parameterisation");
    };
    check(model.depth, inputs.reliefPath.empty() ? inputs.depthPath : inputs.reliefPath, "depth map");
    check(model.color, inputs.colorPath, "colour map");
}

Model buildModel(const ModelKey& key, Progress* progress) {
    Model m;
    if (key.inputs.demoModel) {
        // The demo model's maps are procedural, like the demo wall's (docs/ALGORITHMS.md §7).
        step(progress, 0.0);
        DemoModel dm = makeDemoModel();
        m.depth = std::move(dm.depth);
        m.color = colorFromImage(dm.color, false, "demo model").rgba;
        m.bits = "procedural";
        step(progress, 0.9);
        m.depthHash = hashDepth(m.depth);
        return m;
    }
    ReliefInputs in = loadReliefInputs(loadOptions(key), progress);
    m.depth = std::move(in.depth);
    m.suppliedNormals = std::move(in.normals);
    m.color = std::move(in.color);
    m.warnings = std::move(in.warnings);
    const ModelInputs& mi = key.inputs;
    if (mi.demo) {
        m.bits = "procedural";
    } else if (!mi.depthPath.empty()) {
        const ImageInfo info = probeImage(mi.depthPath);
        m.bits = std::to_string(info.bitsPerChannel) + (info.isFloat ? "-bit float" : "-bit");
    }
    if (progress && progress->cancelled()) throw Cancelled();
    m.depthHash = hashDepth(m.depth);
    if (!mi.conePath.empty()) {
        ConeMapFile f = readConeMapFile(mi.conePath);
        if (f.sourceHash != m.depthHash)
            throw Error("'" + mi.conePath + "': this cone map was made from another depth map");
        m.exportedCone = std::move(f.cone);
        m.exportedConeKind = f.kind;
        m.exportedConeTiling = f.tiling;
    }
    return m;
}

NormalsKey normalsKey(const Project& project) {
    NormalsKey k{modelKey(project), project.render.depthScale, project.render.tiling};
    const ModelInputs& mi = project.model;
    if (!mi.demo && (!mi.normalsPath.empty() || !mi.reliefPath.empty())) k.depthScale = 0.0, k.tiling = false;
    return k;
}

Image buildNormals(const Model& model, const NormalsKey& key, Progress* progress) {
    if (!model.suppliedNormals.empty()) return model.suppliedNormals;
    return computeNormals(model.depth, key.depthScale, key.tiling, progress);
}

std::vector<ConeKey> coneKeys(const Project& p) {
    bool need[2] = {false, false};
    auto want = [&](Method m) {
        if (methodUsesConeMap(m)) need[methodNeedsRelaxedCones(m) ? 0 : 1] = true;
    };
    want(p.render.method);
    if (p.splitView) want(p.splitMethod);
    std::vector<ConeKey> keys;
    if (need[0]) keys.push_back({modelKey(p), ConeKind::Relaxed, p.render.tiling});
    if (need[1]) keys.push_back({modelKey(p), ConeKind::Conservative, p.render.tiling});
    return keys;
}

ConeProduct buildConeMap(const Model& model, const ConeKey& key, ConeCache* cache, Progress* progress) {
    ConeProduct out;
    out.kind = key.kind;
    if (!model.exportedCone.empty()) {
        const ModelInputs& mi = key.model.inputs;
        if (model.exportedConeTiling != key.tiling)
            throw Error("'" + mi.conePath + "': this cone map was made " +
                        (model.exportedConeTiling ? "for a tiling texture" : "for a non-tiling texture") +
                        ", unlike the model");
        // A conservative map is safe for every cone method; a relaxed one only for relaxed methods.
        if (model.exportedConeKind == ConeKind::Conservative || key.kind == ConeKind::Relaxed) {
            out.cone = model.exportedCone;
            out.kind = model.exportedConeKind;
            out.fromExportedFile = true;
            return out;
        }
    }
    ConeMapOptions o;
    o.kind = key.kind;
    o.tiling = key.tiling;
    if (cache) out.cacheKey = cache->key(model.depth, o);
    out.cone = coneMapFor(model.depth, o, cache, progress, &out.fromCache);
    return out;
}

std::optional<EnvironmentKey> environmentKey(const Project& project) {
    const ProbeInputs& in = project.probe;
    if (!in.hasSource()) return std::nullopt;
    EnvironmentKey k;
    k.demoSky = in.demoSky;
    if (in.demoSky) {
        k.sunAzimuth = in.sunAzimuth, k.sunElevation = in.sunElevation, k.turbidity = in.turbidity;
    } else {
        k.probePath = in.probePath;
    }
    k.lightSetPath = in.lightSetPath;
    // A saved light set replaces the median cut: its count is the file's.
    k.lightCount = in.lightSetPath.empty() ? in.lightCount : 0;
    return k;
}

bool environmentUsed(const Project& p) {
    return p.probe.hasSource() && (p.render.lighting != LightingMode::PointLight || p.render.environmentBackground);
}

Environment buildEnvironment(const EnvironmentKey& key, Progress* progress) {
    Environment env;
    Image probe;
    if (key.demoSky) {
        SkyParameters sp;
        sp.sunAzimuth = key.sunAzimuth, sp.sunElevation = key.sunElevation, sp.turbidity = key.turbidity;
        probe = makeSkyProbe(2 * demoSkyHeight, demoSkyHeight, sp);
        env.notes.push_back("demo sky, sun at " + fixed(key.sunAzimuth, 0) + "°, " + fixed(key.sunElevation, 0) + "°");
    } else if (!key.probePath.empty()) {
        Probe p = loadProbe(key.probePath);
        env.warnings = p.warnings;
        probe = std::move(p.radiance);
        env.notes.push_back(std::to_string(probe.width) + " × " + std::to_string(probe.height) + " probe");
    }
    step(progress, 0.3);
    MedianCutResult cut;
    if (!key.lightSetPath.empty()) {
        cut.lights = loadLightSetFile(key.lightSetPath);
        env.requestedLights = env.usedLights = int(cut.lights.lights.size());
        env.notes.push_back(std::to_string(cut.lights.lights.size()) + " saved light(s)");
    } else if (!probe.empty()) {
        env.requestedLights = key.lightCount;
        // The one place the count meets the probe: a region holds at least one pixel.
        env.usedLights = std::clamp(key.lightCount, 1,
                                    int(std::min<std::size_t>(probe.pixels.size() / 3, limits::maxMedianCutLights)));
        cut = medianCut(probe, env.usedLights, progress);
        env.notes.push_back(std::to_string(cut.lights.lights.size()) + " median-cut light(s)");
        if (env.usedLights < env.requestedLights)
            env.warnings.push_back("the probe has only " + std::to_string(env.usedLights) + " pixels: " +
                                   std::to_string(env.usedLights) + " lights instead of " +
                                   std::to_string(env.requestedLights));
    }
    if (progress && progress->cancelled()) throw Cancelled();
    env.regions = std::move(cut.regions);
    env.lights = std::make_shared<const LightSet>(std::move(cut.lights));
    if (!probe.empty()) {
        env.sh = projectSH9(probe);
        const glm::dvec3 total = probeIntegral(probe);
        env.notes.push_back("integral " + general(total.x) + " " + general(total.y) + " " + general(total.z));
        env.probe = std::make_shared<const Image>(std::move(probe));
    } else {
        env.sh = projectSH9(*env.lights);  // a saved light set alone still has an SH9
    }
    step(progress, 1.0);
    return env;
}

std::optional<ProbePreviewKey> probePreviewKey(const Project& project) {
    auto env = environmentKey(project);
    if (!env) return std::nullopt;
    return ProbePreviewKey{*env, project.probe.previewExposure};
}

Image buildProbePreview(const Environment& environment, double exposure, int maxWidth) {
    if (!environment.probe) return {};
    MedianCutResult cut;
    cut.lights = *environment.lights;
    cut.regions = environment.regions;
    Image full = medianCutOverlay(*environment.probe, cut, exposure);
    const int factor = (full.width + maxWidth - 1) / std::max(1, maxWidth);
    if (factor <= 1) return full;
    // Box filter by an integer factor; region lines and light dots stay visible as blends.
    Image out(full.width / factor, full.height / factor, 3);
    const float norm = 1.0f / float(factor * factor);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x)
            for (int c = 0; c < 3; ++c) {
                float sum = 0.0f;
                for (int dy = 0; dy < factor; ++dy)
                    for (int dx = 0; dx < factor; ++dx) sum += full.at(x * factor + dx, y * factor + dy, c);
                out.at(x, y, c) = sum * norm;
            }
    return out;
}

}  // namespace relievo::scene
