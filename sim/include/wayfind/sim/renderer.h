// Headless rendering of a scene with OSMesa (Mesa's llvmpipe): metric depth, colour,
// per-pixel class and instance ids, and surface normals. No GL header is included here.
//
// Frames: the camera pose is X_WC, the optical frame C (z forward, x right, y down) in the
// world W (x forward, y left, z up). Depth is the z coordinate of the surface in C, in metres
// (not the window z-buffer value, not the range along the ray); 0 where the ray hits nothing.
// Normals are unit vectors in C, turned to face the camera.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/frames.h"

namespace wayfind::sim {

struct RenderRequest {
  bool color = true;
  bool labels = true;
  bool normals = false;
  bool incidence = false;  // cos_incidence only (what the noise models need; cheaper)
};

/// One rendered view. Row-major, image rows top to bottom.
struct RenderedView {
  int width = 0;
  int height = 0;
  std::vector<float> depth_m;      // z in C; 0 = no surface
  std::vector<uint8_t> rgb;        // 3 bytes a pixel (when requested)
  std::vector<uint8_t> cls;        // scenes::SurfaceClass ids (when labels requested)
  std::vector<uint16_t> instance;  // element instance ids (when labels requested)
  std::vector<float> normal_C;     // 3 floats a pixel (when normals requested)
  // |cos| of the angle between the surface normal and the viewing ray, 8-bit precision
  // (when normals or incidence requested).
  std::vector<float> cos_incidence;
};

/// Owns one offscreen OSMesa context. Not thread-safe; one per thread.
class Renderer {
 public:
  /// Creates the context; throws std::runtime_error with the reason when OSMesa fails.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Uploads the scene's triangles once; later frames only move the camera.
  void Upload(const scenes::Scene& scene);
  /// Triangles that move (people, in W), drawn with the scene until replaced; empty = none.
  /// Upload() clears them.
  void SetMoving(const std::vector<scenes::Triangle>& triangles,
                 const std::vector<scenes::Material>& materials);

  /// Renders from camera pose X_WC with intrinsics k. Reuses `out`'s buffers. With a lens
  /// distortion (k.distorted()) the scene is drawn through a pinhole large enough to hold
  /// every ray of the image and each pixel takes its ray's nearest sample, so depth, labels,
  /// incidence and colour land where the distorted lens puts them.
  void Render(const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k,
              const RenderRequest& request, RenderedView& out);

  /// Depth only, through a pinhole (k's distortion is ignored).
  void RenderDepth(const Eigen::Isometry3d& X_WC, const sensors::Intrinsics& k,
                   std::vector<float>& depth_m);

  /// GL renderer string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// X_WC from a body pose in W: position and roll, pitch, yaw in radians (Z-Y-X; positive
/// pitch looks down).
Eigen::Isometry3d CameraPoseFromBody(const Eigen::Vector3d& p_W, double roll, double pitch,
                                     double yaw);

}  // namespace wayfind::sim
