#include "core/probe/ProbeBuild.hpp"

#include "core/Error.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"
#include "core/probe/Hdr.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace relievo {

namespace fs = std::filesystem;
using nlohmann::json;

bool ProbeViewInputs::operator==(const ProbeViewInputs& o) const {
    auto sameCircle = [](const std::optional<BallCircle>& a, const std::optional<BallCircle>& b) {
        if (a.has_value() != b.has_value()) return false;
        return !a || (a->cx == b->cx && a->cy == b->cy && a->radius == b->radius);
    };
    return exposures == o.exposures && times == o.times && sameCircle(circle, o.circle);
}

bool ProbeBuildInputs::operator==(const ProbeBuildInputs& o) const {
    if (pairs.size() != o.pairs.size()) return false;
    for (std::size_t i = 0; i < pairs.size(); ++i)
        if (pairs[i].a != o.pairs[i].a || pairs[i].b != o.pairs[i].b) return false;
    return views == o.views && response == o.response && alignExposures == o.alignExposures && width == o.width &&
           automaticAlignment == o.automaticAlignment && maskPath == o.maskPath &&
           output == o.output;
}

namespace {

const char* const responseKeywords[] = {"auto", "linear", "recover"};

bool isKeyword(const std::string& r) {
    for (const char* k : responseKeywords)
        if (r == k) return true;
    return false;
}

json pathJson(const std::string& absolute, const fs::path& base) {
    if (absolute.empty()) return nullptr;
    std::error_code ec;
    const fs::path rel = fs::relative(fs::path(absolute), base, ec);
    return {{"relative", ec ? absolute : rel.generic_string()}, {"absolute", absolute}};
}

// Reads with the key's path in every message.
struct BuildReader {
    const std::string& file;
    const fs::path& base;
    [[noreturn]] void fail(const std::string& key, const std::string& what) const {
        throw Error(quotedPath(file) + ": 'lighting.build." + key + "' " + what);
    }
    std::string path(const json& v, const std::string& key) const {
        if (v.is_null()) return {};
        if (!v.is_object()) fail(key, "must be an object with 'relative' and 'absolute' paths");
        std::string rel, abs;
        if (v.contains("relative")) {
            if (!v["relative"].is_string()) fail(key + ".relative", "must be a string");
            rel = v["relative"].get<std::string>();
        }
        if (v.contains("absolute")) {
            if (!v["absolute"].is_string()) fail(key + ".absolute", "must be a string");
            abs = v["absolute"].get<std::string>();
        }
        if (rel.empty() && abs.empty()) fail(key, "names no file");
        fs::path candidate = rel.empty() ? fs::path(abs) : (fs::path(rel).is_absolute() ? fs::path(rel) : base / rel);
        std::error_code ec;
        if (!fs::exists(candidate, ec) && !abs.empty() && fs::exists(abs, ec)) candidate = abs;
        return candidate.lexically_normal().string();
    }
    double number(const json& v, const std::string& key, double lo, double hi) const {
        if (!v.is_number()) fail(key, "must be a number");
        const double d = v.get<double>();
        if (!std::isfinite(d) || d < lo || d > hi) {
            std::ostringstream s;
            s << "must be between " << lo << " and " << hi << ", it is " << d;
            fail(key, s.str());
        }
        return d;
    }
};

}  // namespace

std::string probeBuildToJson(const ProbeBuildInputs& b, const std::string& baseDir) {
    const fs::path base(baseDir);
    json j;
    j["views"] = json::array();
    for (const ProbeViewInputs& v : b.views) {
        json view;
        view["exposures"] = json::array();
        for (const std::string& e : v.exposures) view["exposures"].push_back(pathJson(e, base));
        view["times"] = v.times;
        view["circle"] = v.circle ? json::array({v.circle->cx, v.circle->cy, v.circle->radius}) : json(nullptr);
        j["views"].push_back(view);
    }
    if (isKeyword(b.response)) {
        j["response"] = b.response;
    } else {
        j["response"] = "file";
        j["response_file"] = pathJson(b.response, base);
    }
    j["align_exposures"] = b.alignExposures;
    j["width"] = b.width;
    j["alignment"] = b.automaticAlignment ? "auto" : "points";
    j["pairs"] = json::array();
    for (const PointPair& p : b.pairs) j["pairs"].push_back({p.a.x, p.a.y, p.b.x, p.b.y});
    j["mask"] = pathJson(b.maskPath, base);
    j["output"] = pathJson(b.output, base);
    return j.dump();
}

