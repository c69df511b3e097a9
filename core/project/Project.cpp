#include "core/project/Project.hpp"

#include "core/project/Parameters.hpp"

#include "core/image/AtomicFile.hpp"
#include "core/Error.hpp"
#include "core/io/InputFile.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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
        throw Error(quotedPath(file_) + ": '" + key + "' " + what);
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

// The JSON path "a.b" as a pointer "/a/b" (nested objects are created on assignment).
json::json_pointer pointer(std::string_view key) {
    std::string s = "/";
    for (char c : key) s += c == '.' ? '/' : c;
    return json::json_pointer(s);
}

}  // namespace

std::string projectToJson(const Project& p, const std::string& projectPath) {
    const fs::path base = fs::absolute(fs::path(projectPath)).parent_path();
    json j;
    j["format"] = projectFormat;
    j["generator"] = "Relievo 0.1.0";
    for (const Parameter& prm : parameters()) {
        json& v = j[pointer(prm.key)];
        switch (prm.kind) {
        case ParamKind::Bool: v = prm.get(p) != 0.0; break;
        case ParamKind::Int: v = std::llround(prm.get(p)); break;
        case ParamKind::Real: v = prm.get(p); break;
        case ParamKind::Enum: v = std::string(prm.choices->nameOf(int(prm.get(p)))); break;
        case ParamKind::Path: v = pathEntry(prm.textOf(p), base); break;
        case ParamKind::String: v = prm.textOf(p); break;
        case ParamKind::Colour: {
            const glm::vec3& c = prm.colourOf(p);
            v = {c.r, c.g, c.b};
            break;
        }
        case ParamKind::ProbeBuild:
            v = prm.build(const_cast<Project&>(p)) == ProbeBuildInputs{}
                    ? json(nullptr)
                    : json::parse(probeBuildToJson(prm.build(const_cast<Project&>(p)), base.string()));
            break;
        }
    }
    return j.dump(2) + "\n";
}

Project projectFromJson(const std::string& text, const std::string& projectPath) {
    json j;
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw Error(quotedPath(projectPath) + ": not a valid project file (damaged or truncated JSON at byte " +
                    std::to_string(e.byte) + ")");
    } catch (const json::exception&) {
        // A number the parser cannot hold (e.g. 1E1111): damaged, not a crash.
        throw Error(quotedPath(projectPath) + ": not a valid project file (a number out of range)");
    }
    if (!j.is_object()) throw Error(quotedPath(projectPath) + ": not a project file (expected a JSON object)");
    auto fmt = j.find("format");
    if (fmt == j.end()) throw Error(quotedPath(projectPath) + ": not a Relievo project (no 'format' number)");
    if (!fmt->is_number_integer()) throw Error(quotedPath(projectPath) + ": 'format' must be a whole number");
    // Compared in the JSON's own integer type: a number past int's range must not wrap to a
    // format this program knows (2^32 + 1 is not format 1).
    const bool newer = fmt->is_number_unsigned() ? fmt->get<std::uint64_t>() > std::uint64_t(projectFormat)
                                                 : fmt->get<std::int64_t>() > projectFormat;
    if (newer)
        throw Error(quotedPath(projectPath) + ": written by a newer Relievo (project format " + fmt->dump() +
                    "; this version reads up to " + std::to_string(projectFormat) + ")");
    if (fmt->get<std::int64_t>() < 1) throw Error(quotedPath(projectPath) + ": unknown project format " + fmt->dump());

    const fs::path base = fs::absolute(fs::path(projectPath)).parent_path();
    Reader in(j, projectPath);
    Project p;
    // Missing keys keep their defaults (older files); every present one is checked against the
    // table's kind and range.
    for (const Parameter& prm : parameters()) {
        const std::string key(prm.key);
        switch (prm.kind) {
        case ParamKind::Bool: {
            bool b = prm.get(p) != 0.0;
            in.boolean(key, b);
            prm.set(p, b ? 1.0 : 0.0);
            break;
        }
        case ParamKind::Int: {
            long long v = std::llround(prm.get(p));
            in.number(key, v, prm.min, prm.max);
            prm.set(p, double(v));
            break;
        }
        case ParamKind::Real: {
            double v = prm.get(p);
            in.number(key, v, prm.min, prm.max);
            prm.set(p, v);
            break;
        }
        case ParamKind::Enum: {
            std::string name(prm.choices->nameOf(int(prm.get(p))));
            in.string(key, name);
            const auto value = prm.choices->valueOf(name);
            if (!value) {
                if (prm.choices->noun.empty()) in.fail(key, "must be " + prm.choices->list() + ", it is '" + name + "'");
                in.fail(key, "is not a known " + std::string(prm.choices->noun) + ": '" + name + "'");
            }
            prm.set(p, double(*value));
            break;
        }
        case ParamKind::Path: in.path(key, prm.text(p), base); break;
        case ParamKind::String: in.string(key, prm.text(p)); break;
        case ParamKind::Colour: in.colour(key, prm.colour(p)); break;
        case ParamKind::ProbeBuild:
            if (const json* v = in.find(key); v && !v->is_null()) prm.build(p) = probeBuildFromJson(v->dump(), base.string(), projectPath);
            break;
        }
    }
    if (!p.model.demo && !p.model.demoModel && p.model.depthPath.empty() && p.model.reliefPath.empty())
        in.fail("model", "names no depth map and is not the demo");
    if (int(p.model.demoModel) + int(!p.model.geometryPath.empty()) + int(!p.model.meshPath.empty()) > 1)
        in.fail("model", "names more than one macrostructure (demo model, geometry image, mesh): choose one");
    if (p.model.demo && p.model.demoModel) in.fail("model", "is both the demo wall and the demo model");
    return p;
}

Project loadProjectFile(const std::string& path) {
    // The input gate: a regular, readable, non-empty file of at most maxProjectBytes (a FIFO or
    // a folder is refused before anything is opened).
    return projectFromJson(readInputFile(path, maxProjectBytes, "project"), path);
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
    check("geometry", p.model.geometryPath);
    check("mesh", p.model.meshPath);
    check("probe", p.probe.probePath);
    check("light set", p.probe.lightSetPath);
    return out;
}

}  // namespace relievo
