#include "core/probe/Hdr.hpp"

#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/photo.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>

namespace relievo {

namespace {

std::string q(const std::string& path) { return quotedPath(path); }

std::string sizeText(const Image& im) { return std::to_string(im.width) + "×" + std::to_string(im.height); }

// RGB from 1 (grey), 2 (grey + alpha), 3 or 4 (RGBA) channels.
Image toRgb(const Image& in, const std::string& path) {
    if (in.channels == 3) return in;
    if (in.channels < 1 || in.channels > 4)
        throw Error(q(path) + ": " + std::to_string(in.channels) +
                    " channels cannot be used as an exposure (expected grey, grey+alpha, RGB or RGBA)");
    Image out(in.width, in.height, 3);
    const std::size_t n = std::size_t(in.width) * std::size_t(in.height);
    for (std::size_t i = 0; i < n; ++i) {
        const float* s = &in.pixels[i * std::size_t(in.channels)];
        float* d = &out.pixels[i * 3];
        if (in.channels <= 2) d[0] = d[1] = d[2] = s[0];
        else d[0] = s[0], d[1] = s[1], d[2] = s[2];
    }
    return out;
}

float paramFloat(const OIIO::ImageSpec& spec, const char* name) {
    const OIIO::ParamValue* p = spec.find_attribute(name);
    if (!p) return 0.0f;
    const float v = p->get_float(0.0f);
    return std::isfinite(v) ? v : 0.0f;
}

// EXIF fields from the header (a second, header-only open; the file passed ImageIO's checks).
void readExif(const std::string& path, Exposure& e) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return;
    }
    const OIIO::ImageSpec& spec = in->spec();
    e.seconds = paramFloat(spec, "ExposureTime");
    e.fNumber = paramFloat(spec, "FNumber");
    e.iso = paramFloat(spec, "Exif:ISOSpeedRatings");  // EXIF 2.2's name
    if (e.iso <= 0) e.iso = paramFloat(spec, "Exif:PhotographicSensitivity");  // EXIF 2.3's, as OpenImageIO 2.4 reads it
    const std::string make = spec.get_string_attribute("Make"), model = spec.get_string_attribute("Model");
    e.camera = make.empty() ? model : (model.empty() ? make : make + " " + model);
    in->close();
}

// RAW through OpenImageIO's raw plugin, asked for linear output (no sRGB curve, no auto brightening).
Image readRawLinear(const std::string& path, const ImageInfo& info) {
    OIIO::ImageSpec config;
    config.attribute("raw:ColorSpace", "linear");
    config.attribute("raw:auto_bright", 0);
    config.attribute("raw:use_camera_wb", 1);
    config.attribute("raw:HighlightMode", 0);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) throw Error(q(path) + ": not a readable RAW file (" + OIIO::geterror() + ")");
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width != info.width || spec.height != info.height || spec.nchannels < 1)
        throw Error(q(path) + ": the RAW decoder's size differs from the header's");
    Image image(spec.width, spec.height, spec.nchannels);
    const bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data());
    const std::string err = ok ? std::string() : in->geterror();
    in->close();
    if (!ok) throw Error(q(path) + ": damaged RAW data (" + err + ")");
    return image;
}

enum class Kind { Code8, Code16, Linear };

Kind kindOf(const ExposureImage& e) {
    if (e.linear || e.isFloat) return Kind::Linear;
    return e.bitsPerChannel <= 8 ? Kind::Code8 : Kind::Code16;
}

const char* kindName(Kind k) {
    switch (k) {
    case Kind::Code8: return "8-bit";
    case Kind::Code16: return "16-bit";
    case Kind::Linear: return "linear (float or RAW)";
    }
    return "";
}

std::string describe(const ExposureImage& e) { return q(e.exposure.path) + " (" + kindName(kindOf(e)) + ")"; }

