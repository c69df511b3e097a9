#include "core/project/Project.hpp"

#include "core/image/AtomicFile.hpp"
#include "core/Error.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;
using nlohmann::json;

bool Project::operator==(const Project& o) const {
    const RenderSettings &a = render, &b = o.render;
    auto camEq = [](const OrbitCamera& x, const OrbitCamera& y) {
        return x.azimuth == y.azimuth && x.elevation == y.elevation && x.distance == y.distance && x.fovY == y.fovY &&
               x.panX == y.panX && x.panY == y.panY;
    };
    auto lightEq = [](const Light& x, const Light& y) {
        return x.azimuth == y.azimuth && x.elevation == y.elevation && x.isPoint == y.isPoint &&
               x.distance == y.distance && x.color == y.color;
    };
    return model == o.model && probe == o.probe && splitView == o.splitView && splitMethod == o.splitMethod &&
           relaxedConeKey == o.relaxedConeKey && conservativeConeKey == o.conservativeConeKey && a.method == b.method &&
           a.steps == b.steps && a.depthScale == b.depthScale && a.tiling == b.tiling && a.shadows == b.shadows &&
           a.shadowEpsilon == b.shadowEpsilon && camEq(a.camera, b.camera) && lightEq(a.light, b.light) &&
           a.material.ambient == b.material.ambient && a.material.specular == b.material.specular &&
           a.material.shininess == b.material.shininess && a.exposure == b.exposure && a.toneMap == b.toneMap &&
           a.display == b.display && a.background == b.background && a.lighting == b.lighting &&
           a.probeOnFloor == b.probeOnFloor && a.probeRotation == b.probeRotation &&
           a.environmentBackground == b.environmentBackground;
}

namespace {

const char* toneMapName(ToneMap t) {
    switch (t) {
    case ToneMap::Clamp: return "clamp";
    case ToneMap::Reinhard: return "reinhard";
    case ToneMap::Aces: return "aces";
    }
    return "clamp";
}

const char* displayName(DisplayMode d) {
    switch (d) {
    case DisplayMode::Shaded: return "shaded";
    case DisplayMode::Albedo: return "albedo";
    case DisplayMode::Normals: return "normals";
    case DisplayMode::Depth: return "depth";
    case DisplayMode::HitSteps: return "hit-steps";
    }
    return "shaded";
}

json pathEntry(const std::string& absolute, const fs::path& base) {
    if (absolute.empty()) return nullptr;
    std::error_code ec;
    fs::path rel = fs::relative(fs::path(absolute), base, ec);
    return {{"relative", ec ? absolute : rel.generic_string()}, {"absolute", absolute}};
}

// Reads values with their JSON path in every message.
class Reader {
public:
    Reader(const json& root, std::string file) : root_(root), file_(std::move(file)) {}

    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw Error("'" + file_ + "': '" + key + "' " + what);
    }
    const json* find(const std::string& key) const {
        const json* node = &root_;
        std::size_t start = 0;
        while (true) {
            std::size_t dot = key.find('.', start);
            std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
            if (!node->is_object()) fail(key.substr(0, start ? start - 1 : 0), "must be an object");
            auto it = node->find(part);
            if (it == node->end()) return nullptr;
            node = &*it;
            if (dot == std::string::npos) return node;
            start = dot + 1;
        }
    }
    template <class T> void number(const std::string& key, T& out, double lo, double hi) const {
        const json* v = find(key);
        if (!v) return;  // missing keys keep their defaults (older files)
        if (!v->is_number()) fail(key, "must be a number");
        double d = v->get<double>();
        if (!std::isfinite(d) || d < lo || d > hi)
            fail(key, "must be between " + trim(lo) + " and " + trim(hi) + ", it is " + trim(d));
        if constexpr (std::is_integral_v<T>) {
            if (d != std::floor(d)) fail(key, "must be a whole number");
        }
        out = T(d);
    }
    void boolean(const std::string& key, bool& out) const {
        const json* v = find(key);
        if (!v) return;
        if (!v->is_boolean()) fail(key, "must be true or false");
        out = v->get<bool>();
    }
    void string(const std::string& key, std::string& out) const {
        const json* v = find(key);
        if (!v) return;
        if (!v->is_string()) fail(key, "must be a string");
        out = v->get<std::string>();
    }
    void path(const std::string& key, std::string& out, const fs::path& base) const {
        const json* v = find(key);
        if (!v || v->is_null()) return;
        if (!v->is_object()) fail(key, "must be an object with 'relative' and 'absolute' paths");
        std::string rel, abs;
        string(key + ".relative", rel);
        string(key + ".absolute", abs);
        if (rel.empty() && abs.empty()) fail(key, "names no file");
        // The relative path wins: it still holds when the project folder has moved.
        fs::path candidate = rel.empty() ? fs::path(abs) : (fs::path(rel).is_absolute() ? fs::path(rel) : base / rel);
        std::error_code ec;
        if (!fs::exists(candidate, ec) && !abs.empty() && fs::exists(abs, ec)) candidate = abs;
        out = candidate.lexically_normal().string();
    }
    void colour(const std::string& key, glm::vec3& out) const {
        const json* v = find(key);
        if (!v) return;
        if (!v->is_array() || v->size() != 3) fail(key, "must be a list of three numbers");
        for (int i = 0; i < 3; ++i) {
            if (!(*v)[i].is_number()) fail(key, "must be a list of three numbers");
            double d = (*v)[i].get<double>();
            if (!std::isfinite(d) || d < 0 || d > 1e6) fail(key, "components must be between 0 and 1e6");
            out[i] = float(d);
        }
    }

private:
    static std::string trim(double d) {
        std::ostringstream s;
        s << d;
        return s.str();
    }
    const json& root_;
    std::string file_;
};

}  // namespace

