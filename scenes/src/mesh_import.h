// Mesh files (OBJ, PLY, glTF/GLB, ...) through assimp, into a MeshBuilder.
#pragma once

#include <map>
#include <string>

#include "wayfind/scenes/geometry.h"

namespace wayfind::scenes::internal {

struct MeshImportOptions {
  double scale = 1.0;
  SurfaceClass default_class = SurfaceClass::kObstacle;
  std::map<std::string, SurfaceClass> by_material;  // material name -> class
  std::map<std::string, SurfaceClass> by_mesh;      // mesh or node name -> class
};

/// Appends the file's triangles (in the element's local frame, z up as authored) to `mb`.
/// Returns false with `error` set when the file cannot be read.
bool ImportMesh(const std::string& path, const MeshImportOptions& opt, MeshBuilder& mb,
                std::string& error);

}  // namespace wayfind::scenes::internal
