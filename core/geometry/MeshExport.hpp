#pragma once
// Writes a macrostructure mesh (issue 11: `relievo-cli mesh -o OUT`) through Assimp's exporters.
#include "core/geometry/Mesh.hpp"

#include <string>

namespace relievo {

// Writes positions, uv, and (when the mesh has them) normals, tangents and bitangents
// (bitangent = w · cross(normal, tangent)) to `path`, whose extension picks the format:
// .obj (no MTL; OBJ has no tangents), .ply (ASCII; no tangents, see MeshExport.cpp), .glb (binary glTF 2.0; uv flipped to glTF's top-left origin by
// Assimp). The file is written atomically: a temporary in the same folder, then a rename; on
// any failure nothing is left behind and an existing file keeps its contents.
// Throws Error naming `path` for an unknown extension, an empty mesh, a missing folder or a
// failed write.
void writeMesh(const Mesh& mesh, const std::string& path);

}  // namespace relievo
