#pragma once
// Adaptive sampling (issue 11, the seed's future work): flat regions become larger triangles
// under a geometric error bound in world units, since the relief carries the fine detail.
#include "core/geometry/Mesh.hpp"

namespace relievo {

// Simplifies `mesh` with meshoptimizer's quadric simplifier so that every vertex of the input
// lies within `maxError` (world units) of the result's surface; the bound is verified with
// maxDistanceToReference and the simplifier's target tightened until it holds (if it never
// does, the input is returned unchanged with a warning). Open borders are locked (the outline
// and hole borders stay exactly as they are); uv seams (vertices split at one position) are
// collapsed only along the seam on both sides alike, so no crack opens. The result keeps a
// subset of the input's vertices with all their attributes (uv, normals, tangents, uvToWorld)
// and drops the rest. maxError <= 0 returns the mesh unchanged.
// `stats` (optional): triangles after, gridTriangles = triangles before, and warnings.
Mesh simplifyMesh(const Mesh& mesh, double maxError, MeshStats* stats = nullptr);

// The largest distance from a vertex of `reference` to the surface of `simplified` (its
// nearest triangle), exact up to float rounding. A uniform grid over the simplified triangles
// keeps it near-linear for meshes of any size. Infinity when `simplified` has no triangles.
double maxDistanceToReference(const Mesh& simplified, const Mesh& reference);

}  // namespace relievo
