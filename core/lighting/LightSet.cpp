#include "core/lighting/LightSet.hpp"

#include "core/image/AtomicFile.hpp"
#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

namespace relievo {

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

namespace {

// Within this of 1: JSON holds 17 significant digits, float EXR about 7 (half EXR about 3).
constexpr double jsonUnitTolerance = 1e-6;
constexpr double exrUnitTolerance = 1e-3;

// Checks one light as read; `where` is "light 3" for messages. Directions must be finite and
// of unit length (within `tolerance`), powers finite, non-negative and within a float.
void checkLight(const std::string& path, std::size_t index, const SampledLight& l, double tolerance) {
    const std::string where = quotedPath(path) + ": light " + std::to_string(index) + " ";
    auto text = [](const glm::dvec3& v) {
        std::ostringstream o;
        o << "(" << v.x << ", " << v.y << ", " << v.z << ")";
        return o.str();
    };
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(l.direction[c])) throw Error(where + "has a non-finite direction " + text(l.direction));
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(l.power[c]) || l.power[c] < 0)
            throw Error(where + "has a negative or non-finite power " + text(l.power));
    const double len = std::sqrt(l.direction.x * l.direction.x + l.direction.y * l.direction.y + l.direction.z * l.direction.z);
    if (!(std::fabs(len - 1.0) <= tolerance))
        throw Error(where + "has a direction of length " + std::to_string(len) + "; light directions must be unit vectors");
    if (std::max({l.power.x, l.power.y, l.power.z}) > FLT_MAX) throw Error(where + "has a power that does not fit a 32-bit float");
}

std::string tooMany(std::size_t n) {
    return std::to_string(n) + " lights; at most " + std::to_string(maxLightSetSize) + " can be rendered";
}

}  // namespace

LightSet loadLightSetJson(const std::string& path) {
    const std::string text = readInputFile(path, maxLightSetJsonBytes, "light set");  // the gate
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception&) {
        throw Error(quotedPath(path) + ": not a valid light set (damaged or truncated JSON)");
    }
    auto fail = [&](const std::string& what) { return Error(quotedPath(path) + ": " + what); };
    if (!j.is_object() || !j.contains("format")) throw fail("not a light set (no 'format')");
    // A whole number that fits: 1.0, 1e300 or 2^64 is not format 1.
    if (!j["format"].is_number_integer()) throw fail("'format' must be a whole number, got " + j["format"].dump());
    if (j["format"] != 1) throw fail("light set format " + j["format"].dump() + " is not known");
    LightSet s;
    if (j.contains("sampler") && j["sampler"].is_string()) s.sampler = j["sampler"];
    if (j.contains("probe") && j["probe"].is_string()) s.probe = j["probe"];
    if (!j.contains("lights") || !j["lights"].is_array()) throw fail("'lights' must be a list");
    if (j["lights"].empty()) throw fail("the light set has no lights");
    if (j["lights"].size() > std::size_t(maxLightSetSize)) throw fail(tooMany(j["lights"].size()));
    std::size_t index = 0;
    for (const auto& l : j["lights"]) {
        const std::string where = "light " + std::to_string(index) + ": ";
        if (!l.is_object()) throw fail(where + "each light must be an object with 'direction' and 'power'");
        auto vec = [&](const char* key) {
            if (!l.contains(key) || !l[key].is_array() || l[key].size() != 3)
                throw fail(where + "each light needs '" + key + "' as three numbers");
            glm::dvec3 v;
            for (int i = 0; i < 3; ++i) {
                if (!l[key][i].is_number()) throw fail(where + quotedPath(key) + " must hold numbers");
                v[i] = l[key][i].get<double>();
            }
            return v;
        };
        SampledLight light{vec("direction"), vec("power")};
        checkLight(path, index, light, jsonUnitTolerance);
        s.lights.push_back(light);
        ++index;
    }
    return s;
}

void saveLightSetExr(const LightSet& set, const std::string& path) {
    if (set.lights.empty()) throw Error(quotedPath(path) + ": an empty light set cannot be written as an image");
    Image img(int(set.lights.size()), 2, 3);
    for (int i = 0; i < img.width; ++i)
        for (int c = 0; c < 3; ++c) {
            img.at(i, 0, c) = float(set.lights[i].direction[c]);
            img.at(i, 1, c) = float(set.lights[i].power[c]);
        }
    writeImage(path, img, {PixelFormat::Float, {"R", "G", "B"}});
}

LightSet loadLightSetExr(const std::string& path) {
    // The header first: an image that is not n x 2, or holds too many lights, is refused
    // before its pixels are decoded.
    const ImageInfo header = probeImage(path);
    if (header.height != 2 || header.channels < 3)
        throw Error(quotedPath(path) + ": a light set image is n x 2 with RGB channels, this one is " + std::to_string(header.width) +
                    "x" + std::to_string(header.height) + " with " + std::to_string(header.channels) + " channels");
    if (header.width > maxLightSetSize) throw Error(quotedPath(path) + ": " + tooMany(std::size_t(header.width)));
    Image img = readImage(path);
    if (img.height != 2 || img.channels < 3 || img.width > maxLightSetSize)
        throw Error(quotedPath(path) + ": a light set image is n x 2 with RGB channels");
    LightSet s;
    for (int i = 0; i < img.width; ++i) {
        SampledLight l;
        for (int c = 0; c < 3; ++c) l.direction[c] = img.at(i, 0, c), l.power[c] = img.at(i, 1, c);
        checkLight(path, std::size_t(i), l, exrUnitTolerance);
        l.direction /= std::sqrt(l.direction.x * l.direction.x + l.direction.y * l.direction.y + l.direction.z * l.direction.z);
        s.lights.push_back(l);  // float storage: renormalised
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