void checkSeries(const std::vector<ExposureImage>& ex, const char* what) {
    if (ex.size() < 2)
        throw Error(std::string(what) + " needs at least 2 exposures, got " + std::to_string(ex.size()) +
                    (ex.empty() ? std::string() : " (" + q(ex[0].exposure.path) + ")"));
    const ExposureImage& first = ex[0];
    for (const ExposureImage& e : ex) {
        const std::string& p = e.exposure.path;
        if (e.image.channels != 3 || e.image.empty() ||
            e.image.pixels.size() != std::size_t(e.image.width) * std::size_t(e.image.height) * 3u)
            throw Error(q(p) + ": " + std::to_string(e.image.channels) +
                        " channels cannot be merged (expected RGB; readExposure expands grey)");
        if (!(e.exposure.seconds > 0) || !std::isfinite(e.exposure.seconds))
            throw Error(q(p) + ": exposure time " + std::to_string(e.exposure.seconds) + " s is not positive");
        if (e.image.width != first.image.width || e.image.height != first.image.height)
            throw Error(q(p) + " is " + sizeText(e.image) + " but " + q(first.exposure.path) + " is " +
                        sizeText(first.image) + ": exposures must have the same size");
        if (kindOf(e) != kindOf(first))
            throw Error("cannot mix " + describe(first) + " with " + describe(e) + " in one exposure series");
    }
    for (std::size_t i = 0; i < ex.size(); ++i)
        for (std::size_t j = i + 1; j < ex.size(); ++j)
            if (std::abs(ex[i].exposure.seconds - ex[j].exposure.seconds) <= 1e-9 * ex[i].exposure.seconds)
                throw Error(q(ex[i].exposure.path) + " and " + q(ex[j].exposure.path) + " have the same exposure time (" +
                            std::to_string(ex[i].exposure.seconds) + " s): each exposure needs its own time");
}

int code8(float v) { return std::clamp(int(std::lround(double(v) * 255.0)), 0, 255); }

// The hat weight on [0, 1].
inline double hat(double z) { return std::max(0.0, std::min(z, 1.0 - z)); }

// `where`: the quoted file name, or a description, that starts each message.
void checkCurve(const ResponseCurve& r, const std::string& where) {
    static const char* names[3] = {"r", "g", "b"};
    for (int c = 0; c < 3; ++c) {
        if (r.g[c].size() != 256)
            throw Error(where + ": response curve '" + names[c] + "' has " + std::to_string(r.g[c].size()) +
                        " values, expected 256");
        for (int z = 0; z < 256; ++z) {
            if (!std::isfinite(r.g[c][z]))
                throw Error(where + ": response curve '" + names[c] + "' is not finite at code " + std::to_string(z));
            if (z > 0 && r.g[c][z] < r.g[c][z - 1])
                throw Error(where + ": response curve '" + names[c] + "' decreases at code " + std::to_string(z) +
                            " (a response must be monotonic)");
        }
    }
}

}  // namespace

ExposureImage readExposure(const std::string& path, std::optional<double> seconds) {
    ExposureImage out;
    const ImageInfo probe = probeImage(path);
    Image raw;
    ImageInfo info = probe;
    if (probe.formatName == "raw") {
        raw = readRawLinear(path, probe);
        out.linear = true;
        out.bitsPerChannel = 16;
        out.isFloat = false;
    } else {
        raw = readImage(path, &info);
        out.bitsPerChannel = info.bitsPerChannel;
        out.isFloat = info.isFloat;
        out.linear = info.isFloat;
    }
    out.image = toRgb(raw, path);
    out.exposure.path = path;
    readExif(path, out.exposure);
    if (seconds) {
        out.exposure.seconds = *seconds;
        out.exposure.fromExif = false;
    } else if (out.exposure.seconds > 0) {
        out.exposure.fromExif = true;
    } else {
        throw Error(q(path) + ": no exposure time in its EXIF; give the times");
    }
    if (!(out.exposure.seconds > 0) || !std::isfinite(out.exposure.seconds))
        throw Error(q(path) + ": exposure time " + std::to_string(out.exposure.seconds) + " s is not positive");
    return out;
}

