#include "core/geometry/Simplify.hpp"

#include <meshoptimizer.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace relievo {

namespace {

// Squared distance from p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double distanceSquared(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    auto sq = [&](const glm::dvec3& q) { const glm::dvec3 d = p - q; return glm::dot(d, d); };
    if (d1 <= 0 && d2 <= 0) return sq(a);
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return sq(b);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return sq(a + ab * (d1 / (d1 - d3)));
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return sq(c);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return sq(a + ac * (d2 / (d2 - d6)));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return sq(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    const double denom = va + vb + vc;
    if (!(denom > 0)) {  // degenerate triangle: the nearest of its edges' end points and midpoint
        return std::min({sq(a), sq(b), sq(c), sq((a + b) * 0.5), sq((b + c) * 0.5), sq((a + c) * 0.5)});
    }
    const double v = vb / denom, w = vc / denom;
    return sq(a + ab * v + ac * w);
}

// Keeps the vertices `indices` use, in their first-use order, with every attribute.
Mesh compact(const Mesh& in, const std::vector<std::uint32_t>& indices) {
    Mesh out;
    std::vector<std::uint32_t> remap(in.vertexCount(), std::numeric_limits<std::uint32_t>::max());
    const bool normals = in.normals.size() == in.vertexCount();
    const bool tangents = in.tangents.size() == in.vertexCount();
    const bool scale = in.uvToWorld.size() == in.vertexCount();
    const bool curvatures = in.curvatures.size() == in.vertexCount();
    out.indices.reserve(indices.size());
    for (std::uint32_t i : indices) {
        if (remap[i] == std::numeric_limits<std::uint32_t>::max()) {
            remap[i] = std::uint32_t(out.positions.size());
            out.positions.push_back(in.positions[i]);
            out.uvs.push_back(in.uvs[i]);
            if (normals) out.normals.push_back(in.normals[i]);
            if (tangents) out.tangents.push_back(in.tangents[i]);
            if (scale) out.uvToWorld.push_back(in.uvToWorld[i]);
            if (curvatures) out.curvatures.push_back(in.curvatures[i]);
        }
        out.indices.push_back(remap[i]);
    }
    return out;
}

}  // namespace

