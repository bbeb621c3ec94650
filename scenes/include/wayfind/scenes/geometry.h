// Procedural geometry builders used by the scene loader; public so tests can check them alone.
// All builders work in the element's local frame L (x forward along the element, y left,
// z up, origin at the element's position) and append triangles to a mesh.
#pragma once

#include <vector>

#include "wayfind/scenes/scene.h"

namespace wayfind::scenes {

struct MeshBuilder {
  std::vector<Triangle>* out = nullptr;
  uint16_t instance = 0;
  // Material index per class for this element.
  uint16_t material_for[kNumClasses] = {};

  void Tri(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
           SurfaceClass cls);
  /// Quad a-b-c-d, counter-clockwise seen from the front.
  void Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
            const Eigen::Vector3f& d, SurfaceClass cls);
  /// Axis-aligned box [lo, hi]: all six faces outward, or the five without the bottom.
  void Box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, SurfaceClass cls,
           bool bottom = false);
};

struct StairParams {
  int steps = 5;  // risers
  double riser = 0.17;
  double tread = 0.29;
  double width = 1.2;
  double nosing = 0.0;
  bool up = true;
  double landing = 1.0;   // level floor after the last riser (top for up, bottom for down)
  bool end_wall = false;  // close the far end of the landing with a wall
};

/// Stair along +x from the origin. Up: risers at x = i * tread rising from z = i * riser;
/// down: the top level is z = 0 and nosing edges are at x = i * tread, dropping by riser.
/// Treads are class kStairTread, risers and nosing undersides kStairRiser, the landing kFloor,
/// the sides kWall.
void BuildStairs(const StairParams& p, MeshBuilder& mb);

/// Wedge ramp along +x, width centred on y = 0, from z = 0 to z = +-rise over `run`, followed
/// by a level landing (kFloor) of length `landing`, optionally closed by an end wall.
void BuildRamp(double rise, double run, double width, bool up, double landing, bool end_wall,
               MeshBuilder& mb);

/// Applies yaw about z and translation to triangles [first, end).
void TransformTriangles(std::vector<Triangle>& tris, size_t first, double yaw_rad,
                        const Eigen::Vector3d& t);

}  // namespace wayfind::scenes
