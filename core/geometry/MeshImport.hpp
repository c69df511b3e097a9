#pragma once
// Textured meshes from photogrammetry tools (issue 11): OBJ with MTL, PLY, glTF 2.0 / GLB,
// read through Assimp into one Mesh (docs/ALGORITHMS.md, "Imported meshes and adaptive
// sampling"). uv follow docs/CONVENTIONS.md: (0,0) is the bottom-left of the texture.
#include "core/geometry/Mesh.hpp"

#include <cstdint>
#include <string>

namespace relievo {

// Mesh files are refused above this size before Assimp opens them (docs/LIMITS.md).
inline constexpr std::uint64_t maxMeshFileBytes = 2ull << 30;  // 2 GiB

struct ImportedMesh {
    // positions, uvs, indices; normals from the file when every mesh has them (else computed);
    // tangents and uvToWorld by computeTangentFrames(mesh) for square maps (uvAspect 1).
    Mesh mesh;
    // The base-colour (diffuse) texture the materials name, resolved against the mesh file's
    // folder; empty when none is named or when it is embedded in the file.
    std::string texturePath;
    bool textureEmbedded = false;  // the texture lives inside the file (not extracted; a warning says so)
    MeshStats stats;               // triangles; warnings
};

// Reads `path`: every mesh of the scene merged, node transforms applied (normals by the inverse
// transpose; mirroring transforms keep the winding counter-clockwise). Vertices are shared only
// where position, uv and normal all agree, so uv seams and mirrored-uv borders stay split.
// Material rule: all triangles must use at most one distinct base-colour texture; any number
// of materials without a texture or sharing that texture is fine.
// Throws Error "'<path>': <problem>" for a missing, unreadable or corrupt file (Assimp's text
// included), a missing glTF buffer, no texture coordinates, no triangles, non-finite values,
// more than one texture, or more than 2^32 − 1 vertices.
ImportedMesh importMesh(const std::string& path);

}  // namespace relievo
