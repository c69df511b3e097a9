#pragma once
// Mesostructure normals in tangent space (T = +u, B = +v, N = out of the surface).
#include "core/image/Image.hpp"
#include "core/image/ImageIO.hpp"
#include "core/Progress.hpp"

#include <string>

namespace relievo {

// Sobel normals of the surface z = -s * depth on a plane 1 wide with square texels (ALGORITHMS.md §2):
// n = normalize(s*W*gx/8, -s*W*gy/8, 1), gy taken toward the row below (smaller v).
// Edges clamp to the border, or wrap when `tiling`. Returns a 3-channel signed image.
Image computeNormals(const Image& depth, double depthScale, bool tiling, Progress* progress = nullptr);

// A supplied normal map: integer files hold (n+1)/2, float files hold n. Renormalised.
// Throws Error naming the file when it has fewer than 3 channels or a zero-length vector.
Image loadNormalMap(const std::string& path, const ImageLimits& limits = {});

// Decodes stored normals (integer: (v*2-1), float: as is) and renormalises; `name` for messages.
Image decodeNormals(const Image& stored, bool storedUnsigned, const std::string& name);

// (n+1)/2 for 8/16-bit files.
Image encodeNormalsUnsigned(const Image& normals);

// A packed relief texture (RGB = normal, A = depth; ALGORITHMS.md §2).
struct ReliefTexture {
    Image normals;  // 3 channels, signed
    Image depth;    // 1 channel
};
ReliefTexture loadReliefTexture(const std::string& path, const ImageLimits& limits = {});
Image packRelief(const Image& normals, const Image& depth, bool unsignedNormals);

}  // namespace relievo
