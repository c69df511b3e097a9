#pragma once
// Merging a bracketed exposure series into one linear HDR image (docs/ALGORITHMS.md §6.1).
//
//   linear response (RAW, float, or integer code values taken as linear):
//       E = Σⱼ w(Zⱼ) · Zⱼ / Δtⱼ  /  Σⱼ w(Zⱼ)
//   with a response curve g = ln f⁻¹ (8-bit inputs, Debevec & Malik 1997):
//       ln E = Σⱼ w(Zⱼ) · (g(Zⱼ) − ln Δtⱼ)  /  Σⱼ w(Zⱼ)
//
// per pixel and per channel, with the hat weight w(z) = max(0, min(z, 1 − z)) of the value
// z in [0, 1] (8-bit: z = Z/255, so w(0) = w(255) = 0 and w(127) = w(128) = 127/255; 16-bit:
// z = Z/65535; float and RAW inputs are linear with white at 1: z ≥ 1 is saturated, z ≤ 0 black).
//
// Where Σw = 0 (no exposure saw the channel between black and saturation):
//   - saturated in at least one exposure (the sun): the value of the shortest exposure that is
//     saturated there (Z/Δt, or exp(g(Z) − ln Δt)): a lower bound of the true radiance. The
//     pixel is flagged in the clip mask and counted in clippedPixels.
//   - black in every exposure: the longest exposure's value (0 with a linear response,
//     exp(g(0) − ln Δt_max) with a curve): an upper bound, not flagged (nothing was lost that a
//     longer exposure would not also miss, and it is not light a renderer would miss).
//
// Why the merge is ours and not cv::MergeDebevec: OpenCV's merge uses a triangle weight that is
// not zero at 0 and 255 (it adds one), so saturated values still vote; it has no rule for a
// pixel saturated in every exposure (it returns whatever the weighted sum of clipped values
// gives, not the shortest exposure's value), gives no clip mask, works on 8-bit images only
// (no linear float or 16-bit merge), and offers neither progress nor cancellation. OpenCV is
// still used for what it does well: the response recovery (cv::CalibrateDebevec) and the
// median-threshold-bitmap shift search (cv::AlignMTB).
#include "core/Progress.hpp"
#include "core/image/Image.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace relievo {

struct Exposure {
    std::string path;
    double seconds = 0;   // Δt
    double fNumber = 0;   // 0 when unknown
    double iso = 0;       // 0 when unknown
    bool fromExif = false;  // seconds came from the file's EXIF, not from the caller
    std::string camera;   // EXIF Make and Model, when present
};

struct ExposureImage {
    Image image;  // RGB: integer files as code values Z in [0, 1], float and RAW files linear
    Exposure exposure;
    int bitsPerChannel = 8;
    bool isFloat = false;
    bool linear = false;  // float or RAW (read as linear): no response curve applies
};

// Reads one exposure through core/image/ImageIO (limits, clear errors). Grey is expanded to RGB,
// grey+alpha and RGBA drop the alpha; other channel counts are refused. The exposure time is
// `seconds` when given, otherwise EXIF "ExposureTime" (with "FNumber", "Exif:ISOSpeedRatings").
// RAW files (OpenImageIO's raw plugin, LibRaw) are read with "raw:ColorSpace" = "linear",
// "raw:auto_bright" = 0, "raw:use_camera_wb" = 1 and "raw:HighlightMode" = 0 (clip): linear
// 16-bit values, marked linear. Throws Error naming the file (no time in EXIF, time ≤ 0 ...).
ExposureImage readExposure(const std::string& path, std::optional<double> seconds = {});

// g(Z) = ln f⁻¹(Z) per channel (R, G, B), 256 values each, non-decreasing.
struct ResponseCurve {
    std::array<std::vector<float>, 3> g;
    std::string camera;
};

// Debevec & Malik through cv::createCalibrateDebevec(samples, smoothness, random = false) on
// 8-bit inputs only (Error otherwise). The curve is fixed by OpenCV's g(128) = 0, so a merge with
// it gives radiance up to one global scale. Codes the solve leaves decreasing (rarely sampled
// ends) are raised to a running maximum so the curve is monotonic.
ResponseCurve recoverResponse(const std::vector<ExposureImage>& exposures, double smoothness = 10.0,
                              int samples = 100);

// A small JSON file {"format": "relievo-response", "version": 1, "camera", "g": {"r","g","b"}},
// written atomically. loadResponse throws Error naming the file when it is damaged, has the wrong
// sizes, or a non-finite or decreasing curve.
void saveResponse(const ResponseCurve& response, const std::string& path);
ResponseCurve loadResponse(const std::string& path);

struct MergeResult {
    Image hdr;       // RGB linear float
    Image clipMask;  // 1 channel, 1 = some channel clipped (saturated where Σw = 0)
    std::size_t clippedPixels = 0;
    std::vector<std::string> warnings;
};

// The merge above; `response` null: linear response. Checks (Error naming the files): at least
// two exposures, equal sizes, 3 channels, one kind of input (8-bit, 16-bit or linear float/RAW,
// not mixed), positive finite and distinct times, 8-bit inputs when a response is given.
// Parallel over rows; reports progress and throws Cancelled.
MergeResult mergeExposures(const std::vector<ExposureImage>& exposures, const ResponseCurve* response = nullptr,
                           Progress* progress = nullptr);

// Translation alignment with median threshold bitmaps (Ward 2003, cv::AlignMTB::calculateShift
// with maxBits levels): every image is shifted onto the middle exposure (by time), uncovered
// borders set to 0 (weight 0 in the merge). Returns each image's applied shift (dx, dy), in the
// input order: image(x, y) ← old image(x − dx, y − dy).
std::vector<std::pair<int, int>> alignExposures(std::vector<ExposureImage>& exposures, int maxBits = 6);

}  // namespace relievo
