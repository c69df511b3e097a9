#include "core/geometry/MeshImport.hpp"

#include "core/Error.hpp"
#include "core/geometry/Tangents.hpp"
#include "core/io/InputFile.hpp"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

namespace relievo {
namespace fs = std::filesystem;

namespace {

glm::mat4 toGlm(const aiMatrix4x4& m) {
    // aiMatrix4x4 is row-major (a1..a4 is the first row); glm is column-major.
    return glm::mat4(m.a1, m.b1, m.c1, m.d1, m.a2, m.b2, m.c2, m.d2, m.a3, m.b3, m.c3, m.d3, m.a4, m.b4, m.c4, m.d4);
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The texture a material names for its base colour (glTF) or diffuse colour (OBJ, PLY).
std::string baseColourTexture(const aiMaterial* material) {
    aiString name;
    for (aiTextureType type : {aiTextureType_BASE_COLOR, aiTextureType_DIFFUSE})
        if (material->GetTextureCount(type) > 0 && material->GetTexture(type, 0, &name) == aiReturn_SUCCESS &&
            name.length > 0)
            return std::string(name.C_Str());
    return {};
}

struct Merger {
    const std::string& path;
    const aiScene* scene;
    Mesh out;
    std::set<unsigned> usedMaterials;
    bool allNormals = true;

    void node(const aiNode* n, const glm::mat4& parent) {
        const glm::mat4 world = parent * toGlm(n->mTransformation);
        for (unsigned i = 0; i < n->mNumMeshes; ++i) mesh(scene->mMeshes[n->mMeshes[i]], world);
        for (unsigned i = 0; i < n->mNumChildren; ++i) node(n->mChildren[i], world);
    }

    void mesh(const aiMesh* m, const glm::mat4& world) {
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || m->mNumFaces == 0) return;  // points and lines
        const std::string which = m->mName.length > 0 ? "mesh '" + std::string(m->mName.C_Str()) + "'" : "a mesh";
        if (!m->HasTextureCoords(0) || m->mNumUVComponents[0] < 2)
            throw Error(quotedPath(path) + ": has no texture coordinates (" + which +
                        "); Relievo needs a uv-mapped mesh");
        const std::size_t base = out.positions.size();
        if (base + m->mNumVertices > std::numeric_limits<std::uint32_t>::max())
            throw Error(quotedPath(path) + ": has more than 4294967295 vertices");
        const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(world)));
        const bool mirrored = glm::determinant(glm::mat3(world)) < 0.0f;
        if (!m->HasNormals()) allNormals = false;
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
            const aiVector3D& p = m->mVertices[v];
            const glm::vec3 position = glm::vec3(world * glm::vec4(p.x, p.y, p.z, 1.0f));
            const aiVector3D& t = m->mTextureCoords[0][v];
            const glm::vec2 uv(t.x, t.y);
            if (!finite(position))
                throw Error(quotedPath(path) + ": has a non-finite vertex position (" + which + ", vertex " +
                            std::to_string(v) + ")");
            if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
                throw Error(quotedPath(path) + ": has a non-finite texture coordinate (" + which + ", vertex " +
                            std::to_string(v) + ")");
            out.positions.push_back(position);
            out.uvs.push_back(uv);
            if (m->HasNormals()) {
                const aiVector3D& nn = m->mNormals[v];
                glm::vec3 normal = normalMatrix * glm::vec3(nn.x, nn.y, nn.z);
                const float length = glm::length(normal);
                normal = (std::isfinite(length) && length > 0.0f) ? normal / length : glm::vec3(0.0f);
                out.normals.push_back(normal);
            } else {
                out.normals.push_back(glm::vec3(0.0f));
            }
        }
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            const aiFace& face = m->mFaces[f];
            if (face.mNumIndices != 3) continue;  // Triangulate left only triangles, points and lines
            const std::uint32_t a = std::uint32_t(base + face.mIndices[0]);
            std::uint32_t b = std::uint32_t(base + face.mIndices[1]);
            std::uint32_t c = std::uint32_t(base + face.mIndices[2]);
            if (mirrored) std::swap(b, c);
            out.indices.insert(out.indices.end(), {a, b, c});
        }
        usedMaterials.insert(m->mMaterialIndex);
    }
};

}  // namespace