ResponseCurve recoverResponse(const std::vector<ExposureImage>& exposures, double smoothness, int samples) {
    checkSeries(exposures, "recovering a response curve");
    for (const ExposureImage& e : exposures)
        if (kindOf(e) != Kind::Code8)
            throw Error(q(e.exposure.path) + ": a response curve is recovered from 8-bit images only, this one is " +
                        kindName(kindOf(e)));
    if (!(smoothness > 0) || !std::isfinite(smoothness)) throw Error("response smoothness must be positive");
    if (samples < 1) throw Error("response recovery needs at least 1 sample");
    // The sample pixels are ours, not OpenCV's grid: OpenCV weighs saturated and black values by
    // 1, not 0, so a pixel saturated in every exposure (the sun) would pull the curve's ends.
    // Candidates on a regular grid (about 4 per sample); those saturated or black in every
    // exposure in some channel carry no information and are dropped; of the rest, `samples`
    // evenly spaced in the order of the middle exposure's brightness (a spread of values).
    // They go to cv::CalibrateDebevec as a 1 × N image, on which its non-random grid takes
    // every pixel.
    const int w = exposures[0].image.width, h = exposures[0].image.height;
    std::vector<std::size_t> byTime(exposures.size());
    std::iota(byTime.begin(), byTime.end(), std::size_t(0));
    std::sort(byTime.begin(), byTime.end(),
              [&](std::size_t a, std::size_t b) { return exposures[a].exposure.seconds < exposures[b].exposure.seconds; });
    const Image& middle = exposures[byTime[byTime.size() / 2]].image;
    const double cells = std::max(1.0, std::min(double(w) * h, 4.0 * samples));
    const double stepLen = std::max(1.0, std::sqrt(double(w) * h / cells));
    std::vector<std::pair<float, std::size_t>> candidates;  // (middle brightness, pixel)
    for (double fy = stepLen / 2; fy < h; fy += stepLen)
        for (double fx = stepLen / 2; fx < w; fx += stepLen) {
            const std::size_t pix = std::size_t(int(fy)) * std::size_t(w) + std::size_t(int(fx));
            bool useful = true;
            for (int c = 0; c < 3 && useful; ++c) {
                bool allSaturated = true, allBlack = true;
                for (const ExposureImage& e : exposures) {
                    const int z = code8(e.image.pixels[pix * 3 + std::size_t(c)]);
                    allSaturated = allSaturated && z == 255;
                    allBlack = allBlack && z == 0;
                }
                useful = !allSaturated && !allBlack;
            }
            if (useful)
                candidates.emplace_back(middle.pixels[pix * 3] + middle.pixels[pix * 3 + 1] + middle.pixels[pix * 3 + 2], pix);
        }
    if (candidates.size() < 2)
        throw Error(q(exposures[0].exposure.path) + " and the other " + std::to_string(exposures.size() - 1) +
                    " exposures: too few pixels are neither saturated nor black in every exposure to recover a response");
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::size_t count = std::min(candidates.size(), std::size_t(samples));
    std::vector<std::size_t> chosen;
    for (std::size_t i = 0; i < count; ++i)
        chosen.push_back(candidates[count == 1 ? 0 : i * (candidates.size() - 1) / (count - 1)].second);
    std::vector<cv::Mat> mats;
    std::vector<float> times;
    for (const ExposureImage& e : exposures) {
        cv::Mat m(1, int(chosen.size()), CV_8UC3);
        auto* row = m.ptr<unsigned char>(0);
        for (std::size_t i = 0; i < chosen.size(); ++i)
            for (int c = 0; c < 3; ++c)
                row[i * 3 + std::size_t(c)] = static_cast<unsigned char>(code8(e.image.pixels[chosen[i] * 3 + std::size_t(c)]));
        mats.push_back(m);
        times.push_back(float(e.exposure.seconds));
    }
    samples = int(chosen.size());
    cv::Mat curve;
    try {
        auto calibrate = cv::createCalibrateDebevec(samples, float(smoothness), false);
        calibrate->process(mats, curve, cv::Mat(times).reshape(1, int(times.size())));
    } catch (const cv::Exception& ex) {
        throw Error("response recovery failed (OpenCV: " + std::string(ex.what()) + ")");
    }
    if (curve.rows * curve.cols != 256 || curve.channels() != 3 || curve.depth() != CV_32F)
        throw Error("response recovery returned an unexpected curve");
    ResponseCurve r;
    r.camera = exposures[0].exposure.camera;
    for (int c = 0; c < 3; ++c) {
        r.g[c].resize(256);
        for (int z = 0; z < 256; ++z) {
            const float v = curve.ptr<cv::Vec3f>(0)[z][c];  // OpenCV returns exp(g)
            r.g[c][z] = v > 0 ? std::log(v) : -std::numeric_limits<float>::infinity();
        }
        // Codes below the first finite value take it; then a running maximum.
        int firstFinite = 0;
        while (firstFinite < 256 && !std::isfinite(r.g[c][firstFinite])) ++firstFinite;
        if (firstFinite == 256) throw Error("response recovery returned a non-finite curve");
        for (int z = 0; z < firstFinite; ++z) r.g[c][z] = r.g[c][firstFinite];
        for (int z = 1; z < 256; ++z) r.g[c][z] = std::max(r.g[c][z], r.g[c][z - 1]);
    }
    return r;
}

void saveResponse(const ResponseCurve& response, const std::string& path) {
    checkCurve(response, q(path));
    nlohmann::json j;
    j["format"] = "relievo-response";
    j["version"] = 1;
    j["camera"] = response.camera;
    j["g"] = {{"r", response.g[0]}, {"g", response.g[1]}, {"b", response.g[2]}};
    writeFileAtomically(path, j.dump() + "\n");
}

