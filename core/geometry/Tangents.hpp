#pragma once
// Per-vertex normals and tangent frames from a mesh's uv layout, and the uv-to-world scale
// (docs/ALGORITHMS.md §7).
#include "core/geometry/Mesh.hpp"

namespace relievo {

// Fills mesh.normals, mesh.tangents and mesh.uvToWorld (one per vertex).
// - Normals: kept (normalised) when the mesh has one per vertex; otherwise, and for any kept
//   normal that is zero or not finite, the area-weighted sum of the incident face normals
//   (cross(p1 − p0, p2 − p0), so counter-clockwise triangles face their normal).
// - Tangents: per triangle T = ∂P/∂u, B = ∂P/∂v from its uv (triangles whose uv are degenerate
//   are skipped); at each vertex the triangle's handedness is sign(dot(cross(n, T), B)) with the
//   vertex normal n, and the unit T is accumulated, weighted by world area, separately for each
//   handedness. The handedness with the larger accumulated area wins (ties: +1), its sum is made
//   orthogonal to n (Gram–Schmidt) and normalised; w = that handedness. A vertex where nothing
//   accumulates gets some unit tangent orthogonal to n, w = +1.
// - uvToWorld: per triangle sqrt(world area / (uv area · uvAspect)), averaged over the incident
//   triangles weighted by world area (vertices with none: the mesh's area-weighted mean, or 1).
//   uvAspect is the maps' height / width: the relief assumes world per v unit = uvAspect × world
//   per u unit, as on the plane (x = u − 0.5, y = (v − 0.5) · aspect), where the scale is 1.
// - curvatures: per triangle the normal's derivatives along u and v (from the vertex normals)
//   and the position's; at each corner K = [t b]ᵀ·∂N/∂(u,v) · ([t b]ᵀ·∂P/∂(u,v))⁻¹ in that
//   vertex's frame, symmetrised, averaged over the incident triangles weighted by world area.
// Indices must be in range (Error otherwise).
void computeTangentFrames(Mesh& mesh, double uvAspect = 1.0);

// The plane of the existing plane path as a mesh: two triangles over uv [0,1]², x = u − 0.5,
// y = (v − 0.5) · aspect, z = 0; normal +z, tangent (+1, 0, 0, w = +1), uvToWorld 1.
Mesh planeMesh(double aspect);

}  // namespace relievo
