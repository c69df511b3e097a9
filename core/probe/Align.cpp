#include "core/probe/Align.hpp"

#include "core/Error.hpp"
#include "core/Progress.hpp"
#include "core/lighting/Probe.hpp"
#include "core/probe/Panorama.hpp"

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace relievo {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string sizeText(int w, int h) { return std::to_string(w) + "×" + std::to_string(h); }
std::string sizeText(const Image& i) { return sizeText(i.width, i.height); }

double angleDegrees(const glm::dvec3& u, const glm::dvec3& v) {
    // atan2 of |u × v| and u·v: accurate for small angles too.
    return std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v)) / kDeg;
}

// Kabsch: the rotation r minimising Σ |a_i − r b_i|². H = Σ b_i a_iᵀ = U S Vᵀ, r = V D Uᵀ with
// D = diag(1, 1, det(V Uᵀ)) (the reflection fix).
glm::dmat3 kabsch(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    cv::Matx33d h = cv::Matx33d::zeros();
    for (std::size_t i = 0; i < a.size(); ++i)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) h(r, c) += b[i][r] * a[i][c];
    cv::Matx33d u, vt;
    cv::Matx31d s;
    cv::SVD::compute(h, s, u, vt);
    const cv::Matx33d v = vt.t();
    const double d = cv::determinant(v * u.t()) < 0.0 ? -1.0 : 1.0;
    const cv::Matx33d rot = v * cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, d) * u.t();
    glm::dmat3 out(1.0);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out[c][r] = rot(r, c);  // glm is column-major
    return out;
}

// Largest angle (degrees, folded to [0, 90]) between the lines of any two directions.
double spreadDegrees(const std::vector<glm::dvec3>& d) {
    double best = 0.0;
    for (std::size_t i = 0; i < d.size(); ++i)
        for (std::size_t j = i + 1; j < d.size(); ++j) {
            const double ang = angleDegrees(d[i], d[j]);
            best = std::max(best, std::min(ang, 180.0 - ang));
            if (best > 10.0) return best;
        }
    return best;
}

void residuals(Rotation& rot, const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    double sum = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double e = angleDegrees(rot.r * b[i], a[i]);
        sum += e * e;
        worst = std::max(worst, e);
    }
    rot.rmsResidualDegrees = a.empty() ? 0.0 : std::sqrt(sum / double(a.size()));
    rot.maxResidualDegrees = worst;
    rot.inliers = int(a.size());
}

Rotation solve(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
    Rotation rot;
    rot.r = kabsch(a, b);
    residuals(rot, a, b);
    return rot;
}

// The mask value C of pixel i: channel 0 (1–2 channels) or the Rec. 709 luminance (3–4).
float maskValue(const Image& m, std::size_t pixel) {
    const float* p = m.pixels.data() + pixel * std::size_t(m.channels);
    if (m.channels >= 3) return 0.2125f * p[0] + 0.7154f * p[1] + 0.0721f * p[2];
    return p[0];
}

void checkMask(const Image& mask, const Image& map, const char* what) {
    if (mask.width != map.width || mask.height != map.height)
        throw Error(std::string(what) + " is " + sizeText(mask) + " but the map is " + sizeText(map));
    if (mask.channels < 1 || mask.channels > 4)
        throw Error(std::string(what) + " has " + std::to_string(mask.channels) + " channels; expected 1 to 4");
}

// 8-bit version for feature detection: log luminance stretched between its 1st and 99th
// percentiles, wrapped horizontally by `pad` columns on each side.
cv::Mat toneMap(const Image& img, int pad) {
    const std::size_t n = std::size_t(img.width) * std::size_t(img.height);
    std::vector<float> logY(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float* p = img.pixels.data() + i * std::size_t(img.channels);
        const double y = img.channels >= 3 ? 0.2125 * p[0] + 0.7154 * p[1] + 0.0721 * p[2] : p[0];
        logY[i] = float(std::log(std::max(std::isfinite(y) ? y : 0.0, 0.0) + 1e-6));
    }
    std::vector<float> sorted = logY;
    const auto at = [&](double q) {
        auto it = sorted.begin() + std::ptrdiff_t(q * double(n - 1));
        std::nth_element(sorted.begin(), it, sorted.end());
        return double(*it);
    };
    const double lo = at(0.01), hi = at(0.99);
    const double scale = hi - lo > 1e-6 ? 255.0 / (hi - lo) : 0.0;
    cv::Mat out(img.height, img.width + 2 * pad, CV_8UC1);
    for (int y = 0; y < img.height; ++y)
        for (int x = -pad; x < img.width + pad; ++x) {
            const int sx = (x % img.width + img.width) % img.width;
            const double v = (logY[std::size_t(y) * std::size_t(img.width) + std::size_t(sx)] - lo) * scale;
            out.at<std::uint8_t>(y, x + pad) = cv::saturate_cast<std::uint8_t>(v);
        }
    return out;
}