ResponseCurve loadResponse(const std::string& path) {
    const std::string text = readInputFile(path, 1u << 20, "response curve");
    ResponseCurve r;
    try {
        const nlohmann::json j = nlohmann::json::parse(text);
        if (!j.is_object() || j.value("format", std::string()) != "relievo-response")
            throw Error(q(path) + ": not a response curve file (no \"format\": \"relievo-response\")");
        if (j.value("version", 0) != 1)
            throw Error(q(path) + ": unsupported response curve version");
        if (j.contains("camera") && j["camera"].is_string()) r.camera = j["camera"].get<std::string>();
        static const char* names[3] = {"r", "g", "b"};
        if (!j.contains("g") || !j["g"].is_object()) throw Error(q(path) + ": response curve file has no \"g\" object");
        for (int c = 0; c < 3; ++c) {
            const auto it = j["g"].find(names[c]);
            if (it == j["g"].end() || !it->is_array())
                throw Error(q(path) + ": response curve '" + names[c] + "' is missing");
            for (const auto& v : *it) {
                if (!v.is_number()) throw Error(q(path) + ": response curve '" + names[c] + "' holds a value that is not a number");
                r.g[c].push_back(v.get<float>());
            }
        }
    } catch (const nlohmann::json::exception& e) {
        throw Error(q(path) + ": damaged response curve file (" + e.what() + ")");
    }
    checkCurve(r, q(path));
    return r;
}

MergeResult mergeExposures(const std::vector<ExposureImage>& exposures, const ResponseCurve* response, Progress* progress) {
    checkSeries(exposures, "merging exposures");
    const Kind kind = kindOf(exposures[0]);
    if (response) {
        if (kind != Kind::Code8)
            throw Error(q(exposures[0].exposure.path) + ": a response curve applies to 8-bit exposures only, this one is " +
                        kindName(kind));
        checkCurve(*response, "merging " + q(exposures[0].exposure.path) + " ...");
    }
    step(progress, 0.0);
    const int w = exposures[0].image.width, h = exposures[0].image.height;
    const std::size_t n = exposures.size();
    // Exposures sorted by time: shortest first.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return exposures[a].exposure.seconds < exposures[b].exposure.seconds; });
    std::vector<const float*> px(n);
    std::vector<double> dt(n), lnDt(n);
    for (std::size_t k = 0; k < n; ++k) {
        px[k] = exposures[order[k]].image.pixels.data();
        dt[k] = exposures[order[k]].exposure.seconds;
        lnDt[k] = std::log(dt[k]);
    }
    // The weight and the per-exposure estimate of one value, by kind.
    std::array<double, 256> hat8{};
    for (int z = 0; z < 256; ++z) hat8[z] = hat(z / 255.0);

    MergeResult result;
    result.hdr = Image(w, h, 3);
    result.clipMask = Image(w, h, 1);
    std::atomic<std::size_t> clipped{0};
    std::atomic<bool> stop{false};

    auto rows = [&](int y0, int y1) {
        std::size_t localClipped = 0;
        for (int y = y0; y < y1; ++y) {
            if ((y & 15) == 0 && progress && progress->cancelled()) {
                stop = true;
                return;
            }
            for (int x = 0; x < w; ++x) {
                const std::size_t base = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
                bool pixelClipped = false;
                for (int c = 0; c < 3; ++c) {
                    double sw = 0, sum = 0;
                    int shortestSaturated = -1;
                    for (std::size_t k = 0; k < n; ++k) {
                        const float v = px[k][base + std::size_t(c)];
                        if (response) {
                            const int z = code8(v);
                            const double wt = hat8[z];
                            if (wt > 0) sw += wt, sum += wt * (double(response->g[c][z]) - lnDt[k]);
                            else if (z == 255 && shortestSaturated < 0) shortestSaturated = int(k);
                        } else {
                            const double z = std::isfinite(v) ? double(v) : 0.0;
                            const double wt = kind == Kind::Code8 ? hat8[code8(v)] : hat(z);
                            if (wt > 0) sw += wt, sum += wt * z / dt[k];
                            else if (z >= 1.0 && shortestSaturated < 0) shortestSaturated = int(k);
                        }
                    }
                    double e;
                    if (sw > 0) {
                        e = response ? std::exp(sum / sw) : sum / sw;
                    } else {
                        // Saturated somewhere: the shortest saturated exposure's value, flagged.
                        // Black everywhere: the longest exposure's value, not flagged.
                        const std::size_t k = shortestSaturated >= 0 ? std::size_t(shortestSaturated) : n - 1;
                        const float v = px[k][base + std::size_t(c)];
                        if (response) e = std::exp(double(response->g[c][code8(v)]) - lnDt[k]);
                        else e = std::max(0.0, std::isfinite(v) ? double(v) : 0.0) / dt[k];
                        if (shortestSaturated >= 0) pixelClipped = true;
                    }
                    result.hdr.pixels[base + std::size_t(c)] = float(e);
                }
                if (pixelClipped) {
                    result.clipMask.pixels[std::size_t(y) * std::size_t(w) + std::size_t(x)] = 1.0f;
                    ++localClipped;
                }
            }
        }
        clipped += localClipped;
    };

    // Bands of rows in sequence (progress between them), each band in parallel.
    const int bands = std::clamp(h / 16, 1, 32);
    for (int b = 0; b < bands; ++b) {
        const int b0 = int(std::int64_t(h) * b / bands), b1 = int(std::int64_t(h) * (b + 1) / bands);
        tbb::parallel_for(tbb::blocked_range<int>(b0, b1, 4),
                          [&](const tbb::blocked_range<int>& r) { rows(r.begin(), r.end()); });
        if (stop) throw Cancelled();
        step(progress, double(b + 1) / bands);
    }
    result.clippedPixels = clipped;
    if (result.clippedPixels > 0) {
        const double share = 100.0 * double(result.clippedPixels) / (double(w) * double(h));
        result.warnings.push_back(std::to_string(result.clippedPixels) + " pixels (" + std::to_string(share).substr(0, 5) +
                                  "%) are saturated in every exposure, even the shortest (" + q(exposures[order[0]].exposure.path) +
                                  "): their values are lower bounds");
    }
    return result;
}