std::string projectToJson(const Project& p, const std::string& projectPath) {
    const fs::path base = fs::absolute(fs::path(projectPath)).parent_path();
    const RenderSettings& r = p.render;
    json j;
    j["format"] = projectFormat;
    j["generator"] = "Relievo 0.1.0";
    j["model"] = {{"demo", p.model.demo},
                  {"depth", pathEntry(p.model.depthPath, base)},
                  {"color", pathEntry(p.model.colorPath, base)},
                  {"normals", pathEntry(p.model.normalsPath, base)},
                  {"relief", pathEntry(p.model.reliefPath, base)},
                  {"cone", pathEntry(p.model.conePath, base)},
                  {"invert", p.model.invert},
                  {"normalise", p.model.normalise},
                  {"channel", p.model.channel},
                  {"depth_scale", r.depthScale},
                  {"tiling", r.tiling}};
    j["algorithm"] = {{"method", methodName(r.method)},
                      {"shadows", r.shadows},
                      {"shadow_epsilon", r.shadowEpsilon},
                      {"display", displayName(r.display)},
                      {"split_view", p.splitView},
                      {"split_method", methodName(p.splitMethod)}};
    const char* lighting = r.lighting == LightingMode::LightSet ? "lights" : r.lighting == LightingMode::SH9 ? "sh9" : "point";
    j["lighting"] = {{"mode", lighting},
                     {"probe", pathEntry(p.probe.probePath, base)},
                     {"demo_sky", p.probe.demoSky},
                     {"sun_azimuth", p.probe.sunAzimuth},
                     {"sun_elevation", p.probe.sunElevation},
                     {"turbidity", p.probe.turbidity},
                     {"light_set", pathEntry(p.probe.lightSetPath, base)},
                     {"light_count", p.probe.lightCount},
                     {"markers", p.probe.markers},
                     {"preview_exposure", p.probe.previewExposure},
                     {"placement", r.probeOnFloor ? "floor" : "wall"},
                     {"rotation", r.probeRotation},
                     {"background", r.environmentBackground}};
    j["cone_cache"] = {{"relaxed", p.relaxedConeKey}, {"conservative", p.conservativeConeKey}};
    j["steps"] = {{"linear", r.steps.linear}, {"binary", r.steps.binary}, {"secant", r.steps.secant},
                  {"iterations", r.steps.iterations}, {"cone", r.steps.cone}};
    j["camera"] = {{"azimuth", r.camera.azimuth}, {"elevation", r.camera.elevation}, {"distance", r.camera.distance},
                   {"fov", r.camera.fovY},        {"pan_x", r.camera.panX},          {"pan_y", r.camera.panY}};
    j["light"] = {{"azimuth", r.light.azimuth},
                  {"elevation", r.light.elevation},
                  {"point", r.light.isPoint},
                  {"distance", r.light.distance},
                  {"color", {r.light.color.r, r.light.color.g, r.light.color.b}}};
    j["material"] = {{"ambient", r.material.ambient}, {"specular", r.material.specular}, {"shininess", r.material.shininess}};
    j["display"] = {{"exposure", r.exposure},
                    {"tonemap", toneMapName(r.toneMap)},
                    {"background", {r.background.r, r.background.g, r.background.b}}};
    return j.dump(2) + "\n";
}

