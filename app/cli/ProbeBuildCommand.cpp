// relievo-cli probe merge | convert | align | blend | build: building a light probe from photos of a
// mirrored ball (docs/ALGORITHMS.md §6), each step a thin client of core/probe.
#include "cli/Commands.hpp"
#include "cli/Common.hpp"
#include "cli/Parsing.hpp"

#include "core/Error.hpp"
#include "core/Limits.hpp"
#include "core/image/ImageIO.hpp"
#include "core/io/InputFile.hpp"
#include "core/io/OutputSet.hpp"
#include "core/probe/Align.hpp"
#include "core/probe/Hdr.hpp"
#include "core/probe/Panorama.hpp"
#include "core/probe/ProbeBuild.hpp"
#include "core/project/Project.hpp"

#include <CLI/CLI.hpp>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace relievo::cli {

namespace {

constexpr double degree = 3.14159265358979323846 / 180.0;

const std::vector<std::string> rgbNames = {"R", "G", "B"};

// Float EXR of an image's channels (RGB, or the mask's one channel).
void writeFloat(OutputSet& outputs, const std::string& path, const Image& img) {
    std::vector<std::string> names;
    if (img.channels == 3) names = rgbNames;
    else if (img.channels == 4) names = {"R", "G", "B", "A"};
    outputs.write(path, [&](const std::string& tmp) { writeImage(tmp, img, {PixelFormat::Float, names}); });
}

// R = R_z(yaw) · R_y(pitch) · R_x(roll), degrees, about the probe frame's axes (z up).
glm::dmat3 rotationFromAngles(const std::string& option, const std::string& text) {
    const auto a = parseNumberList(option, text, 3, 3, "YAW,PITCH,ROLL in degrees");
    glm::dmat4 m(1.0);
    m = glm::rotate(m, a[0] * degree, glm::dvec3(0, 0, 1));
    m = glm::rotate(m, a[1] * degree, glm::dvec3(0, 1, 0));
    m = glm::rotate(m, a[2] * degree, glm::dvec3(1, 0, 0));
    return glm::dmat3(m);
}

void printRotation(const Rotation& r) {
    // The rotation as an axis and an angle, and its matrix (B's frame → A's).
    const glm::dmat3& m = r.r;
    const double angle = std::acos(std::clamp((m[0][0] + m[1][1] + m[2][2] - 1.0) / 2.0, -1.0, 1.0)) / degree;
    std::printf("rotation B → A: %.3f° ; residual rms %.3f°, max %.3f° over %d pairs\n", angle, r.rmsResidualDegrees,
                r.maxResidualDegrees, r.inliers);
    for (int row = 0; row < 3; ++row) std::printf("  [% .6f % .6f % .6f]\n", m[0][row], m[1][row], m[2][row]);
}

// ---- merge ----
struct MergeArgs {
    std::vector<std::string> images;
    std::vector<double> times;
    std::string response = "auto";  // auto: recover for 8-bit inputs, linear otherwise
    std::string saveResponse;
    bool align = false;
    std::string output, clipMask;
};

int runMerge(const MergeArgs& a) {
    requireExtension("-o", a.output, {".exr"});
    if (!a.clipMask.empty()) requireExtension("--clip-mask", a.clipMask, {".png", ".exr"});
    if (!a.saveResponse.empty()) requireExtension("--save-response", a.saveResponse, {".json"});
    if (!a.times.empty() && a.times.size() != a.images.size())
        throw Error("--times: " + std::to_string(a.times.size()) + " times for " + std::to_string(a.images.size()) + " images");
    OutputSet outputs;
    outputs.add(a.output);
    if (!a.clipMask.empty()) outputs.add(a.clipMask);
    if (!a.saveResponse.empty()) outputs.add(a.saveResponse);
    std::vector<ExposureImage> series;
    for (std::size_t i = 0; i < a.images.size(); ++i)
        series.push_back(readExposure(a.images[i], a.times.empty() ? std::optional<double>() : a.times[i]));
    if (a.align) {
        const auto shifts = alignExposures(series);
        for (std::size_t i = 0; i < shifts.size(); ++i)
            if (shifts[i].first || shifts[i].second)
                std::printf("aligned %s by (%d, %d) pixels\n", a.images[i].c_str(), shifts[i].first, shifts[i].second);
    }
    const bool eightBit = !series.empty() && !series.front().linear && series.front().bitsPerChannel <= 8;
    std::optional<ResponseCurve> response;
    if (a.response == "recover" || (a.response == "auto" && eightBit)) {
        TerminalProgress bar("response");
        response = recoverResponse(series);
    } else if (a.response != "linear" && a.response != "auto") {
        response = loadResponse(a.response);
    }
    if (!a.saveResponse.empty()) {
        if (!response) throw Error("--save-response: no response curve was recovered or loaded (the inputs are linear)");
        outputs.write(a.saveResponse, [&](const std::string& tmp) { saveResponse(*response, tmp); });
    }
    TerminalProgress bar("merge");
    const MergeResult merged = mergeExposures(series, response ? &*response : nullptr, &bar);
    warn(merged.warnings);
    writeFloat(outputs, a.output, merged.hdr);
    if (!a.clipMask.empty()) {
        const bool png = fileExtension(a.clipMask) == ".png";
        outputs.write(a.clipMask, [&](const std::string& tmp) {
            writeImage(tmp, merged.clipMask, {png ? PixelFormat::UInt8 : PixelFormat::Float, {}});
        });
    }
    outputs.commit();
    std::printf("wrote %s (%d×%d, %zu exposures, %s response, %zu clipped pixels)\n", a.output.c_str(), merged.hdr.width,
                merged.hdr.height, series.size(), response ? "recovered" : "linear", merged.clippedPixels);
    return 0;
}

// ---- convert ----
struct ConvertArgs {
    std::string input, from, to, size, circle, rotate, output;
    int supersample = 2;
    bool fitCircle = false;
};

int runConvert(const ConvertArgs& a) {
    requireExtension("-o", a.output, {".exr", ".hdr", ".tif", ".tiff"});
    OutputSet outputs;
    outputs.add(a.output);
    const PanoramaFormat from = panoramaFormatFromName(a.from), to = panoramaFormatFromName(a.to);
    ImageInfo info;
    const Image in = readImage(a.input, &info);
    PanoramaOptions o;
    o.supersample = a.supersample;
    if (!a.size.empty()) parseSize("--size", a.size, limits::maxImageSide, o.width, o.height);
    if (!a.rotate.empty()) o.rotation = rotationFromAngles("--rotate", a.rotate);
    if (!a.circle.empty() || a.fitCircle) {
        if (from != PanoramaFormat::Ball) throw Error("--circle/--fit-circle: only for --from ball");
        if (a.fitCircle) {
            o.circle = fitBallCircle(in);
            std::printf("fitted circle: centre %.2f,%.2f radius %.2f pixels\n", o.circle->cx, o.circle->cy, o.circle->radius);
        } else {
            const auto c = parseNumberList("--circle", a.circle, 3, 3, "CX,CY,R in pixels");
            o.circle = BallCircle{c[0], c[1], c[2]};
        }
    }
    Image out;
    try {
        TerminalProgress bar("convert");
        out = convertPanorama(in, from, to, o, &bar);
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        throw Error(quotedPath(a.input) + ": " + e.what());
    }
    writeFloat(outputs, a.output, out);
    outputs.commit();
    std::printf("wrote %s (%s %d×%d from %s %d×%d)\n", a.output.c_str(), a.to.c_str(), out.width, out.height, a.from.c_str(),
                in.width, in.height);
    return 0;
}

// ---- align ----
struct AlignArgs {
    std::string a, b, points, output;
    bool automatic = false;
};

int runAlign(const AlignArgs& args) {
    requireExtension("-o", args.output, {".exr"});
    if (args.points.empty() == !args.automatic) throw Error("probe align: give --points or --auto (one of them)");
    OutputSet outputs;
    outputs.add(args.output);
    const Image a = readImage(args.a), b = readImage(args.b);
    if (a.width != b.width || a.height != b.height)
        throw Error(quotedPath(args.b) + " is " + std::to_string(b.width) + "×" + std::to_string(b.height) + " but " +
                    quotedPath(args.a) + " is " + std::to_string(a.width) + "×" + std::to_string(a.height));
    Rotation r;
    if (args.automatic) {
        TerminalProgress bar("features");
        r = alignAutomatically(a, b, {}, &bar);
    } else {
        std::vector<PointPair> pairs;
        std::size_t start = 0;
        while (start <= args.points.size()) {
            const std::size_t end = args.points.find(';', start);
            const std::string one = args.points.substr(start, end == std::string::npos ? std::string::npos : end - start);
            const auto v = parseNumberList("--points", one, 4, 4, "AX,AY,BX,BY pairs separated by ';'");
            pairs.push_back({{v[0], v[1]}, {v[2], v[3]}});
            if (end == std::string::npos) break;
            start = end + 1;
        }
        r = rotationFromPairs(pairs, a.width, a.height);
    }
    printRotation(r);
    writeFloat(outputs, args.output, rotateLatLong(b, r.r));
    outputs.commit();
    std::printf("wrote %s\n", args.output.c_str());
    return 0;
}

// ---- blend ----
struct BlendArgs {
    std::string a, b, mask, output, saveMask;
    double autoMask = 0.0;  // degrees between the two views (about z); 0: --mask given
};

int runBlend(const BlendArgs& args) {
    requireExtension("-o", args.output, {".exr"});
    if (args.mask.empty() == (args.autoMask == 0.0)) throw Error("probe blend: give --mask or --auto-mask (one of them)");
    if (!args.saveMask.empty()) requireExtension("--save-mask", args.saveMask, {".png", ".exr"});
    OutputSet outputs;
    outputs.add(args.output);
    if (!args.saveMask.empty()) outputs.add(args.saveMask);
    const Image a = readImage(args.a), b = readImage(args.b);
    Image mask;
    if (!args.mask.empty()) {
        mask = readImage(args.mask);
        if (mask.width != a.width || mask.height != a.height)
            throw Error(quotedPath(args.mask) + " is " + std::to_string(mask.width) + "×" + std::to_string(mask.height) +
                        " but " + quotedPath(args.a) + " is " + std::to_string(a.width) + "×" + std::to_string(a.height));
    } else {
        // Camera A looks along −x (the lat-long's centre column); B was taken `autoMask` degrees
        // about z from it and is already turned into A's frame.
        const glm::dvec3 fa(-1, 0, 0);
        const glm::dvec3 fb = glm::dmat3(glm::rotate(glm::dmat4(1.0), args.autoMask * degree, glm::dvec3(0, 0, 1))) * fa;
        mask = proposeBlendMask(a.width, a.height, fa, fb);
    }
    Image out;
    try {
        out = blendProbes(a, b, mask);
    } catch (const Error& e) {
        throw Error(quotedPath(args.b) + ": " + e.what());
    }
    writeFloat(outputs, args.output, out);
    if (!args.saveMask.empty()) {
        const bool png = fileExtension(args.saveMask) == ".png";
        outputs.write(args.saveMask, [&](const std::string& tmp) {
            writeImage(tmp, mask, {png ? PixelFormat::UInt8 : PixelFormat::Float, {}});
        });
    }
    outputs.commit();
    std::printf("wrote %s\n", args.output.c_str());
    return 0;
}

// ---- build: a project's probe build, the probe editor's pipeline ----
struct BuildArgs {
    std::string project, output;
};

int runBuild(const BuildArgs& a) {
    const Project project = loadProjectFile(a.project);
    const ProbeBuildInputs& build = project.probe.build;
    if (build.empty()) throw Error(quotedPath(a.project) + ": the project describes no probe build (lighting.build)");
    const std::string output = a.output.empty() ? build.output : a.output;
    if (output.empty()) throw Error(quotedPath(a.project) + ": its probe build names no output; give -o");
    requireExtension("-o", output, {".exr"});
    OutputSet outputs;
    outputs.add(output);
    TerminalProgress bar("probe");
    const ProbeBuildResult r = buildProbe(build, &bar);
    for (const std::string& n : r.notes) std::printf("%s\n", n.c_str());
    warn(r.warnings);
    writeFloat(outputs, output, r.probe);
    outputs.commit();
    std::printf("wrote %s (%d×%d)\n", output.c_str(), r.probe.width, r.probe.height);
    return 0;
}

}  // namespace