struct Features {
    std::vector<glm::dvec3> directions;
    cv::Mat descriptors;
};

Features detect(const Image& img, const Image& mask, const AutoAlignOptions& o) {
    const int pad = std::max(8, img.width / 8);
    const cv::Mat gray = toneMap(img, pad);
    cv::Ptr<cv::SIFT> sift = cv::SIFT::create(o.maxFeatures);
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    sift->detectAndCompute(gray, cv::noArray(), kps, desc);
    Features f;
    std::vector<int> keep;
    for (std::size_t i = 0; i < kps.size(); ++i) {
        // OpenCV puts pixel centres at integers: continuous coordinates are pt + 0.5.
        const double x = kps[i].pt.x + 0.5 - pad, y = kps[i].pt.y + 0.5;
        if (x < 0.0 || x >= img.width) continue;  // the wrapped copies: detected on the other side
        if (!mask.empty()) {
            const int px = std::clamp(int(x), 0, img.width - 1), py = std::clamp(int(y), 0, img.height - 1);
            if (maskValue(mask, std::size_t(py) * std::size_t(img.width) + std::size_t(px)) < 0.5f) continue;
        }
        f.directions.push_back(probeDirection(x, y, img.width, img.height));
        keep.push_back(int(i));
    }
    f.descriptors.create(int(keep.size()), desc.cols, desc.type());
    for (std::size_t i = 0; i < keep.size(); ++i) desc.row(keep[i]).copyTo(f.descriptors.row(int(i)));
    return f;
}

double smoothstep01(double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

}  // namespace

Rotation rotationFromPairs(const std::vector<PointPair>& pairs, int width, int height) {
    if (width <= 0 || height <= 0) throw Error("map size " + sizeText(width, height) + " is not positive");
    if (pairs.size() < 2)
        throw Error("a rotation needs at least 2 point pairs; got " + std::to_string(pairs.size()));
    std::vector<glm::dvec3> a, b;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        for (const auto& [p, name] : {std::pair{pairs[i].a, "A"}, std::pair{pairs[i].b, "B"}}) {
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || p.x < 0.0 || p.x > width || p.y < 0.0 || p.y > height)
                throw Error("point pair " + std::to_string(i + 1) + ": the point in " + name + " (" + std::to_string(p.x) +
                            ", " + std::to_string(p.y) + ") lies outside the " + sizeText(width, height) + " map");
        }
        a.push_back(probeDirection(pairs[i].a.x, pairs[i].a.y, width, height));
        b.push_back(probeDirection(pairs[i].b.x, pairs[i].b.y, width, height));
    }
    constexpr double kMinSpread = 0.5;
    if (spreadDegrees(a) < kMinSpread || spreadDegrees(b) < kMinSpread)
        throw Error("the point pairs are degenerate: their points in " + std::string(spreadDegrees(a) < kMinSpread ? "A" : "B") +
                    " are coincident or opposite (all directions within " + std::to_string(kMinSpread) +
                    "° of one line); click two features well apart");
    return solve(a, b);
}

Image rotateLatLong(const Image& b, const glm::dmat3& r, int supersample) {
    if (b.empty() || b.width <= 0 || b.height <= 0 || b.channels <= 0) throw Error("rotateLatLong: the map is empty");
    if (supersample < 1 || supersample > 8)
        throw Error("rotateLatLong: supersampling " + std::to_string(supersample) + " is outside 1 to 8");
    const glm::dmat3 err = glm::transpose(r) * r - glm::dmat3(1.0);
    double worst = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(err[c][k]));
    if (!(worst < 1e-6) || !(glm::determinant(r) > 0.0)) throw Error("rotateLatLong: the matrix is not a rotation");
    // The panorama converter's lat-long → lat-long resampling: out(ω) = B(rᵀ ω), bilinear,
    // wrapping in φ, clamped at the poles, N×N samples (core/probe/Panorama.hpp).
    PanoramaOptions options;
    options.width = b.width;
    options.height = b.height;
    options.supersample = supersample;
    options.rotation = r;
    return convertPanorama(b, PanoramaFormat::LatLong, PanoramaFormat::LatLong, options);
}

