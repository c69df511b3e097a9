#include "core/geometry/Tangents.hpp"

#include "core/Error.hpp"

#include <glm/geometric.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

namespace relievo {

namespace {

bool usable(const glm::vec3& v) {
    const float l = glm::length(v);
    return std::isfinite(l) && l > 0.0f;
}

// Some unit vector orthogonal to unit n: the axis least aligned with n, made orthogonal.
glm::vec3 anyOrthogonal(const glm::vec3& n) {
    const glm::vec3 a = std::fabs(n.x) <= std::fabs(n.y) && std::fabs(n.x) <= std::fabs(n.z) ? glm::vec3(1, 0, 0)
                        : std::fabs(n.y) <= std::fabs(n.z)                                    ? glm::vec3(0, 1, 0)
                                                                                              : glm::vec3(0, 0, 1);
    return glm::normalize(a - n * glm::dot(n, a));
}

struct Accum {
    glm::vec3 tangent[2] = {glm::vec3(0.0f), glm::vec3(0.0f)};  // [0]: w = +1, [1]: w = −1
    float area[2] = {0.0f, 0.0f};
    float scaleArea = 0.0f;  // Σ world area · scale
    float worldArea = 0.0f;  // Σ world area (of triangles with usable uv)
};

}  // namespace

void computeTangentFrames(Mesh& mesh, double uvAspect) {
    const std::size_t n = mesh.positions.size();
    if (mesh.uvs.size() != n)
        throw Error("mesh: " + std::to_string(n) + " positions but " + std::to_string(mesh.uvs.size()) + " uv");
    if (mesh.indices.size() % 3 != 0) throw Error("mesh: the index count is not a multiple of 3");
    for (std::uint32_t i : mesh.indices)
        if (i >= n) throw Error("mesh: index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices)");
    if (!(uvAspect > 0.0) || !std::isfinite(uvAspect)) throw Error("mesh: the uv aspect must be positive");
    const std::size_t triangles = mesh.indices.size() / 3;
    const std::uint32_t* idx = mesh.indices.data();

    // 1. Normals: the given ones (normalised), area-weighted face normals where absent or unusable.
    bool needFace = mesh.normals.size() != n;
    if (!needFace)
        for (const glm::vec3& v : mesh.normals)
            if (!usable(v)) { needFace = true; break; }
    if (needFace) {
        std::vector<glm::vec3> face(n, glm::vec3(0.0f));
        for (std::size_t t = 0; t < triangles; ++t) {
            const std::uint32_t a = idx[3 * t], b = idx[3 * t + 1], c = idx[3 * t + 2];
            // cross() is twice the area times the unit normal: area weighting for free.
            const glm::vec3 cr = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
            if (!usable(cr)) continue;
            face[a] += cr, face[b] += cr, face[c] += cr;
        }
        if (mesh.normals.size() != n) mesh.normals.assign(n, glm::vec3(0.0f));
        for (std::size_t v = 0; v < n; ++v)
            if (!usable(mesh.normals[v])) mesh.normals[v] = face[v];
    }
    for (glm::vec3& v : mesh.normals) v = usable(v) ? glm::normalize(v) : glm::vec3(0, 0, 1);

    // 2. Per triangle ∂P/∂u, ∂P/∂v and the scale; accumulated per vertex and per handedness.
    std::vector<Accum> acc(n);
    double totalScaleArea = 0.0, totalArea = 0.0;
    for (std::size_t t = 0; t < triangles; ++t) {
        const std::uint32_t v[3] = {idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]};
        const glm::dvec3 p0(mesh.positions[v[0]]);
        const glm::dvec3 e1 = glm::dvec3(mesh.positions[v[1]]) - p0, e2 = glm::dvec3(mesh.positions[v[2]]) - p0;
        const glm::dvec2 q0(mesh.uvs[v[0]]);
        const glm::dvec2 d1 = glm::dvec2(mesh.uvs[v[1]]) - q0, d2 = glm::dvec2(mesh.uvs[v[2]]) - q0;
        const double det = d1.x * d2.y - d2.x * d1.y;
        const glm::dvec3 cr = glm::cross(e1, e2);
        const double area = 0.5 * glm::length(cr);
        // Degenerate uv (the uv edges within 1e-7 rad of parallel, or zero) or zero world area: skip.
        if (!(area > 0.0) || !std::isfinite(area) || !(std::fabs(det) > 1e-7 * glm::length(d1) * glm::length(d2)))
            continue;
        const glm::dvec3 du = (e1 * d2.y - e2 * d1.y) / det;  // ∂P/∂u
        const double duLen = glm::length(du);
        if (!(duLen > 0.0) || !std::isfinite(duLen)) continue;
        const glm::vec3 tdir(du / duLen);
        const double scale = std::sqrt(area / (0.5 * std::fabs(det) * uvAspect));
        totalScaleArea += scale * area;
        totalArea += area;
        for (std::uint32_t c : v) {
            // sign(dot(cross(n, T), B)) = sign(dot(n, cross(T, B))) and cross(T, B) = cr / det.
            const double h = glm::dot(glm::dvec3(mesh.normals[c]), cr) * det;
            const int side = h >= 0.0 ? 0 : 1;
            Accum& a = acc[c];
            a.tangent[side] += tdir * float(area);
            a.area[side] += float(area);
            a.scaleArea += float(scale * area);
            a.worldArea += float(area);
        }
    }
    const float meanScale = totalArea > 0.0 ? float(totalScaleArea / totalArea) : 1.0f;