double maxDistanceToReference(const Mesh& simplified, const Mesh& reference) {
    if (reference.positions.empty()) return 0.0;
    const std::size_t triangles = simplified.triangleCount();
    if (triangles == 0) return std::numeric_limits<double>::infinity();
    std::vector<glm::dvec3> p(simplified.positions.begin(), simplified.positions.end());

    // The grid: cells about the mean triangle edge, at most 128 a side.
    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    double area = 0.0;
    for (std::size_t t = 0; t < triangles; ++t) {
        const glm::dvec3 &a = p[simplified.indices[3 * t]], &b = p[simplified.indices[3 * t + 1]],
                         &c = p[simplified.indices[3 * t + 2]];
        lo = glm::min(lo, glm::min(a, glm::min(b, c)));
        hi = glm::max(hi, glm::max(a, glm::max(b, c)));
        area += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    const glm::dvec3 size = hi - lo;
    const double extent = std::max({size.x, size.y, size.z});
    double cell = std::max(std::sqrt(area / double(triangles)) * 2.0, extent / 128.0);
    if (!(cell > 0)) cell = 1.0;
    const glm::ivec3 dims = glm::clamp(glm::ivec3(glm::ceil(size / cell)), glm::ivec3(1), glm::ivec3(128));
    auto cellOf = [&](const glm::dvec3& q) {
        return glm::clamp(glm::ivec3(glm::floor((q - lo) / cell)), glm::ivec3(0), dims - 1);
    };
    auto flat = [&](const glm::ivec3& c) { return (std::size_t(c.z) * dims.y + c.y) * dims.x + c.x; };
    std::vector<std::uint32_t> start(std::size_t(dims.x) * dims.y * dims.z + 1, 0);
    std::vector<std::uint32_t> items;
    for (int pass = 0; pass < 2; ++pass) {
        for (std::size_t t = 0; t < triangles; ++t) {
            const glm::dvec3 &a = p[simplified.indices[3 * t]], &b = p[simplified.indices[3 * t + 1]],
                             &c = p[simplified.indices[3 * t + 2]];
            const glm::ivec3 c0 = cellOf(glm::min(a, glm::min(b, c))), c1 = cellOf(glm::max(a, glm::max(b, c)));
            for (int z = c0.z; z <= c1.z; ++z)
                for (int y = c0.y; y <= c1.y; ++y)
                    for (int x = c0.x; x <= c1.x; ++x) {
                        const std::size_t k = flat({x, y, z});
                        if (pass == 0) ++start[k + 1];
                        else items[start[k]++] = std::uint32_t(t);
                    }
        }
        if (pass == 0) {
            for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
            items.resize(start.back());
        } else {
            for (std::size_t k = start.size() - 1; k > 0; --k) start[k] = start[k - 1];
            start[0] = 0;
        }
    }

    std::vector<std::uint32_t> seen(triangles, 0);
    std::uint32_t stamp = 0;
    double worst = 0.0;
    const int maxRing = std::max({dims.x, dims.y, dims.z});
    for (const glm::vec3& qf : reference.positions) {
        const glm::dvec3 q(qf);
        const glm::ivec3 home = cellOf(q);
        if (++stamp == 0) std::fill(seen.begin(), seen.end(), 0), stamp = 1;
        double best = std::numeric_limits<double>::infinity();
        for (int r = 0; r <= maxRing; ++r) {
            for (int z = home.z - r; z <= home.z + r; ++z)
                for (int y = home.y - r; y <= home.y + r; ++y)
                    for (int x = home.x - r; x <= home.x + r; ++x) {
                        if (std::max({std::abs(x - home.x), std::abs(y - home.y), std::abs(z - home.z)}) != r) continue;
                        if (x < 0 || y < 0 || z < 0 || x >= dims.x || y >= dims.y || z >= dims.z) continue;
                        const std::size_t k = flat({x, y, z});
                        for (std::uint32_t i = start[k]; i < start[k + 1]; ++i) {
                            const std::uint32_t t = items[i];
                            if (seen[t] == stamp) continue;
                            seen[t] = stamp;
                            best = std::min(best, distanceSquared(q, p[simplified.indices[3 * t]],
                                                                  p[simplified.indices[3 * t + 1]],
                                                                  p[simplified.indices[3 * t + 2]]));
                        }
                    }
            // Cells not visited yet are at least r cells away from q's cell, so at least r·cell from q.
            const double reach = double(r) * cell;
            if (best <= reach * reach) break;
        }
        worst = std::max(worst, best);
    }
    return std::sqrt(worst);
}

Mesh simplifyMesh(const Mesh& mesh, double maxError, MeshStats* stats) {
    const std::size_t before = mesh.triangleCount();
    auto report = [&](const Mesh& result) {
        if (stats) {
            stats->triangles = result.triangleCount();
            stats->gridTriangles = before;
        }
    };
    if (!(maxError > 0.0) || mesh.empty() || !std::isfinite(maxError)) {
        report(mesh);
        return mesh;
    }
    const float* positions = &mesh.positions[0].x;
    const float scale = meshopt_simplifyScale(positions, mesh.vertexCount(), sizeof(glm::vec3));
    if (!(scale > 0.0f)) {
        report(mesh);
        return mesh;
    }
    std::vector<std::uint32_t> out(mesh.indices.size());
    // meshopt's error is a quadric estimate relative to the extent; start at the bound and halve
    // the target until the verified distance holds.
    double target = maxError / double(scale);
    for (int attempt = 0; attempt < 8; ++attempt, target *= 0.5) {
        float resultError = 0.0f;
        const std::size_t count =
            meshopt_simplify(out.data(), mesh.indices.data(), mesh.indices.size(), positions, mesh.vertexCount(),
                             sizeof(glm::vec3), 3, float(target), meshopt_SimplifyLockBorder, &resultError);
        if (count == mesh.indices.size()) {  // nothing to merge under this bound
            report(mesh);
            return mesh;
        }
        std::vector<std::uint32_t> indices(out.begin(), out.begin() + std::ptrdiff_t(count));
        Mesh result = compact(mesh, indices);
        if (!result.empty() && maxDistanceToReference(result, mesh) <= maxError) {
            report(result);
            return result;
        }
    }
    if (stats) {
        char text[96];
        std::snprintf(text, sizeof text, "adaptive sampling could not keep the error under %g; mesh left as it is",
                      maxError);
        stats->warnings.push_back(text);
    }
    report(mesh);
    return mesh;
}

}  // namespace relievo