ProbeBuildInputs probeBuildFromJson(const std::string& text, const std::string& baseDir, const std::string& file) {
    const fs::path base(baseDir);
    const BuildReader in{file, base};
    json j;
    try {
        j = json::parse(text);
    } catch (const json::exception&) {
        throw Error(quotedPath(file) + ": 'lighting.build' is not valid JSON");
    }
    ProbeBuildInputs b;
    if (j.is_null()) return b;
    if (!j.is_object()) in.fail("", "must be an object");
    if (j.contains("views")) {
        const json& views = j["views"];
        if (!views.is_array() || views.size() > 2) in.fail("views", "must be a list of at most two views");
        for (std::size_t i = 0; i < views.size(); ++i) {
            const std::string key = "views." + std::to_string(i);
            const json& v = views[i];
            if (!v.is_object()) in.fail(key, "must be an object");
            ProbeViewInputs& out = b.views[i];
            if (v.contains("exposures")) {
                if (!v["exposures"].is_array() || v["exposures"].size() > 64) in.fail(key + ".exposures", "must be a list of at most 64 files");
                for (const json& e : v["exposures"]) out.exposures.push_back(in.path(e, key + ".exposures"));
            }
            if (v.contains("times")) {
                if (!v["times"].is_array()) in.fail(key + ".times", "must be a list of numbers");
                for (const json& t : v["times"]) out.times.push_back(in.number(t, key + ".times", 1e-9, 1e6));
                if (!out.times.empty() && out.times.size() != out.exposures.size())
                    in.fail(key + ".times", "must give one time per exposure (or none)");
            }
            if (v.contains("circle") && !v["circle"].is_null()) {
                const json& c = v["circle"];
                if (!c.is_array() || c.size() != 3) in.fail(key + ".circle", "must be [cx, cy, radius] in pixels");
                out.circle = BallCircle{in.number(c[0], key + ".circle", -1e6, 1e6), in.number(c[1], key + ".circle", -1e6, 1e6),
                                        in.number(c[2], key + ".circle", 1e-3, 1e6)};
            }
        }
    }
    if (j.contains("response")) {
        if (!j["response"].is_string()) in.fail("response", "must be auto, linear, recover or file");
        const std::string r = j["response"].get<std::string>();
        if (r == "file") b.response = in.path(j.value("response_file", json(nullptr)), "response_file");
        else if (isKeyword(r)) b.response = r;
        else in.fail("response", "must be auto, linear, recover or file, it is '" + r + "'");
        if (b.response.empty()) in.fail("response_file", "names no file");
    }
    if (j.contains("align_exposures")) {
        if (!j["align_exposures"].is_boolean()) in.fail("align_exposures", "must be true or false");
        b.alignExposures = j["align_exposures"].get<bool>();
    }
    if (j.contains("width")) {
        const double w = in.number(j["width"], "width", 16, 16384);
        if (w != std::floor(w) || int(w) % 2) in.fail("width", "must be an even whole number");
        b.width = int(w);
    }
    if (j.contains("alignment")) {
        const json& a = j["alignment"];
        if (!a.is_string() || (a.get<std::string>() != "auto" && a.get<std::string>() != "points"))
            in.fail("alignment", "must be auto or points");
        b.automaticAlignment = a.get<std::string>() == "auto";
    }
    if (j.contains("pairs")) {
        if (!j["pairs"].is_array() || j["pairs"].size() > 1000) in.fail("pairs", "must be a list of [ax, ay, bx, by]");
        for (const json& p : j["pairs"]) {
            if (!p.is_array() || p.size() != 4) in.fail("pairs", "must be a list of [ax, ay, bx, by]");
            b.pairs.push_back({{in.number(p[0], "pairs", -1e6, 1e6), in.number(p[1], "pairs", -1e6, 1e6)},
                               {in.number(p[2], "pairs", -1e6, 1e6), in.number(p[3], "pairs", -1e6, 1e6)}});
        }
    }
    if (j.contains("mask")) b.maskPath = in.path(j["mask"], "mask");
    if (j.contains("output")) b.output = in.path(j["output"], "output");
    return b;
}

namespace {

// Progress over a share [lo, hi) of the whole.
class SubProgress : public Progress {
public:
    SubProgress(Progress* parent, double lo, double hi) : parent_(parent), lo_(lo), hi_(hi) {}
    void report(double f) override {
        if (parent_) parent_->report(lo_ + (hi_ - lo_) * std::clamp(f, 0.0, 1.0));
    }
    bool cancelled() const override { return parent_ && parent_->cancelled(); }

private:
    Progress* parent_;
    double lo_, hi_;
};

std::string fixed(double v, int decimals) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(decimals);
    s << v;
    return s.str();
}

}  // namespace

