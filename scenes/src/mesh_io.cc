#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <sstream>

#include "mesh_import.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/image_io.h"

namespace wayfind::scenes {
namespace internal {
namespace {

void Walk(const aiScene* sc, const aiNode* node, const aiMatrix4x4& parent,
          const MeshImportOptions& opt, MeshBuilder& mb) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = sc->mMeshes[node->mMeshes[m]];
    SurfaceClass cls = opt.default_class;
    const std::string mat_name =
        mesh->mMaterialIndex < sc->mNumMaterials
            ? std::string(sc->mMaterials[mesh->mMaterialIndex]->GetName().C_Str())
            : std::string();
    if (auto it = opt.by_material.find(mat_name); it != opt.by_material.end()) cls = it->second;
    if (auto it = opt.by_mesh.find(mesh->mName.C_Str()); it != opt.by_mesh.end()) cls = it->second;
    if (auto it = opt.by_mesh.find(node->mName.C_Str()); it != opt.by_mesh.end()) cls = it->second;
    for (unsigned fi = 0; fi < mesh->mNumFaces; ++fi) {
      const aiFace& face = mesh->mFaces[fi];
      if (face.mNumIndices != 3) continue;  // points and lines
      Eigen::Vector3f v[3];
      for (int k = 0; k < 3; ++k) {
        const aiVector3D p = T * mesh->mVertices[face.mIndices[k]];
        v[k] = Eigen::Vector3f(p.x, p.y, p.z) * static_cast<float>(opt.scale);
      }
      mb.Tri(v[0], v[1], v[2], cls);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) Walk(sc, node->mChildren[c], T, opt, mb);
}

}  // namespace

bool ImportMesh(const std::string& path, const MeshImportOptions& opt, MeshBuilder& mb,
                std::string& error) {
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType);
  if (!sc || !sc->mRootNode) {
    error = "cannot read mesh " + path + ": " + importer.GetErrorString();
    return false;
  }
  Walk(sc, sc->mRootNode, aiMatrix4x4(), opt, mb);
  return true;
}

}  // namespace internal

void ExportObj(const Scene& scene, const std::string& obj_path) {
  const std::filesystem::path p(obj_path);
  const std::string mtl_name = p.stem().string() + ".mtl";
  const std::filesystem::path mtl_path = p.parent_path() / mtl_name;
  std::ostringstream mtl;
  mtl << "# wayfind surface classes\n";
  for (int c = 0; c < kNumClasses; ++c) {
    const auto cls = static_cast<SurfaceClass>(c);
    Eigen::Vector3f col(0.5f, 0.5f, 0.5f);
    for (const auto& t : scene.triangles) {
      if (t.cls == cls) {
        col = scene.materials[t.material].color;
        break;
      }
    }
    mtl << "newmtl " << ClassName(cls) << "\nKd " << col.x() << " " << col.y() << " " << col.z()
        << "\n";
  }
  std::ostringstream obj;
  obj << "# wayfind scene '" << scene.name << "': " << scene.triangles.size()
      << " triangles; material = surface class, object = instance\n";
  obj << "mtllib " << mtl_name << "\n";
  obj.precision(9);
  for (const auto& t : scene.triangles) {
    for (const auto& v : t.v) obj << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  }
  // Group faces by (instance, class) so each object/material pair appears once.
  std::map<std::pair<int, int>, std::vector<size_t>> groups;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    groups[{scene.triangles[i].instance, static_cast<int>(scene.triangles[i].cls)}].push_back(i);
  }
  int last_inst = -1;
  for (const auto& [key, tris] : groups) {
    if (key.first != last_inst) {
      obj << "o inst" << key.first << "\n";
      last_inst = key.first;
    }
    obj << "g inst" << key.first << "_" << ClassName(static_cast<SurfaceClass>(key.second)) << "\n";
    obj << "usemtl " << ClassName(static_cast<SurfaceClass>(key.second)) << "\n";
    for (size_t i : tris) {
      obj << "f " << 3 * i + 1 << " " << 3 * i + 2 << " " << 3 * i + 3 << "\n";
    }
  }
  sensors::WriteFileAtomic(mtl_path.string(), mtl.str());
  sensors::WriteFileAtomic(obj_path, obj.str());
}

}  // namespace wayfind::scenes
