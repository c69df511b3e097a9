#include "core/relief/ReliefInputs.hpp"

#include "core/relief/DemoScene.hpp"
#include "core/Error.hpp"
#include "core/image/NormalMap.hpp"

#include <cmath>

namespace relievo {

bool sameAspect(int w1, int h1, int w2, int h2) {
    // Equal when scaling one image to the other's width gives a height within one pixel.
    const double scaled = double(h2) * double(w1) / double(w2);
    const double tolerance = std::max(1.0, double(w1) / double(w2));
    return std::fabs(scaled - h1) <= tolerance;
}

namespace {
std::string sizeText(const Image& i) { return std::to_string(i.width) + "x" + std::to_string(i.height); }

void checkAspect(const Image& depth, const Image& other, const std::string& otherPath, const std::string& what,
                 const std::string& depthName) {
    if (!sameAspect(depth.width, depth.height, other.width, other.height))
        throw Error("'" + otherPath + "': " + what + " is " + sizeText(other) + ", but the depth map '" + depthName +
                    "' is " + sizeText(depth) + ": their aspect ratios differ");
}
}  // namespace

ReliefInputs loadReliefInputs(const ReliefInputOptions& o, Progress* progress) {
    ReliefInputs in;
    step(progress, 0.0);
    std::string depthName = o.depthPath;
    if (o.demo) {
        DemoScene demo = makeDemoScene();
        DepthMap dm = depthFromImage(demo.depth, "demo", o.depth);
        in.depth = std::move(dm.depth);
        in.color = colorFromImage(demo.color, false, "demo").rgba;
        depthName = "demo";
    } else if (!o.depthPath.empty()) {
        DepthMap dm = loadDepthMap(o.depthPath, o.depth);
        in.depth = std::move(dm.depth);
        in.warnings = std::move(dm.warnings);
    }
    if (!o.reliefPath.empty()) {
        ReliefTexture rt = loadReliefTexture(o.reliefPath, o.depth.limits);
        if (in.depth.empty()) {
            in.depth = std::move(rt.depth);
            if (o.depth.invert)
                for (float& v : in.depth.pixels) v = 1.0f - v;
            depthName = o.reliefPath;
        } else {
            checkAspect(in.depth, rt.normals, o.reliefPath, "the relief texture", depthName);
        }
        in.normals = std::move(rt.normals);
    }
    if (in.depth.empty()) throw Error("no depth map given (use --depth, --relief or --demo)");
    step(progress, 0.4);
    if (!o.normalsPath.empty()) {
        if (!o.reliefPath.empty()) throw Error("give either a normal map or a relief texture, not both");
        in.normals = loadNormalMap(o.normalsPath, o.depth.limits);
        checkAspect(in.depth, in.normals, o.normalsPath, "the normal map", depthName);
    }
    if (in.normals.empty() && o.computeNormals) in.normals = computeNormals(in.depth, o.depthScale, o.tiling);
    step(progress, 0.7);
    if (!o.colorPath.empty()) {
        ColorMap cm = loadColorMap(o.colorPath, o.depth.limits);
        checkAspect(in.depth, cm.rgba, o.colorPath, "the colour map", depthName);
        in.color = std::move(cm.rgba);
    }
    step(progress, 1.0);
    return in;
}

}  // namespace relievo
