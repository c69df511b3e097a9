#include "core/geometry/MeshExport.hpp"

#include "core/Error.hpp"
#include "core/image/AtomicFile.hpp"
#include "core/io/InputFile.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>

namespace relievo {

namespace {

// The Assimp exporter id for a target's extension, or empty.
std::string formatFor(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".obj") return "objnomtl";
    if (ext == ".ply") return "ply";
    if (ext == ".glb") return "glb2";
    return {};
}

aiVector3D ai(const glm::vec3& v) { return aiVector3D(v.x, v.y, v.z); }

// One mesh, one material, one node. aiScene's destructor frees everything given to it.
std::unique_ptr<aiScene> sceneFor(const Mesh& mesh, bool withTangents) {
    auto scene = std::make_unique<aiScene>();
    scene->mRootNode = new aiNode("relievo");
    scene->mRootNode->mNumMeshes = 1;
    scene->mRootNode->mMeshes = new unsigned[1]{0};
    scene->mNumMaterials = 1;
    scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};
    const aiString materialName("relievo");
    scene->mMaterials[0]->AddProperty(&materialName, AI_MATKEY_NAME);
    scene->mNumMeshes = 1;
    scene->mMeshes = new aiMesh*[1]{new aiMesh()};
    aiMesh& m = *scene->mMeshes[0];
    m.mName = aiString("macrostructure");
    m.mMaterialIndex = 0;
    m.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    const std::size_t n = mesh.vertexCount();
    m.mNumVertices = unsigned(n);
    m.mVertices = new aiVector3D[n];
    m.mTextureCoords[0] = new aiVector3D[n];
    m.mNumUVComponents[0] = 2;
    const bool normals = mesh.normals.size() == n;
    const bool tangents = withTangents && normals && mesh.tangents.size() == n;
    if (normals) m.mNormals = new aiVector3D[n];
    if (tangents) {
        m.mTangents = new aiVector3D[n];
        m.mBitangents = new aiVector3D[n];
    }
    for (std::size_t i = 0; i < n; ++i) {
        m.mVertices[i] = ai(mesh.positions[i]);
        m.mTextureCoords[0][i] = aiVector3D(mesh.uvs[i].x, mesh.uvs[i].y, 0.0f);
        if (normals) m.mNormals[i] = ai(mesh.normals[i]);
        if (tangents) {
            const glm::vec3 t(mesh.tangents[i]);
            m.mTangents[i] = ai(t);
            m.mBitangents[i] = ai(mesh.tangents[i].w * glm::cross(mesh.normals[i], t));
        }
    }
    const std::size_t triangles = mesh.triangleCount();
    m.mNumFaces = unsigned(triangles);
    m.mFaces = new aiFace[triangles];
    for (std::size_t f = 0; f < triangles; ++f) {
        m.mFaces[f].mNumIndices = 3;
        m.mFaces[f].mIndices = new unsigned[3]{mesh.indices[3 * f], mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]};
    }
    return scene;
}

}  // namespace

void writeMesh(const Mesh& mesh, const std::string& path) {
    const std::string format = formatFor(path);
    if (format.empty())
        throw Error(quotedPath(path) + ": unknown mesh format; use .obj, .ply or .glb");
    if (mesh.empty() || mesh.uvs.size() != mesh.vertexCount())
        throw Error(quotedPath(path) + ": cannot write an empty mesh or one without uv for every vertex");
    if (mesh.vertexCount() > 0xffffffffull || mesh.triangleCount() > 0xffffffffull)
        throw Error(quotedPath(path) + ": the mesh is too large to write");
    for (std::uint32_t index : mesh.indices)
        if (index >= mesh.vertexCount()) throw Error(quotedPath(path) + ": the mesh has an index out of range");
    // PLY has no standard tangent property, and Assimp's own PLY reader takes its "tx" for a
    // texture coordinate: PLY files get positions, normals and uv only.
    const std::unique_ptr<aiScene> scene = sceneFor(mesh, format != "ply");
    Assimp::Exporter exporter;
    const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), format);
    if (!blob || blob->size == 0)
        throw Error(quotedPath(path) + ": exporting the mesh failed (" + std::string(exporter.GetErrorString()) + ")");
    // One file per format (objnomtl writes no MTL; GLB is a single binary file).
    writeFileAtomically(path, std::string(static_cast<const char*>(blob->data), blob->size));
}

}  // namespace relievo
