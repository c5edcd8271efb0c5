#include "bezga/core/mesh_file.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>

#include "bezga/core/error.hpp"
#include "detail/number_format.hpp"

namespace bezga {
namespace {

Eigen::Matrix4d to_matrix(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

// Appends the triangles of `node` and its children, carried by their accumulated transforms.
void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent, double scale, TriangleMesh& out) {
  const Eigen::Matrix4d frame = parent * to_matrix(node.mTransformation);
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const int first = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector4d world = frame * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      out.vertices.emplace_back(scale * world.head<3>());
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by the triangulation
      out.triangles.emplace_back(first + static_cast<int>(face.mIndices[0]), first + static_cast<int>(face.mIndices[1]),
                                 first + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], frame, scale, out);
}

}  // namespace

TriangleMesh read_mesh_file(const std::string& path, double scale, const std::string& what) {
  if (!std::isfinite(scale) || scale <= 0)
    throw_invalid(what, ": the scale of mesh file '", path, "' must be finite and > 0, got ", detail::shortest(scale));
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw_invalid(what, ": mesh file '", path, "' does not exist or is not a file");
  if (std::filesystem::file_size(path, error) == 0) throw_invalid(what, ": mesh file '", path, "' is empty");

  Assimp::Importer importer;
  // Points and lines are not collision geometry; dropping them leaves triangles only.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // A COLLADA file's vertices are read in its own axes, as ROS reads a URDF's meshes: assimp would
  // otherwise turn a Z_UP file (what ROS packages publish) into its Y-up convention, the link's
  // mesh a quarter turn about x away from where the URDF puts it.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Read first, check, then post-process: joining identical vertices compares coordinates, and
  // a NaN vertex would be merged into another one without a word.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mRootNode == nullptr || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
    throw_invalid(what, ": mesh file '", path, "' could not be read: ", importer.GetErrorString());
  for (unsigned k = 0; k < scene->mNumMeshes; ++k)
    for (unsigned v = 0; v < scene->mMeshes[k]->mNumVertices; ++v) {
      const aiVector3D& p = scene->mMeshes[k]->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw_invalid(what, ": mesh file '", path, "': vertex ", v, " of mesh ", k, " is not finite (",
                      detail::shortest(p.x), ", ", detail::shortest(p.y), ", ", detail::shortest(p.z), ")");
    }
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr) throw_invalid(what, ": mesh file '", path, "' could not be read: ", importer.GetErrorString());

  TriangleMesh mesh;
  mesh.source = path;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), scale, mesh);
  if (mesh.triangles.empty()) throw_invalid(what, ": mesh file '", path, "' holds no triangles");
  validate(mesh, what);
  return mesh;
}

}  // namespace bezga