ImportedMesh importMesh(const std::string& path) {
    checkInputFile(path, maxMeshFileBytes, "mesh");
    Assimp::Importer importer;  // no DefaultLogger is created, so Assimp logs nothing
    // Points and lines are dropped; faces become triangles; vertices are shared only where every
    // attribute (position, uv, normal) agrees, so seams stay split.
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const aiScene* scene = importer.ReadFile(
        path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                  aiProcess_ValidateDataStructure);
    if (!scene) {
        std::string why = importer.GetErrorString();
        const bool gltf = fs::path(path).extension() == ".gltf" || fs::path(path).extension() == ".GLTF";
        if (gltf && (why.find("Could not open") != std::string::npos || why.find("open referenced") != std::string::npos ||
                     why.find("buffer") != std::string::npos))
            throw Error(quotedPath(path) + ": a buffer it refers to is missing or unreadable (" + why + ")");
        if (why.find("No suitable reader") != std::string::npos || why.find("no suitable reader") != std::string::npos)
            throw Error(quotedPath(path) + ": is not a mesh format Relievo reads (OBJ, PLY, glTF 2.0, GLB): " + why);
        if (why.find("no meshes") != std::string::npos || why.find("No meshes") != std::string::npos ||
            why.find("no faces") != std::string::npos)
            throw Error(quotedPath(path) + ": has no triangles (" + why + ")");
        throw Error(quotedPath(path) + ": cannot read the mesh (" + (why.empty() ? "unknown Assimp error" : why) + ")");
    }
    if (!scene->mRootNode || scene->mNumMeshes == 0)
        throw Error(quotedPath(path) + ": has no triangles");

    Merger merger{path, scene, {}, {}, true};
    merger.node(scene->mRootNode, glm::mat4(1.0f));
    ImportedMesh result;
    result.mesh = std::move(merger.out);
    if (result.mesh.empty()) throw Error(quotedPath(path) + ": has no triangles");
    if (!merger.allNormals) result.mesh.normals.clear();  // computeTangentFrames makes them
    // Tangent frames and uvToWorld for square maps; a caller that knows the maps' aspect calls
    // computeTangentFrames(mesh, aspect) again (the file's normals are kept either way).
    computeTangentFrames(result.mesh);

    std::set<std::string> textures;
    for (unsigned index : merger.usedMaterials)
        if (index < scene->mNumMaterials) {
            std::string texture = baseColourTexture(scene->mMaterials[index]);
            if (!texture.empty()) textures.insert(texture);
        }
    if (textures.size() > 1)
        throw Error(quotedPath(path) + ": has " + std::to_string(textures.size()) +
                    " materials with different textures; Relievo supports one texture atlas");
    if (textures.size() == 1) {
        const std::string& name = *textures.begin();
        if (scene->GetEmbeddedTexture(name.c_str()) != nullptr) {
            result.textureEmbedded = true;
            result.stats.warnings.push_back(quotedPath(path) +
                                            ": its base-colour texture is embedded in the file; Relievo does not "
                                            "extract it, give the colour map as a separate image");
        } else {
            std::string portable = name;
            std::replace(portable.begin(), portable.end(), '\\', '/');  // textures named by Windows tools
            fs::path texture(portable);
            if (texture.is_relative()) texture = fs::path(path).parent_path() / texture;
            result.texturePath = texture.lexically_normal().string();
            std::error_code ec;
            if (!fs::exists(texture, ec))
                result.stats.warnings.push_back(quotedPath(path) + ": its texture " +
                                                quotedPath(result.texturePath) + " does not exist");
        }
    }
    result.stats.triangles = result.mesh.triangleCount();
    return result;
}

}  // namespace relievo