    // 3. Per vertex: the dominant handedness, Gram–Schmidt against the normal.
    mesh.tangents.assign(n, glm::vec4(1, 0, 0, 1));
    mesh.uvToWorld.assign(n, 1.0f);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v != r.end(); ++v) {
            const Accum& a = acc[v];
            const glm::vec3 nrm = mesh.normals[v];
            const int side = a.area[0] >= a.area[1] ? 0 : 1;
            const glm::vec3 sum = a.tangent[side];
            const glm::vec3 ortho = sum - nrm * glm::dot(nrm, sum);
            const float len = glm::length(ortho);
            const bool ok = a.area[side] > 0.0f && std::isfinite(len) && len > 1e-6f * glm::length(sum);
            const glm::vec3 t = ok ? ortho / len : anyOrthogonal(nrm);
            mesh.tangents[v] = glm::vec4(t, ok && side == 1 ? -1.0f : 1.0f);
            mesh.uvToWorld[v] = a.worldArea > 0.0f ? a.scaleArea / a.worldArea : meanScale;
        }
    });

    // 4. Curvature: the shape operator in each corner's frame, area-weighted.
    std::vector<glm::dvec4> curv(n, glm::dvec4(0.0));  // K_tt, K_tb, K_bb, Σ area
    for (std::size_t t = 0; t < triangles; ++t) {
        const std::uint32_t v[3] = {idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]};
        const glm::dvec3 p0(mesh.positions[v[0]]), n0(mesh.normals[v[0]]);
        const glm::dvec3 e1 = glm::dvec3(mesh.positions[v[1]]) - p0, e2 = glm::dvec3(mesh.positions[v[2]]) - p0;
        const glm::dvec3 f1 = glm::dvec3(mesh.normals[v[1]]) - n0, f2 = glm::dvec3(mesh.normals[v[2]]) - n0;
        const glm::dvec2 q0(mesh.uvs[v[0]]);
        const glm::dvec2 d1 = glm::dvec2(mesh.uvs[v[1]]) - q0, d2 = glm::dvec2(mesh.uvs[v[2]]) - q0;
        const double det = d1.x * d2.y - d2.x * d1.y;
        const double area = 0.5 * glm::length(glm::cross(e1, e2));
        if (!(area > 0.0) || !std::isfinite(area) || !(std::fabs(det) > 1e-7 * glm::length(d1) * glm::length(d2)))
            continue;
        const glm::dvec3 pu = (e1 * d2.y - e2 * d1.y) / det, pv = (e2 * d1.x - e1 * d2.x) / det;  // ∂P/∂u, ∂P/∂v
        const glm::dvec3 nu = (f1 * d2.y - f2 * d1.y) / det, nv = (f2 * d1.x - f1 * d2.x) / det;  // ∂N/∂u, ∂N/∂v
        for (std::uint32_t c : v) {
            const glm::dvec3 tc(glm::vec3(mesh.tangents[c])), nc(mesh.normals[c]);
            const glm::dvec3 bc = double(mesh.tangents[c].w) * glm::cross(nc, tc);
            // A: ∂P/∂(u, v) in (t, b); B: ∂N/∂(u, v) in (t, b); K = B·A⁻¹.
            const double a00 = glm::dot(tc, pu), a01 = glm::dot(tc, pv), a10 = glm::dot(bc, pu), a11 = glm::dot(bc, pv);
            const double b00 = glm::dot(tc, nu), b01 = glm::dot(tc, nv), b10 = glm::dot(bc, nu), b11 = glm::dot(bc, nv);
            const double ad = a00 * a11 - a01 * a10;
            if (!(std::fabs(ad) > 1e-12 * (std::fabs(a00 * a11) + std::fabs(a01 * a10))) || !std::isfinite(ad)) continue;
            const double i00 = a11 / ad, i01 = -a01 / ad, i10 = -a10 / ad, i11 = a00 / ad;
            const double k00 = b00 * i00 + b01 * i10, k01 = b00 * i01 + b01 * i11;
            const double k10 = b10 * i00 + b11 * i10, k11 = b10 * i01 + b11 * i11;
            if (!std::isfinite(k00 + k01 + k10 + k11)) continue;
            curv[c] += glm::dvec4(k00 * area, 0.5 * (k01 + k10) * area, k11 * area, area);
        }
    }
    mesh.curvatures.assign(n, glm::vec3(0.0f));
    for (std::size_t v = 0; v < n; ++v)
        if (curv[v].w > 0.0) mesh.curvatures[v] = glm::vec3(glm::dvec3(curv[v]) / curv[v].w);
}

Mesh planeMesh(double aspect) {
    Mesh m;
    const float a = float(aspect);
    m.uvs = {{0.0f, 0.0f}, {1.0f, 0.0f}, {1.0f, 1.0f}, {0.0f, 1.0f}};
    for (const glm::vec2& uv : m.uvs) m.positions.emplace_back(uv.x - 0.5f, (uv.y - 0.5f) * a, 0.0f);
    m.normals.assign(4, glm::vec3(0, 0, 1));
    m.tangents.assign(4, glm::vec4(1, 0, 0, 1));
    m.uvToWorld.assign(4, 1.0f);
    m.curvatures.assign(4, glm::vec3(0.0f));
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

}  // namespace relievo