Project projectFromJson(const std::string& text, const std::string& projectPath) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw Error("'" + projectPath + "': not a valid project file (damaged or truncated JSON at byte " +
                    std::to_string(e.byte) + ")");
    }
    if (!j.is_object()) throw Error("'" + projectPath + "': not a project file (expected a JSON object)");
    auto fmt = j.find("format");
    if (fmt == j.end()) throw Error("'" + projectPath + "': not a Relievo project (no 'format' number)");
    if (!fmt->is_number_integer()) throw Error("'" + projectPath + "': 'format' must be a whole number");
    const int format = fmt->get<int>();
    if (format > projectFormat)
        throw Error("'" + projectPath + "': written by a newer Relievo (project format " + std::to_string(format) +
                    "; this version reads up to " + std::to_string(projectFormat) + ")");
    if (format < 1) throw Error("'" + projectPath + "': unknown project format " + std::to_string(format));

    const fs::path base = fs::absolute(fs::path(projectPath)).parent_path();
    Reader in(j, projectPath);
    Project p;
    RenderSettings& r = p.render;
    in.boolean("model.demo", p.model.demo);
    in.path("model.depth", p.model.depthPath, base);
    in.path("model.color", p.model.colorPath, base);
    in.path("model.normals", p.model.normalsPath, base);
    in.path("model.relief", p.model.reliefPath, base);
    in.path("model.cone", p.model.conePath, base);
    std::string lighting = "point", placement = "floor";
    in.string("lighting.mode", lighting);
    if (lighting == "point") r.lighting = LightingMode::PointLight;
    else if (lighting == "lights") r.lighting = LightingMode::LightSet;
    else if (lighting == "sh9") r.lighting = LightingMode::SH9;
    else in.fail("lighting.mode", "must be point, lights or sh9, it is '" + lighting + "'");
    in.path("lighting.probe", p.probe.probePath, base);
    in.boolean("lighting.demo_sky", p.probe.demoSky);
    in.number("lighting.sun_azimuth", p.probe.sunAzimuth, -1e6, 1e6);
    in.number("lighting.sun_elevation", p.probe.sunElevation, -90.0, 90.0);
    in.number("lighting.turbidity", p.probe.turbidity, 1.7, 20.0);
    in.path("lighting.light_set", p.probe.lightSetPath, base);
    in.number("lighting.light_count", p.probe.lightCount, 1, 4096);
    in.boolean("lighting.markers", p.probe.markers);
    in.number("lighting.preview_exposure", p.probe.previewExposure, -64.0, 64.0);
    in.string("lighting.placement", placement);
    if (placement != "floor" && placement != "wall") in.fail("lighting.placement", "must be floor or wall");
    r.probeOnFloor = placement == "floor";
    in.number("lighting.rotation", r.probeRotation, -1e6, 1e6);
    in.boolean("lighting.background", r.environmentBackground);
    in.string("cone_cache.relaxed", p.relaxedConeKey);
    in.string("cone_cache.conservative", p.conservativeConeKey);
    in.boolean("model.invert", p.model.invert);
    in.boolean("model.normalise", p.model.normalise);
    in.string("model.channel", p.model.channel);
    in.number("model.depth_scale", r.depthScale, 1e-6, 10.0);
    in.boolean("model.tiling", r.tiling);
    if (!p.model.demo && p.model.depthPath.empty() && p.model.reliefPath.empty())
        in.fail("model", "names no depth map and is not the demo");

    std::string method = std::string(methodName(r.method));
    in.string("algorithm.method", method);
    auto m = parseMethod(method);
    if (!m) in.fail("algorithm.method", "is not a known method: '" + method + "'");
    r.method = *m;
    std::string split = std::string(methodName(p.splitMethod));
    in.string("algorithm.split_method", split);
    auto sm = parseMethod(split);
    if (!sm) in.fail("algorithm.split_method", "is not a known method: '" + split + "'");
    p.splitMethod = *sm;
    in.boolean("algorithm.split_view", p.splitView);
    in.boolean("algorithm.shadows", r.shadows);
    in.number("algorithm.shadow_epsilon", r.shadowEpsilon, -1.0, 1.0);
    std::string display = displayName(r.display);
    in.string("algorithm.display", display);
    bool displayKnown = false;
    for (DisplayMode d : {DisplayMode::Shaded, DisplayMode::Albedo, DisplayMode::Normals, DisplayMode::Depth, DisplayMode::HitSteps})
        if (display == displayName(d)) r.display = d, displayKnown = true;
    if (!displayKnown) in.fail("algorithm.display", "is not a known display mode: '" + display + "'");

    in.number("steps.linear", r.steps.linear, 1, maxStepCount);
    in.number("steps.binary", r.steps.binary, 0, 30);
    in.number("steps.secant", r.steps.secant, 0, maxStepCount);
    in.number("steps.iterations", r.steps.iterations, 0, maxStepCount);
    in.number("steps.cone", r.steps.cone, 0, maxStepCount);

    in.number("camera.azimuth", r.camera.azimuth, -1e6, 1e6);
    in.number("camera.elevation", r.camera.elevation, 0.001, 90.0);
    in.number("camera.distance", r.camera.distance, 1e-3, 1e4);
    in.number("camera.fov", r.camera.fovY, 1.0, 170.0);
    in.number("camera.pan_x", r.camera.panX, -1e4, 1e4);
    in.number("camera.pan_y", r.camera.panY, -1e4, 1e4);

    in.number("light.azimuth", r.light.azimuth, -1e6, 1e6);
    in.number("light.elevation", r.light.elevation, -90.0, 90.0);
    in.boolean("light.point", r.light.isPoint);
    in.number("light.distance", r.light.distance, 1e-3, 1e4);
    in.colour("light.color", r.light.color);

    in.number("material.ambient", r.material.ambient, 0.0, 1e6);
    in.number("material.specular", r.material.specular, 0.0, 1e6);
    in.number("material.shininess", r.material.shininess, 1e-3, 1e5);

    in.number("display.exposure", r.exposure, -64.0, 64.0);
    std::string tone = toneMapName(r.toneMap);
    in.string("display.tonemap", tone);
    if (tone == "clamp") r.toneMap = ToneMap::Clamp;
    else if (tone == "reinhard") r.toneMap = ToneMap::Reinhard;
    else if (tone == "aces") r.toneMap = ToneMap::Aces;
    else in.fail("display.tonemap", "is not a known tone curve: '" + tone + "'");
    in.colour("display.background", r.background);
    return p;
}

