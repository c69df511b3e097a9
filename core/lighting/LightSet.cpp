#include "core/lighting/LightSet.hpp"

#include "core/image/AtomicFile.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"

#include <nlohmann/json.hpp>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace relievo {
namespace fs = std::filesystem;

glm::dvec3 LightSet::totalPower() const {
    glm::dvec3 t(0.0);
    for (const auto& l : lights) t += l.power;
    return t;
}

void saveLightSetJson(const LightSet& set, const std::string& path) {
    checkOutputPath(path);
    std::ostringstream out;
    out.precision(17);
    out << "{\n  \"format\": 1,\n  \"sampler\": " << nlohmann::json(set.sampler).dump() << ",\n  \"probe\": "
        << nlohmann::json(set.probe).dump() << ",\n  \"lights\": [";
    for (std::size_t i = 0; i < set.lights.size(); ++i) {
        const auto& l = set.lights[i];
        out << (i ? ",\n" : "\n") << "    {\"direction\": [" << l.direction.x << ", " << l.direction.y << ", " << l.direction.z
            << "], \"power\": [" << l.power.x << ", " << l.power.y << ", " << l.power.z << "]}";
    }
    out << "\n  ]\n}\n";
    writeFileAtomically(path, out.str());
}

LightSet loadLightSetJson(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error("'" + path + "': file not found or unreadable");
    nlohmann::json j;
    try {
        f >> j;
    } catch (const nlohmann::json::exception&) {
        throw Error("'" + path + "': not a valid light set (damaged or truncated JSON)");
    }
    auto fail = [&](const std::string& what) { return Error("'" + path + "': " + what); };
    if (!j.is_object() || !j.contains("format") || !j["format"].is_number_integer()) throw fail("not a light set (no 'format')");
    if (j["format"] != 1) throw fail("light set format " + j["format"].dump() + " is not known");
    LightSet s;
    if (j.contains("sampler") && j["sampler"].is_string()) s.sampler = j["sampler"];
    if (j.contains("probe") && j["probe"].is_string()) s.probe = j["probe"];
    if (!j.contains("lights") || !j["lights"].is_array()) throw fail("'lights' must be a list");
    if (j["lights"].empty()) throw fail("the light set has no lights");
    if (j["lights"].size() > std::size_t(maxLightSetSize))
        throw fail(std::to_string(j["lights"].size()) + " lights; at most " + std::to_string(maxLightSetSize) + " can be rendered");
    for (const auto& l : j["lights"]) {
        auto vec = [&](const char* key) {
            if (!l.contains(key) || !l[key].is_array() || l[key].size() != 3) throw fail(std::string("each light needs '") + key + "' as three numbers");
            glm::dvec3 v;
            for (int i = 0; i < 3; ++i) {
                if (!l[key][i].is_number()) throw fail(std::string("'") + key + "' must hold numbers");
                v[i] = l[key][i].get<double>();
                if (!std::isfinite(v[i])) throw fail(std::string("'") + key + "' holds a non-finite number");
            }
            return v;
        };
        SampledLight light{vec("direction"), vec("power")};
        const double len = std::sqrt(light.direction.x * light.direction.x + light.direction.y * light.direction.y +
                                     light.direction.z * light.direction.z);
        if (std::fabs(len - 1.0) > 1e-6) throw fail("light directions must be unit vectors");
        if (light.power.x < 0 || light.power.y < 0 || light.power.z < 0) throw fail("light powers must not be negative");
        if (std::max({light.power.x, light.power.y, light.power.z}) > FLT_MAX) throw fail("light powers must fit a 32-bit float");
        s.lights.push_back(light);
    }
    return s;
}

void saveLightSetExr(const LightSet& set, const std::string& path) {
    if (set.lights.empty()) throw Error("'" + path + "': an empty light set cannot be written as an image");
    Image img(int(set.lights.size()), 2, 3);
    for (int i = 0; i < img.width; ++i)
        for (int c = 0; c < 3; ++c) {
            img.at(i, 0, c) = float(set.lights[i].direction[c]);
            img.at(i, 1, c) = float(set.lights[i].power[c]);
        }
    writeImage(path, img, {PixelFormat::Float, {"R", "G", "B"}});
}

LightSet loadLightSetExr(const std::string& path) {
    Image img = readImage(path);
    if (img.height != 2 || img.channels < 3) throw Error("'" + path + "': a light set image is n x 2 with RGB channels");
    if (img.width > maxLightSetSize)
        throw Error("'" + path + "': " + std::to_string(img.width) + " lights; at most " + std::to_string(maxLightSetSize) + " can be rendered");
    LightSet s;
    for (int i = 0; i < img.width; ++i) {
        SampledLight l;
        for (int c = 0; c < 3; ++c) l.direction[c] = img.at(i, 0, c), l.power[c] = img.at(i, 1, c);
        const double len = std::sqrt(l.direction.x * l.direction.x + l.direction.y * l.direction.y + l.direction.z * l.direction.z);
        if (!(len > 0.5)) throw Error("'" + path + "': light " + std::to_string(i) + " has no direction");
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(l.power[c]) || l.power[c] < 0.0)
                throw Error("'" + path + "': light " + std::to_string(i) + " has a negative or non-finite power");
        l.direction /= len;  // float storage: renormalise
        s.lights.push_back(l);
    }
    return s;
}

LightSet loadLightSetFile(const std::string& path) {
    return fileExtension(path) == ".exr" ? loadLightSetExr(path) : loadLightSetJson(path);
}

namespace {
// Columns: where world T, B, N point in the probe frame (ALGORITHMS.md §1 presets).
void basis(ProbePlacement p, glm::dvec3& t, glm::dvec3& b, glm::dvec3& n) {
    if (p == ProbePlacement::Wall) {
        t = {0, -1, 0}, b = {0, 0, 1}, n = {-1, 0, 0};  // normal to the horizon at the centre column, +v up
    } else {
        t = {0, 1, 0}, b = {-1, 0, 0}, n = {0, 0, 1};  // normal to the zenith, +v along -x
    }
}
glm::dvec3 rotateZ(const glm::dvec3& d, double degrees) {
    const double a = degrees * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
    return {c * d.x - s * d.y, s * d.x + c * d.y, d.z};
}
}  // namespace

glm::dvec3 probeToWorld(const glm::dvec3& d, ProbePlacement placement, double azimuth) {
    // The environment turns by +az about the probe's z (counter-clockwise seen from above).
    const glm::dvec3 r = rotateZ(d, azimuth);
    glm::dvec3 t, b, n;
    basis(placement, t, b, n);
    return {r.x * t.x + r.y * t.y + r.z * t.z, r.x * b.x + r.y * b.y + r.z * b.z, r.x * n.x + r.y * n.y + r.z * n.z};
}

glm::dvec3 worldToProbe(const glm::dvec3& w, ProbePlacement placement, double azimuth) {
    glm::dvec3 t, b, n;
    basis(placement, t, b, n);
    return rotateZ(w.x * t + w.y * b + w.z * n, -azimuth);
}

}  // namespace relievo