std::vector<std::pair<int, int>> alignExposures(std::vector<ExposureImage>& exposures, int maxBits) {
    checkSeries(exposures, "aligning exposures");
    if (maxBits < 1 || maxBits > 10) throw Error("alignment levels must be 1 to 10, got " + std::to_string(maxBits));
    const std::size_t n = exposures.size();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return exposures[a].exposure.seconds < exposures[b].exposure.seconds; });
    const std::size_t pivot = order[n / 2];
    const bool linear = kindOf(exposures[0]) == Kind::Linear;
    // Greyscale 8-bit for the bitmaps. Thresholding at the median is invariant under monotonic
    // maps, so linear values are only scaled (by their 99th percentile) and gamma-encoded.
    auto grey = [&](const ExposureImage& e) {
        const Image& im = e.image;
        std::vector<float> g(std::size_t(im.width) * std::size_t(im.height));
        for (std::size_t i = 0; i < g.size(); ++i)
            g[i] = (im.pixels[3 * i] + im.pixels[3 * i + 1] + im.pixels[3 * i + 2]) / 3.0f;
        float scale = 1.0f;
        if (linear) {
            std::vector<float> s = g;
            const std::size_t k = std::min(s.size() - 1, s.size() * 99 / 100);
            std::nth_element(s.begin(), s.begin() + std::ptrdiff_t(k), s.end());
            scale = s[k] > 0 ? 1.0f / s[k] : 1.0f;
        }
        cv::Mat m(im.height, im.width, CV_8UC1);
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x) {
                float v = std::clamp(g[std::size_t(y) * std::size_t(im.width) + std::size_t(x)] * scale, 0.0f, 1.0f);
                if (linear) v = std::pow(v, 1.0f / 2.2f);
                m.at<unsigned char>(y, x) = static_cast<unsigned char>(std::lround(v * 255.0f));
            }
        return m;
    };
    const cv::Mat base = grey(exposures[pivot]);
    auto mtb = cv::createAlignMTB(maxBits, 4, true);
    std::vector<std::pair<int, int>> shifts(n, {0, 0});
    for (std::size_t i = 0; i < n; ++i) {
        if (i == pivot) continue;
        cv::Point s;
        try {
            s = mtb->calculateShift(base, grey(exposures[i]));
        } catch (const cv::Exception& ex) {
            throw Error(q(exposures[i].exposure.path) + ": alignment failed (OpenCV: " + std::string(ex.what()) + ")");
        }
        shifts[i] = {s.x, s.y};
        if (s.x == 0 && s.y == 0) continue;
        Image& im = exposures[i].image;
        Image out(im.width, im.height, im.channels);
        for (int y = 0; y < im.height; ++y) {
            const int sy = y - s.y;
            if (sy < 0 || sy >= im.height) continue;
            for (int x = 0; x < im.width; ++x) {
                const int sx = x - s.x;
                if (sx < 0 || sx >= im.width) continue;
                for (int c = 0; c < im.channels; ++c) out.at(x, y, c) = im.at(sx, sy, c);
            }
        }
        im = std::move(out);
    }
    return shifts;
}

}  // namespace relievo