Rotation alignAutomatically(const Image& a, const Image& b, const AutoAlignOptions& o, Progress* progress) {
    if (a.empty() || b.empty()) throw Error("automatic alignment: a map is empty");
    if (a.width != b.width || a.height != b.height)
        throw Error("automatic alignment: map A is " + sizeText(a) + " but map B is " + sizeText(b));
    if (!(o.inlierDegrees > 0.0 && o.inlierDegrees < 30.0)) throw Error("automatic alignment: the inlier threshold must lie in (0°, 30°)");
    if (o.maxIterations < 1 || o.minInliers < 2 || !(o.ratio > 0.0 && o.ratio <= 1.0) || o.maxFeatures < 0)
        throw Error("automatic alignment: bad options (iterations ≥ 1, minimum inliers ≥ 2, ratio in (0, 1])");
    if (!o.maskA.empty()) checkMask(o.maskA, a, "mask A");
    if (!o.maskB.empty()) checkMask(o.maskB, b, "mask B");
    step(progress, 0.0);
    const Features fa = detect(a, o.maskA, o);
    step(progress, 0.35);
    const Features fb = detect(b, o.maskB, o);
    step(progress, 0.7);

    std::vector<glm::dvec3> ma, mb;  // matched directions
    if (fa.descriptors.rows >= 2 && fb.descriptors.rows >= 2) {
        cv::BFMatcher matcher(cv::NORM_L2);
        std::vector<std::vector<cv::DMatch>> knn;
        matcher.knnMatch(fa.descriptors, fb.descriptors, knn, 2);
        for (const auto& m : knn)
            if (m.size() == 2 && m[0].distance < o.ratio * m[1].distance) {
                ma.push_back(fa.directions[std::size_t(m[0].queryIdx)]);
                mb.push_back(fb.directions[std::size_t(m[0].trainIdx)]);
            }
    }
    step(progress, 0.8);
    const std::size_t n = ma.size();
    const auto tooFew = [](std::size_t count) {
        return Error("too few matching features (" + std::to_string(count) + "); click two point pairs instead");
    };
    if (n < std::size_t(o.minInliers)) throw tooFew(n);

    // RANSAC: minimal samples of two matches, inliers within inlierDegrees.
    const double cosThr = std::cos(o.inlierDegrees * kDeg);
    const auto countInliers = [&](const glm::dmat3& r) {
        int count = 0;
        for (std::size_t i = 0; i < n; ++i) count += glm::dot(r * mb[i], ma[i]) > cosThr;
        return count;
    };
    std::mt19937 rng(o.seed);
    glm::dmat3 best(1.0);
    int bestCount = 0, needed = o.maxIterations;
    std::vector<glm::dvec3> sa(2), sb(2);
    for (int it = 0; it < std::min(needed, o.maxIterations); ++it) {
        if ((it & 255) == 0 && progress && progress->cancelled()) throw Cancelled();
        const std::size_t i = rng() % n, j = rng() % n;
        if (i == j) continue;
        // Both pairs must be well apart, and a rotation keeps the angle between them.
        const double angA = angleDegrees(ma[i], ma[j]), angB = angleDegrees(mb[i], mb[j]);
        if (angA < 5.0 || angA > 175.0 || std::abs(angA - angB) > 2.0 * o.inlierDegrees) continue;
        sa[0] = ma[i], sa[1] = ma[j], sb[0] = mb[i], sb[1] = mb[j];
        const glm::dmat3 r = kabsch(sa, sb);
        const int count = countInliers(r);
        if (count > bestCount) {
            bestCount = count, best = r;
            // Adaptive stop: enough samples to draw an all-inlier pair with 99.9 % confidence.
            const double w = double(count) / double(n);
            const double k = std::log(1.0 - 0.999) / std::log(std::max(1e-12, 1.0 - w * w));
            needed = int(std::min(double(o.maxIterations), std::max(100.0, std::ceil(k))));
        }
    }
    step(progress, 0.9);
    if (bestCount < o.minInliers) throw tooFew(std::size_t(bestCount));

    // Least squares on all inliers, three rounds, re-collecting the inliers with each refined rotation.
    Rotation rot;
    rot.r = best;
    for (int round = 0; round < 3; ++round) {
        std::vector<glm::dvec3> ia, ib;
        for (std::size_t i = 0; i < n; ++i)
            if (glm::dot(rot.r * mb[i], ma[i]) > cosThr) ia.push_back(ma[i]), ib.push_back(mb[i]);
        if (int(ia.size()) < o.minInliers) throw tooFew(ia.size());
        rot = solve(ia, ib);
    }
    step(progress, 1.0);
    return rot;
}

