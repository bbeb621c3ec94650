#include "wayfind/scenes/geometry.h"

#include <algorithm>
#include <cmath>

namespace wayfind::scenes {

using Eigen::Vector3f;

void MeshBuilder::Tri(const Vector3f& a, const Vector3f& b, const Vector3f& c, SurfaceClass cls) {
  Triangle t;
  t.v[0] = a;
  t.v[1] = b;
  t.v[2] = c;
  t.cls = cls;
  t.instance = instance;
  t.material = material_for[static_cast<int>(cls)];
  out->push_back(t);
}

void MeshBuilder::Quad(const Vector3f& a, const Vector3f& b, const Vector3f& c, const Vector3f& d,
                       SurfaceClass cls) {
  Tri(a, b, c, cls);
  Tri(a, c, d, cls);
}

void MeshBuilder::Box(const Vector3f& lo, const Vector3f& hi, SurfaceClass cls, bool bottom) {
  const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  Quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, cls);  // top, +z
  Quad({x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, cls);  // -x
  Quad({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, cls);  // +x
  Quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, cls);  // -y
  Quad({x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, cls);  // +y
  if (bottom) Quad({x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, {x0, y0, z0}, cls);
}

namespace {
// Horizontal quad facing +z (sign = +1) or -z (sign = -1) over [x0, x1] x [-hw, hw].
void Horizontal(MeshBuilder& mb, float x0, float x1, float hw, float z, SurfaceClass cls,
                int sign = 1) {
  if (sign > 0) {
    mb.Quad({x0, -hw, z}, {x1, -hw, z}, {x1, hw, z}, {x0, hw, z}, cls);
  } else {
    mb.Quad({x0, hw, z}, {x1, hw, z}, {x1, -hw, z}, {x0, -hw, z}, cls);
  }
}
// Vertical quad in the plane x = x, z in [z0, z1], facing -x (sign = -1) or +x (sign = +1).
void Across(MeshBuilder& mb, float x, float z0, float z1, float hw, SurfaceClass cls,
            int sign = -1) {
  if (sign < 0) {
    mb.Quad({x, hw, z0}, {x, -hw, z0}, {x, -hw, z1}, {x, hw, z1}, cls);
  } else {
    mb.Quad({x, -hw, z0}, {x, hw, z0}, {x, hw, z1}, {x, -hw, z1}, cls);
  }
}
// Both side faces (y = +-hw) of the column x in [x0, x1], z in [z0, z1], facing outward
// (outward = true) or inward.
void Sides(MeshBuilder& mb, float x0, float x1, float z0, float z1, float hw, SurfaceClass cls,
           bool outward) {
  if (z1 - z0 <= 0 || x1 - x0 <= 0) return;
  const float yl = outward ? hw : -hw;
  const float yr = outward ? -hw : hw;
  mb.Quad({x1, yl, z0}, {x0, yl, z0}, {x0, yl, z1}, {x1, yl, z1}, cls);
  mb.Quad({x0, yr, z0}, {x1, yr, z0}, {x1, yr, z1}, {x0, yr, z1}, cls);
}
}  // namespace

void BuildStairs(const StairParams& p, MeshBuilder& mb) {
  const int n = p.steps;
  const float r = static_cast<float>(p.riser), t = static_cast<float>(p.tread);
  const float hw = static_cast<float>(p.width / 2), nose = static_cast<float>(p.nosing);
  const float land = static_cast<float>(p.landing);
  // Nosing: the tread overhangs the riser below by `nosing`, with a front face of this height.
  const float nose_h = nose > 0 ? std::min(0.03f, r / 2) : 0.0f;
  using C = SurfaceClass;
  if (p.up) {
    for (int i = 0; i < n; ++i) {
      const float x = i * t, z0 = i * r, z1 = (i + 1) * r;
      Across(mb, x, z0, z1 - nose_h, hw, C::kStairRiser);
      const bool last = i == n - 1;
      const float xe = last ? x + land : (i + 1) * t;
      Horizontal(mb, x - nose, xe, hw, z1, last ? C::kFloor : C::kStairTread);
      if (nose > 0) {
        Across(mb, x - nose, z1 - nose_h, z1, hw, C::kStairRiser);
        Horizontal(mb, x - nose, x, hw, z1 - nose_h, C::kStairRiser, -1);
      }
      Sides(mb, x, xe, 0, z1, hw, C::kWall, true);
      if (last && p.end_wall) Across(mb, xe, 0, z1, hw, C::kWall, +1);
    }
  } else {
    for (int i = 0; i < n; ++i) {
      // Level i (z = -i r) ends at the edge x_i = i t; riser i is set back by the nosing.
      const float xe = i * t, ztop = -i * r, zbot = -(i + 1) * r;
      const float xr = xe - nose;
      if (nose > 0) {
        Across(mb, xe, ztop - nose_h, ztop, hw, C::kStairRiser, +1);
        Horizontal(mb, xr, xe, hw, ztop - nose_h, C::kStairRiser, -1);
      }
      Across(mb, xr, zbot, ztop - nose_h, hw, C::kStairRiser, +1);
      const bool last = i == n - 1;
      const float xn = last ? xe + land : (i + 1) * t;
      Horizontal(mb, xr, xn, hw, zbot, last ? C::kFloor : C::kStairTread);
      Sides(mb, xr, xn, zbot, 0, hw, C::kWall, false);
      if (last && p.end_wall) Across(mb, xn, zbot, 0, hw, C::kWall, -1);
    }
  }
}

void BuildRamp(double rise, double run, double width, bool up, double landing, bool end_wall,
               MeshBuilder& mb) {
  const float h = static_cast<float>(up ? rise : -rise), L = static_cast<float>(run);
  const float hw = static_cast<float>(width / 2), land = static_cast<float>(landing);
  using C = SurfaceClass;
  mb.Quad({0, -hw, 0}, {L, -hw, h}, {L, hw, h}, {0, hw, 0}, C::kRamp);
  if (up) {
    mb.Tri({0, hw, 0}, {L, hw, 0}, {L, hw, h}, C::kWall);  // sides, outward
    mb.Tri({L, -hw, 0}, {0, -hw, 0}, {L, -hw, h}, C::kWall);
    if (land > 0) {
      Horizontal(mb, L, L + land, hw, h, C::kFloor);
      Sides(mb, L, L + land, 0, h, hw, C::kWall, true);
      if (end_wall) Across(mb, L + land, 0, h, hw, C::kWall, +1);
    }
  } else {
    mb.Tri({0, hw, 0}, {L, hw, h}, {L, hw, 0}, C::kWall);  // pit sides, inward
    mb.Tri({L, -hw, h}, {0, -hw, 0}, {L, -hw, 0}, C::kWall);
    if (land > 0) {
      Horizontal(mb, L, L + land, hw, h, C::kFloor);
      Sides(mb, L, L + land, h, 0, hw, C::kWall, false);
      if (end_wall) Across(mb, L + land, h, 0, hw, C::kWall, -1);
    }
  }
}

void TransformTriangles(std::vector<Triangle>& tris, size_t first, double yaw_rad,
                        const Eigen::Vector3d& t) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  for (size_t i = first; i < tris.size(); ++i) {
    for (auto& v : tris[i].v) {
      const double x = v.x(), y = v.y();
      v = Vector3f(static_cast<float>(c * x - s * y + t.x()),
                   static_cast<float>(s * x + c * y + t.y()), static_cast<float>(v.z() + t.z()));
    }
  }
}

}  // namespace wayfind::scenes
