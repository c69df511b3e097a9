#pragma once
// Panoramic formats and transforms, any to any (docs/ALGORITHMS.md §6.2).
//
// Every format maps a continuous pixel coordinate (x, y) — measured from the top-left corner,
// image y down, pixel centres at +0.5 — to a unit direction in the PROBE FRAME, the lat-long's
// frame of ALGORITHMS.md §1.5: z up, the lat-long's centre column looks along −x, not mirrored
// (seen from inside, what lies right in the image lies to the viewer's right).
//
// Ball (mirrored ball): an orthographic photo of a mirror sphere cropped to the ball's circle
//   (cx, cy, r in pixels). Disc coordinates u = (x − cx)/r, v = (cy − y)/r; camera frame: the
//   camera looks along −z_c, normal n = (u, v, √(1 − u² − v²)), reflected D = d − 2(d·n)n with
//   d = (0, 0, −1). Camera → probe: x_c → +y_p, y_c → +z_p, z_c → +x_p, so the camera looks
//   along −x_p: the ball's centre shows the camera (+x_p), the rim shows −x_p (poorly sampled),
//   and what is behind the ball lands unmirrored, z up, at the lat-long's centre column. Without
//   a circle, the inscribed circle of the image (cx = w/2, cy = h/2, r = min(w, h)/2).
// Angular (Debevec's light-probe format): square image, unit disc as for the ball (inscribed
//   circle); ρ = |(u, v)|, the direction makes the angle π·ρ with the forward direction −x_p,
//   azimuth u → +y_p, v → +z_p: D = (−cos πρ, sin πρ · u/ρ, sin πρ · v/ρ). Centre = −x_p, rim = +x_p.
// LatLong: §1.5 exactly (probeDirection, inverse θ = acos ω_z, φ = atan2(ω_y, −ω_x)); W = 2H.
// Cube faces, each N×N: pixel (x, y) of a face → a = 2x/N − 1, b = 2y/N − 1,
//   D = normalize(c + a·r + b·d) with the face's centre c, image-right r and image-down d:
//     +X: c = +x, r = −y, d = −z      −X: c = −x, r = +y, d = −z
//     +Y: c = +y, r = +x, d = −z      −Y: c = −y, r = −x, d = −z
//     +Z: c = +z, r = +y, d = −x      −Z: c = −z, r = +y, d = +x
//   (side faces upright with z up, all faces unmirrored seen from inside; the −X face is the view
//   of the lat-long's centre column; +Z and −Z are what a viewer facing −x sees tilting the head up
//   or down). This is our own convention, not OpenGL's (whose frame is y up).
// Faces: one 6N × N image holding +X, −X, +Y, −Y, +Z, −Z side by side, in that order.
// Cross: a vertical cross 3N wide × 4N tall for a viewer facing −x_p, cells (column, row):
//   (1,0) +Z up; (0,1) −Y left, (1,1) −X front, (2,1) +Y right; (1,2) −Z down; (1,3) +X back,
//   stored turned by 180° (r = +y, d = +z) so that its top edge meets the down face. The six
//   unused cells are black (and count as invalid).
#include "core/Progress.hpp"
#include "core/image/Image.hpp"

#include <glm/mat3x3.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <optional>
#include <string>