Image blendProbes(const Image& a, const Image& bAligned, const Image& mask) {
    if (a.width != bAligned.width || a.height != bAligned.height || a.channels != bAligned.channels)
        throw Error("blending: map A is " + sizeText(a) + " with " + std::to_string(a.channels) + " channels but map B is " +
                    sizeText(bAligned) + " with " + std::to_string(bAligned.channels) + " channels");
    if (a.empty()) throw Error("blending: the maps are empty");
    if (mask.width != a.width || mask.height != a.height)
        throw Error("blending: the mask is " + sizeText(mask) + " but the maps are " + sizeText(a));
    if (mask.channels < 1 || mask.channels > 4)
        throw Error("blending: the mask has " + std::to_string(mask.channels) + " channels; expected 1 to 4");
    Image out(a.width, a.height, a.channels);
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height), ch = std::size_t(a.channels);
    for (std::size_t i = 0; i < n; ++i) {
        const float m = maskValue(mask, i);
        if (!std::isfinite(m)) throw Error("blending: the mask has a non-finite value at pixel (" +
                                           std::to_string(i % std::size_t(a.width)) + ", " +
                                           std::to_string(i / std::size_t(a.width)) + ")");
        const float c = std::clamp(m, 0.0f, 1.0f);
        for (std::size_t k = 0; k < ch; ++k)
            out.pixels[i * ch + k] = a.pixels[i * ch + k] * c + bAligned.pixels[i * ch + k] * (1.0f - c);
    }
    return out;
}

Image proposeBlendMask(int width, int height, const glm::dvec3& forwardA, const glm::dvec3& forwardB, double rimDegrees,
                       double cameraDegrees, double featherDegrees) {
    if (width <= 0 || height <= 0) throw Error("blend mask: size " + sizeText(width, height) + " is not positive");
    for (const glm::dvec3& f : {forwardA, forwardB})
        if (!std::isfinite(f.x) || !std::isfinite(f.y) || !std::isfinite(f.z) || glm::length(f) < 1e-9)
            throw Error("blend mask: a camera direction is zero or not finite");
    if (!(rimDegrees >= 0.0 && rimDegrees < 90.0) || !(cameraDegrees >= 0.0 && cameraDegrees < 90.0) ||
        !(featherDegrees > 0.0 && featherDegrees <= 90.0))
        throw Error("blend mask: rim and camera angles must lie in [0°, 90°), the feather in (0°, 90°]");
    const glm::dvec3 fa = glm::normalize(forwardA), fb = glm::normalize(forwardB);
    const auto weight = [&](const glm::dvec3& w, const glm::dvec3& f) {
        const double toRim = angleDegrees(w, f), toCamera = 180.0 - toRim;
        return smoothstep01((toRim - rimDegrees) / featherDegrees) * smoothstep01((toCamera - cameraDegrees) / featherDegrees);
    };
    Image out(width, height, 1);
    tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
        for (int y = rows.begin(); y != rows.end(); ++y)
            for (int x = 0; x < width; ++x) {
                const glm::dvec3 w = probeDirection(x + 0.5, y + 0.5, width, height);
                const double wa = weight(w, fa), wb = weight(w, fb);
                out.at(x, y) = wa + wb > 0.0 ? float(wa / (wa + wb)) : 0.5f;
            }
    });
    return out;
}

}  // namespace relievo
