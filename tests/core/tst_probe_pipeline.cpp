// Issue 12's acceptance on a synthetic capture with known answers: a known lat-long environment
// photographed in a virtual mirrored ball from two positions 90° apart, each as a bracketed
// 8-bit series through a known camera response with noise; then merge → unwrap → align → blend
// must give the environment back, and its median-cut lights must be the original's.
#include "SyntheticEnvironment.hpp"
#include "core/image/Image.hpp"
#include "core/lighting/MedianCut.hpp"
#include "core/lighting/Probe.hpp"
#include "core/probe/Align.hpp"
#include "core/probe/Hdr.hpp"
#include "core/probe/Panorama.hpp"
#include "core/probe/ProbeBuild.hpp"
#include "core/image/ImageIO.hpp"

#include <QTemporaryDir>

#include <QtTest>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace relievo;

namespace {

constexpr double pi = 3.14159265358979323846;

Image environment(int w, int h) { return testing::blobEnvironment(w, h, 400, 5.0); }

// The known camera: an S-shaped response after γ 2.2, 8-bit, with noise of half a code.
double response(double exposure) {
    const double x = std::clamp(exposure, 0.0, 1.0);
    const double g = std::pow(x, 1.0 / 2.2);
    return std::clamp(g + 0.04 * std::sin(2 * pi * g), 0.0, 1.0);
}

std::vector<ExposureImage> bracket(const Image& radiance, std::uint32_t seed) {
    std::vector<ExposureImage> out;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (int j = 0; j < 7; ++j) {
        const double t = std::pow(2.0, j - 5);  // 1/32 s … 2 s
        ExposureImage e;
        e.image = Image(radiance.width, radiance.height, 3);
        for (std::size_t i = 0; i < radiance.pixels.size(); ++i) {
            const double code = std::round(std::clamp(255.0 * response(radiance.pixels[i] * t) + noise(rng), 0.0, 255.0));
            e.image.pixels[i] = float(code / 255.0);
        }
        e.exposure.seconds = t;
        e.exposure.path = "view " + std::to_string(seed) + " exposure " + std::to_string(j);
        e.bitsPerChannel = 8;
        out.push_back(std::move(e));
    }
    return out;
}

double angleOf(const glm::dmat3& m) {
    return std::acos(std::clamp((m[0][0] + m[1][1] + m[2][2] - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / pi;
}

// PSNR over the pixels where `keep` is true, peak = the environment's brightest value outside
// the lamp (1.0 here after scaling): 10·log10(peak² / MSE), RGB.
double psnr(const Image& a, const Image& ref, const std::vector<bool>& keep, double peak) {
    double se = 0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < keep.size(); ++p) {
        if (!keep[p]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = std::min<double>(a.pixels[p * 3 + c], peak) - std::min<double>(ref.pixels[p * 3 + c], peak);
            se += d * d;
        }
        n += 3;
    }
    return 10.0 * std::log10(peak * peak / (se / double(n)));
}

}  // namespace

class ProbePipeline : public QObject {
    Q_OBJECT

private slots:
    void twoViewsRebuildTheEnvironment() {
        const int W = 512, H = 256, ball = 512;
        const Image env = environment(W, H);
        const glm::dmat3 rb = glm::dmat3(glm::rotate(glm::dmat4(1.0), pi / 2, glm::dvec3(0, 0, 1)));  // view B: 90° about z

        // Capture: the two ball photos, each a bracket of 7 8-bit exposures.
        const std::vector<ExposureImage> seriesA = bracket(renderMirrorBall(env, ball), 1);
        const std::vector<ExposureImage> seriesB = bracket(renderMirrorBall(env, ball, rb), 2);

        // Merge with the response recovered from view A (the same camera took both).
        const ResponseCurve curve = recoverResponse(seriesA);
        const MergeResult hdrA = mergeExposures(seriesA, &curve), hdrB = mergeExposures(seriesB, &curve);
        QCOMPARE(hdrA.clippedPixels, std::size_t(0));

        // Unwrap.
        PanoramaOptions unwrap;
        unwrap.width = W, unwrap.height = H, unwrap.supersample = 2;
        const Image a = convertPanorama(hdrA.hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, unwrap);
        const Image b = convertPanorama(hdrB.hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, unwrap);

        // Align: automatically, and from two clicked pairs (the same features' pixels in A and B).
        const Rotation automatic = alignAutomatically(a, b);
        const double autoError = angleOf(automatic.r * glm::transpose(rb));
        std::vector<PointPair> pairs;
        for (const glm::dvec3& d : {glm::normalize(glm::dvec3(-0.2, 0.9, 0.3)), glm::normalize(glm::dvec3(-0.8, -0.1, -0.5))}) {
            const auto pa = panoramaCoordinate(PanoramaFormat::LatLong, d, W, H);
            const auto pb = panoramaCoordinate(PanoramaFormat::LatLong, glm::transpose(rb) * d, W, H);
            QVERIFY(pa && pb);
            pairs.push_back({*pa, *pb});
        }
        const Rotation manual = rotationFromPairs(pairs, W, H);
        const double manualError = angleOf(manual.r * glm::transpose(rb));
        qInfo("rotation: automatic %.3f° off (%d inliers, rms %.3f°), two pairs %.4f° off", autoError, automatic.inliers,
              automatic.rmsResidualDegrees, manualError);
        QVERIFY(autoError < 0.3);
        QVERIFY(manualError < 0.1);

        // Blend with the proposed mask (each view's rim and camera weighted down).
        const Image bAligned = rotateLatLong(b, automatic.r);
        const glm::dvec3 fa(-1, 0, 0), fb = automatic.r * fa;
        const Image mask = proposeBlendMask(W, H, fa, fb);
        const Image blended = blendProbes(a, bAligned, mask);

        // The recovered response fixes g(128) = 0: radiance up to one scale, the median ratio.
        std::vector<double> ratios;
        for (std::size_t i = 0; i < env.pixels.size(); ++i)
            if (env.pixels[i] > 0.05f && blended.pixels[i] > 0.0f) ratios.push_back(double(blended.pixels[i]) / env.pixels[i]);
        std::nth_element(ratios.begin(), ratios.begin() + std::ptrdiff_t(ratios.size() / 2), ratios.end());
        const double scale = ratios[ratios.size() / 2];
        auto scaled = [scale](Image img) {
            for (float& v : img.pixels) v = float(v / scale);
            return img;
        };
        const Image A = scaled(a), B = scaled(bAligned), R = scaled(blended);

        // Regions: a view is good away from its rim (within 30° of its forward direction) and its
        // camera (within 12° of the backward one) — the mask's own angles.
        std::vector<bool> goodA(std::size_t(W) * H), goodB(goodA.size()), all(goodA.size(), true);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const glm::dvec3 d = probeDirection(x + 0.5, y + 0.5, W, H);
                auto good = [&](const glm::dvec3& f) {
                    const double toF = std::acos(std::clamp(glm::dot(d, f), -1.0, 1.0)) * 180 / pi;
                    return toF > 30.0 && toF < 180.0 - 12.0;
                };
                goodA[std::size_t(y) * W + x] = good(fa);
                goodB[std::size_t(y) * W + x] = good(fb);
            }
        const double peak = 1.0;
        const double psnrA = psnr(A, env, goodA, peak), psnrB = psnr(B, env, goodB, peak), psnrAll = psnr(R, env, all, peak);
        qInfo("scale %.4f; PSNR view A (good region) %.2f dB, view B aligned (good region) %.2f dB, blended overall %.2f dB",
              scale, psnrA, psnrB, psnrAll);
        QVERIFY(psnrA >= 35.0);
        QVERIFY(psnrB >= 35.0);
        QVERIFY(psnrAll >= 30.0);

        // The lights: median cut of the rebuilt probe against the original's.
        const int count = 16;
        const MedianCutResult original = medianCut(env, count), rebuilt = medianCut(R, count);
        QCOMPARE(rebuilt.lights.lights.size(), original.lights.lights.size());
        double worstPixels = 0, worstPower = 0;
        for (std::size_t i = 0; i < original.lights.lights.size(); ++i) {
            const SampledLight& o = original.lights.lights[i];
            // The nearest rebuilt light (the cut's order may differ where regions tie).
            double best = 1e9;
            std::size_t j = 0;
            for (std::size_t k = 0; k < rebuilt.lights.lights.size(); ++k) {
                const double ang = std::acos(std::clamp(glm::dot(o.direction, rebuilt.lights.lights[k].direction), -1.0, 1.0));
                if (ang < best) best = ang, j = k;
            }
            worstPixels = std::max(worstPixels, best / (pi / H));  // in pixels of the map (π / H radians each)
            const double po = o.power.x + o.power.y + o.power.z;
            const glm::dvec3& pr = rebuilt.lights.lights[j].power;
            worstPower = std::max(worstPower, std::abs((pr.x + pr.y + pr.z) / po - 1.0));
        }
        qInfo("%d median-cut lights: directions within %.2f pixels, powers within %.2f%%", count, worstPixels, 100 * worstPower);
        QVERIFY(worstPixels <= 2.0);
        QVERIFY(worstPower <= 0.02);
    }

    // The same capture as files (8-bit PNGs, times given) through the project's description of
    // a build (ProbeBuildInputs, as the probe editor and `probe build` run it): the result is
    // the steps' own, and the description survives its JSON with paths relative to the project.
    void buildFromFilesIsTheSteps() {
        QTemporaryDir dir;
        const int W = 256, H = 128, ball = 256;
        const Image env = environment(W, H);
        const glm::dmat3 rb = glm::dmat3(glm::rotate(glm::dmat4(1.0), pi / 2, glm::dvec3(0, 0, 1)));
        ProbeBuildInputs build;
        build.width = W;
        std::array<std::vector<ExposureImage>, 2> series{bracket(renderMirrorBall(env, ball), 1),
                                                          bracket(renderMirrorBall(env, ball, rb), 2)};
        for (int v = 0; v < 2; ++v)
            for (std::size_t j = 0; j < series[v].size(); ++j) {
                const std::string path = dir.filePath(QString("view%1_%2.png").arg(v).arg(j)).toStdString();
                writeImage(path, series[v][j].image, {PixelFormat::UInt8, {}});
                build.views[v].exposures.push_back(path);
                build.views[v].times.push_back(series[v][j].exposure.seconds);
            }
        build.views[0].circle = BallCircle{ball / 2.0, ball / 2.0, ball / 2.0};
        build.output = dir.filePath("probe.exr").toStdString();
        const ProbeBuildResult built = buildProbe(build);
        QVERIFY(built.notes.size() >= 4);
        QVERIFY(std::abs(built.circles[1].radius - ball / 2.0) < 1.0);  // view 2's circle fitted

        // The steps by hand, from the same files (8-bit codes read back differ from the
        // in-memory ones by a float rounding, which moves the response's samples).
        for (int v = 0; v < 2; ++v)
            for (std::size_t j = 0; j < series[v].size(); ++j)
                series[v][j] = readExposure(build.views[v].exposures[j], build.views[v].times[j]);
        const ResponseCurve curve = recoverResponse(series[0]);
        PanoramaOptions unwrap;
        unwrap.width = W, unwrap.height = H;
        unwrap.circle = built.circles[0];
        const Image a = convertPanorama(mergeExposures(series[0], &curve).hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, unwrap);
        unwrap.circle = built.circles[1];
        const Image b = convertPanorama(mergeExposures(series[1], &curve).hdr, PanoramaFormat::Ball, PanoramaFormat::LatLong, unwrap);
        const Rotation r = alignAutomatically(a, b);
        const Image bt = rotateLatLong(b, r.r);
        const Image blended = blendProbes(a, bt, proposeBlendMask(W, H, {-1, 0, 0}, r.r * glm::dvec3(-1, 0, 0)));
        double worst = 0;
        for (std::size_t i = 0; i < blended.pixels.size(); ++i)
            worst = std::max(worst, double(std::abs(blended.pixels[i] - built.probe.pixels[i])));
        QVERIFY2(worst < 1e-5, qPrintable(QString::number(worst)));
        QVERIFY(angleOf(built.rotation.r * glm::transpose(rb)) < 0.3);

        // JSON with relative paths; a moved folder still finds the files.
        build.response = dir.filePath("camera.json").toStdString();
        build.automaticAlignment = false;
        build.pairs = {{{10.5, 20.25}, {30.0, 40.0}}, {{50, 60}, {70, 80}}};
        const std::string text = probeBuildToJson(build, dir.path().toStdString());
        QVERIFY(text.find("\"relative\":\"view0_0.png\"") != std::string::npos);
        const ProbeBuildInputs back = probeBuildFromJson(text, dir.path().toStdString(), "p.relievo");
        QVERIFY(back == build);
        auto refused = [&](const std::string& json, const char* part) {
            try {
                probeBuildFromJson(json, "/", "p.relievo");
            } catch (const Error& e) {
                return std::string(e.what()).find(part) != std::string::npos;
            }
            return false;
        };
        QVERIFY(refused(R"({"width": 15})", "'lighting.build.width'"));
        QVERIFY(refused(R"({"views": [{"exposures": [], "times": [1]}]})", "one time per exposure"));
        QVERIFY(refused(R"({"alignment": "magic"})", "auto or points"));
        QVERIFY(refused(R"({"views": [{"circle": [1, 2]}]})", "[cx, cy, radius]"));
        QVERIFY(refused(R"({"response": "sometimes"})", "'lighting.build.response'"));
        QVERIFY(refused("[1", "not valid JSON"));
    }
};

QTEST_GUILESS_MAIN(ProbePipeline)
#include "tst_probe_pipeline.moc"