namespace relievo {

enum class PanoramaFormat { Ball, Angular, LatLong, Cross, Faces };

// "ball", "angular", "latlong", "cross", "faces".
std::string panoramaFormatName(PanoramaFormat f);
// The inverse; throws Error naming the text and the accepted names.
PanoramaFormat panoramaFormatFromName(const std::string& name);

struct BallCircle {
    double cx = 0.0, cy = 0.0, radius = 0.0;  // pixels, continuous coordinates (y down)
};

struct PanoramaOptions {
    // Output size. 0 and 0: a default of the same angular resolution as the input, from an
    // equivalent lat-long height H_e (lat-long input: its height; ball: its radius in pixels;
    // angular: half its size; cube: 2N): lat-long 2H_e × H_e, ball and angular 2H_e × 2H_e,
    // cube faces N = max(1, H_e/2). One of the two 0: derived from the other by the format's
    // aspect. Both given: they must have the format's aspect (2:1, 1:1, 3:4, 6:1).
    int width = 0, height = 0;
    int supersample = 2;  // N×N regular (stratified, centred) samples per output pixel, >= 1
    // The output shows the input turned by R: out(ω) = in(Rᵀ·ω), a feature seen along ω₀ in the
    // input is seen along R·ω₀ in the output.
    glm::dmat3 rotation{1.0};
    // Ball input: the ball's circle on the photo; default the inscribed circle of the image.
    std::optional<BallCircle> circle;
};

// For every output pixel, N×N samples: the sample's direction → input coordinate → bilinear
// lookup; the pixel is the mean of the samples that found a valid input value, black when none
// did. Lat-long lookups wrap in φ and clamp at the poles; ball and angular lookups ignore the
// samples outside the disc and the bilinear taps whose pixel centres lie outside it; cube lookups
// clamp within the face (no blending across face edges). Disc outputs are black outside the disc
// (the rim pixels are not darkened by coverage); cross outputs are black in the unused cells.
// Keeps the input's channel count. Parallel over rows; reports progress, throws Cancelled.
// Errors (relievo::Error): empty input, a lat-long not 2:1, a cross not 3:4, faces not 6:1, an
// angular map (or a ball without a circle) not square, a circle not inside the image, bad output
// sizes, supersample < 1.
Image convertPanorama(const Image& in, PanoramaFormat from, PanoramaFormat to, const PanoramaOptions& options = {},
                      Progress* progress = nullptr);

// The probe-frame direction at continuous pixel coordinates (x, y) of a w × h image of the given
// format (ball: the inscribed circle). `valid` (may be null) is false outside the disc, in an
// unused cross cell or outside the image; the direction returned then is (0, 0, 0).
glm::dvec3 panoramaDirection(PanoramaFormat f, double x, double y, int w, int h, bool* valid = nullptr);
// The continuous pixel coordinates where `dir` (need not be unit) is seen; nothing for a zero
// direction and for the ball's single unsampled direction −x_p (the whole rim).
std::optional<glm::dvec2> panoramaCoordinate(PanoramaFormat f, const glm::dvec3& dir, int w, int h);
// The same for a ball cropped to `circle` inside a larger photo.
glm::dvec3 ballDirection(const BallCircle& circle, double x, double y, bool* valid = nullptr);
std::optional<glm::dvec2> ballCoordinate(const BallCircle& circle, const glm::dvec3& dir);

// Automatic circle fit to the ball's edge on a photo (any channel count; luminance of the first
// three, or the single channel): tone-mapped luminance, Sobel gradients, edge points by
// non-maximum suppression with sub-pixel (parabolic) positions, a RANSAC circle whose inliers lie
// within 1.5 px and have radial gradients, then a least-squares (geometric, Gauss–Newton) refit
// on the inliers. Accuracy on synthetic antialiased balls (r = 60 to 100 px) over a noisy
// background, smooth or HDR-sky reflections: centre within 0.13 px, radius within 0.15 px (it
// tends to come out ~0.1 px large); tst_panorama asserts < 1 px. Throws Error when no circle is found.
BallCircle fitBallCircle(const Image& photo);

// A synthetic mirrored-ball photo, size × size, the ball filling the image (inscribed circle),
// black outside, the rim antialiased by coverage, of the lat-long environment `latlong` seen by a
// camera whose frame is the standard one above turned by R: the probe direction of a pixel is
// R·D_standard (a second view 90° away about the vertical: R = rotation of 90° about z_p).
// supersample × supersample samples per pixel. The test generator for the probe pipeline.
Image renderMirrorBall(const Image& latlong, int size, const glm::dmat3& cameraToProbeRotation = glm::dmat3(1.0),
                       int supersample = 4);

}  // namespace relievo