void addProbeBuildCommands(CLI::App& app, Commands& commands) {
    CLI::App* probe = app.get_subcommand("probe");

    auto bu = std::make_shared<BuildArgs>();
    auto* build = probe->add_subcommand("build", "Build the probe a project describes (the probe editor's steps, headless)");
    build->add_option("--project", bu->project, "The .relievo project")->required();
    build->add_option("-o,--output", bu->output, "Output .exr (default: the build's own output)");
    commands.push_back({build, [bu] { return runBuild(*bu); }, [bu] { return std::vector<std::string>{bu->project}; }});

    auto m = std::make_shared<MergeArgs>();
    auto* merge = probe->add_subcommand("merge", "Merge a bracketed exposure series into a linear HDR image");
    merge->add_option("images", m->images, "The exposures (8/16-bit, RAW, float TIFF/EXR)")->required()->expected(2, -1);
    merge->add_option("--times", m->times, "Exposure times in seconds, one per image (default: from EXIF)")->expected(1, -1);
    merge->add_option("--response", m->response,
                      "linear, recover (Debevec & Malik from the series; 8-bit inputs), a saved .json curve, or auto "
                      "(recover for 8-bit, linear otherwise)")
        ->capture_default_str();
    merge->add_option("--save-response", m->saveResponse, "Write the recovered response curve (.json) for reuse");
    merge->add_flag("--align", m->align, "Translation alignment (median threshold bitmaps) before merging");
    merge->add_option("-o,--output", m->output, "Output .exr (linear RGB)")->required();
    merge->add_option("--clip-mask", m->clipMask, "Also write the pixels saturated in every exposure (.png or .exr)");
    commands.push_back({merge, [m] { return runMerge(*m); }, [m] { return m->images; }});

    auto c = std::make_shared<ConvertArgs>();
    auto* convert = probe->add_subcommand("convert", "Convert between mirrored ball, angular map, lat-long and cube maps");
    convert->add_option("input", c->input, "Input image")->required();
    convert->add_option("--from", c->from, "ball, angular, latlong, cross or faces")->required();
    convert->add_option("--to", c->to, "ball, angular, latlong, cross or faces")->required();
    convert->add_option("--size", c->size, "Output WxH (default: from the input's resolution)");
    convert->add_option("--supersample", c->supersample, "N×N samples per output pixel")->check(CLI::Range(1, 64))->capture_default_str();
    auto* circle = convert->add_option("--circle", c->circle, "Ball input: the ball's circle CX,CY,R in pixels");
    convert->add_flag("--fit-circle", c->fitCircle, "Ball input: find the ball's circle from its edge")->excludes(circle);
    convert->add_option("--rotate", c->rotate, "YAW,PITCH,ROLL degrees: turn the environment (about z, y, x)");
    convert->add_option("-o,--output", c->output, "Output .exr")->required();
    commands.push_back({convert, [c] { return runConvert(*c); }, [c] { return std::vector<std::string>{c->input}; }});

    auto al = std::make_shared<AlignArgs>();
    auto* align = probe->add_subcommand("align", "Turn lat-long B onto lat-long A (the second view of the ball)");
    align->add_option("a", al->a, "Lat-long A (the reference view)")->required();
    align->add_option("b", al->b, "Lat-long B (the view to turn)")->required();
    auto* points = align->add_option("--points", al->points,
                                     "Two or more pairs \"ax,ay,bx,by;ax,ay,bx,by\": the same feature's pixel in A and in B");
    align->add_flag("--auto", al->automatic, "Match features automatically (SIFT, RANSAC)")->excludes(points);
    align->add_option("-o,--output", al->output, "B turned into A's frame (.exr)")->required();
    commands.push_back({align, [al] { return runAlign(*al); }, [al] { return std::vector<std::string>{al->a, al->b}; }});

    auto bl = std::make_shared<BlendArgs>();
    auto* blend = probe->add_subcommand("blend", "Blend two aligned views: A·C + B·(1 − C)");
    blend->add_option("a", bl->a, "Lat-long A")->required();
    blend->add_option("b", bl->b, "Lat-long B, aligned to A")->required();
    auto* mask = blend->add_option("--mask", bl->mask, "The mask C (an image; its first channel or luminance)");
    blend->add_option("--auto-mask", bl->autoMask,
                      "Propose the mask from the views' bad regions; the angle in degrees between the two camera positions")
        ->excludes(mask);
    blend->add_option("--save-mask", bl->saveMask, "Also write the mask used (.png or .exr)");
    blend->add_option("-o,--output", bl->output, "Output .exr")->required();
    commands.push_back({blend, [bl] { return runBlend(*bl); }, [bl] { return std::vector<std::string>{bl->a, bl->b, bl->mask}; }});
}

}  // namespace relievo::cli