ProbeBuildResult buildProbe(const ProbeBuildInputs& b, Progress* progress) {
    if (b.empty()) throw Error("probe build: the first view has no exposures");
    if (b.width < 16 || b.width % 2) throw Error("probe build: the lat-long width must be even and at least 16");
    const bool twoViews = !b.views[1].empty();
    ProbeBuildResult r;
    std::optional<ResponseCurve> curve;
    bool responseDecided = false;
    const double viewShare = twoViews ? 0.4 : 0.9;
    for (int v = 0; v < (twoViews ? 2 : 1); ++v) {
        const ProbeViewInputs& view = b.views[std::size_t(v)];
        SubProgress part(progress, v * viewShare, (v + 1) * viewShare);
        const std::string name = "view " + std::to_string(v + 1);
        if (!view.times.empty() && view.times.size() != view.exposures.size())
            throw Error("probe build: " + name + " has " + std::to_string(view.exposures.size()) + " exposures but " +
                        std::to_string(view.times.size()) + " times");
        std::vector<ExposureImage> series;
        for (std::size_t i = 0; i < view.exposures.size(); ++i)
            series.push_back(readExposure(view.exposures[i], view.times.empty() ? std::optional<double>() : view.times[i]));
        step(&part, 0.2);
        if (b.alignExposures) alignExposures(series);
        if (!responseDecided) {
            // One camera: the response recovered from the first view serves both.
            const bool eightBit = !series.front().linear && series.front().bitsPerChannel <= 8;
            if (b.response == "recover" || (b.response == "auto" && eightBit)) curve = recoverResponse(series);
            else if (b.response != "linear" && b.response != "auto") curve = loadResponse(b.response);
            responseDecided = true;
            r.notes.push_back(curve ? "response: recovered from view 1 (Debevec & Malik)" : "response: linear");
        }
        step(&part, 0.35);
        SubProgress mergePart(&part, 0.35, 0.7);
        MergeResult merged = mergeExposures(series, curve ? &*curve : nullptr, &mergePart);
        for (std::string& w : merged.warnings) r.warnings.push_back(name + ": " + w);
        r.circles[std::size_t(v)] = view.circle ? *view.circle : fitBallCircle(merged.hdr);
        const BallCircle& c = r.circles[std::size_t(v)];
        r.notes.push_back(name + ": " + std::to_string(series.size()) + " exposures, " + std::to_string(merged.clippedPixels) +
                          " clipped pixels; ball at " + fixed(c.cx, 1) + ", " + fixed(c.cy, 1) + " radius " + fixed(c.radius, 1) +
                          (view.circle ? "" : " (fitted)"));
        PanoramaOptions o;
        o.width = b.width;
        o.height = b.width / 2;
        o.circle = c;
        SubProgress unwrapPart(&part, 0.7, 1.0);
        try {
            r.views[std::size_t(v)] = convertPanorama(merged.hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, o, &unwrapPart);
        } catch (const Cancelled&) {
            throw;
        } catch (const Error& e) {
            throw Error(quotedPath(view.exposures.front()) + ": " + e.what());
        }
        r.merged[std::size_t(v)] = std::move(merged.hdr);
        r.clipMasks[std::size_t(v)] = std::move(merged.clipMask);
    }
    if (!twoViews) {
        r.probe = r.views[0];
        step(progress, 1.0);
        return r;
    }
    SubProgress alignPart(progress, 0.8, 0.95);
    const int w = b.width, h = b.width / 2;
    r.rotation = b.automaticAlignment ? alignAutomatically(r.views[0], r.views[1], {}, &alignPart)
                                      : rotationFromPairs(b.pairs, w, h);
    r.notes.push_back(std::string(b.automaticAlignment ? "aligned automatically: " : "aligned by point pairs: ") +
                      std::to_string(r.rotation.inliers) + " pairs, residual rms " + fixed(r.rotation.rmsResidualDegrees, 3) + "°, max " +
                      fixed(r.rotation.maxResidualDegrees, 3) + "°");
    r.views[1] = rotateLatLong(r.views[1], r.rotation.r);
    if (!b.maskPath.empty()) {
        r.mask = readImage(b.maskPath);
        if (r.mask.width != w || r.mask.height != h)
            throw Error(quotedPath(b.maskPath) + ": the mask is " + std::to_string(r.mask.width) + "×" + std::to_string(r.mask.height) +
                        " but the probe is " + std::to_string(w) + "×" + std::to_string(h));
    } else {
        const glm::dvec3 forward(-1, 0, 0);
        r.mask = proposeBlendMask(w, h, forward, r.rotation.r * forward);
    }
    r.probe = blendProbes(r.views[0], r.views[1], r.mask);
    step(progress, 1.0);
    return r;
}

}  // namespace relievo