Project loadProjectFile(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error("'" + path + "': file not found");
    if (!fs::is_regular_file(path, ec)) throw Error("'" + path + "': is not a regular file");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("'" + path + "': cannot be read");
    std::ostringstream s;
    s << f.rdbuf();
    if (s.str().empty()) throw Error("'" + path + "': file is empty");
    return projectFromJson(s.str(), path);
}

void saveProjectFile(const Project& project, const std::string& path) {
    writeFileAtomically(path, projectToJson(project, path));
}

ReliefInputOptions reliefInputOptions(const Project& p) {
    ReliefInputOptions o;
    o.demo = p.model.demo;
    if (!o.demo) {
        o.depthPath = p.model.depthPath;
        o.colorPath = p.model.colorPath;
        o.normalsPath = p.model.normalsPath;
        o.reliefPath = p.model.reliefPath;
    }
    o.depth.invert = p.model.invert;
    o.depth.normalise = p.model.normalise;
    o.depth.channel = p.model.channel;
    o.depthScale = p.render.depthScale;
    o.tiling = p.render.tiling;
    return o;
}

std::vector<MissingInput> missingInputs(const Project& p) {
    std::vector<MissingInput> out;
    std::error_code ec;
    auto check = [&](const char* role, const std::string& path) {
        if (!path.empty() && !fs::exists(path, ec)) out.push_back({role, path});
    };
    check("depth", p.model.depthPath);
    check("color", p.model.colorPath);
    check("normals", p.model.normalsPath);
    check("relief", p.model.reliefPath);
    check("cone", p.model.conePath);
    check("probe", p.probe.probePath);
    check("light set", p.probe.lightSetPath);
    return out;
}

}  // namespace relievo
