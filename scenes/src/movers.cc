// People walking a path: where they are at time t, and their body then.
#include <algorithm>
#include <cmath>

#include "wayfind/scenes/scene.h"

namespace wayfind::scenes {
namespace {
using Eigen::Vector3d;
using Eigen::Vector3f;

// Where a mover is at time t: its point, its heading, and the distance walked so far.
struct Where {
  Vector3d p = Vector3d::Zero();
  Vector3d dir = Vector3d::UnitX();
  double walked = 0;  // total distance walked so far (the gait's phase)
};

Where Locate(const Mover& m, double t) {
  // The points walked through: the path, back to its first point for a loop (no copy: this
  // runs every physics step).
  const size_t n = m.path_W.size() + (m.mode == Mover::Mode::kLoop ? 1 : 0);
  auto pt = [&](size_t i) -> const Vector3d& { return m.path_W[i % m.path_W.size()]; };
  double L = 0;
  for (size_t i = 1; i < n; ++i) L += (pt(i) - pt(i - 1)).norm();
  Where w;
  w.walked = std::max(0.0, t - m.start_s) * m.speed_mps;
  double s = w.walked;
  bool back = false;
  if (L <= 1e-9) {
    w.p = pt(0);
    return w;
  }
  switch (m.mode) {
    case Mover::Mode::kOnce:
      if (s >= L) w.walked = L;
      s = std::min(s, L);
      break;
    case Mover::Mode::kLoop:
      s = std::fmod(s, L);
      break;
    case Mover::Mode::kBackAndForth:
      s = std::fmod(s, 2 * L);
      if (s > L) {
        s = 2 * L - s;
        back = true;
      }
      break;
  }
  for (size_t i = 1; i < n; ++i) {
    const Vector3d seg = pt(i) - pt(i - 1);
    const double len = seg.norm();
    if (len <= 1e-9) continue;
    if (s <= len || i + 1 == n) {
      w.p = pt(i - 1) + seg * (std::min(s, len) / len);
      w.dir = back ? Vector3d(-seg / len) : Vector3d(seg / len);
      return w;
    }
    s -= len;
  }
  w.p = pt(n - 1);
  return w;
}

// A prism of `n` sides (semi-axes ax, ay) from z0 to z1, centred on (cx, 0), with a top.
void Prism(std::vector<Triangle>& out, const Triangle& proto, double cx, double ax, double ay,
           double z0, double z1, int n) {
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
    const Vector3f p0(float(cx + ax * std::cos(a0)), float(ay * std::sin(a0)), float(z0));
    const Vector3f p1(float(cx + ax * std::cos(a1)), float(ay * std::sin(a1)), float(z0));
    const Vector3f up(0, 0, float(z1 - z0));
    Triangle t = proto;
    t.v[0] = p0, t.v[1] = p1, t.v[2] = p1 + up;
    out.push_back(t);
    t.v[0] = p0, t.v[1] = p1 + up, t.v[2] = p0 + up;
    out.push_back(t);
    t.v[0] = Vector3f(float(cx), 0, float(z1)), t.v[1] = p0 + up, t.v[2] = p1 + up;
    out.push_back(t);
  }
}

// A leg: a box of side `w` from the hip at (0, y, hip) down to the floor, swung by `a` rad
// about the hip's y axis (positive: foot forward).
void Leg(std::vector<Triangle>& out, const Triangle& proto, double y, double hip, double w,
         double a) {
  const double c = std::cos(a), s = std::sin(a);
  auto at = [&](double dx, double dy, double dz) {  // dz down from the hip
    return Vector3f(float(dx * c + dz * s), float(y + dy), float(hip - dz * c + dx * s));
  };
  const double h = w / 2;
  Vector3f v[8];
  for (int i = 0; i < 8; ++i) v[i] = at(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? hip : 0.0);
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    Triangle t = proto;
    t.v[0] = v[f[0]], t.v[1] = v[f[1]], t.v[2] = v[f[2]];
    out.push_back(t);
    t.v[0] = v[f[0]], t.v[1] = v[f[2]], t.v[2] = v[f[3]];
    out.push_back(t);
  }
}

}  // namespace

Pose2 Mover::PoseAt(double t) const {
  const Where w = Locate(*this, t);
  Pose2 p;
  p.position_W = w.p;
  p.yaw_rad = std::atan2(w.dir.y(), w.dir.x());
  return p;
}

void Mover::AppendTriangles(double t, std::vector<Triangle>& out) const {
  const Where w = Locate(*this, t);
  const double yaw = std::atan2(w.dir.y(), w.dir.x());
  const size_t first = out.size();
  Triangle proto;
  proto.cls = SurfaceClass::kObstacle;
  proto.instance = instance;
  proto.material = material;
  const double h = height_m, r = radius_m;
  const double hip = 0.48 * h;
  const double stride = 0.8 * h;                                       // two steps
  const double swing = 0.38 * std::sin(2 * M_PI * w.walked / stride);  // about 22 deg
  Leg(out, proto, 0.5 * r, hip, 0.5 * r, swing);
  Leg(out, proto, -0.5 * r, hip, 0.5 * r, -swing);
  Prism(out, proto, 0.0, 0.55 * r, r, hip, 0.82 * h, 10);       // trunk
  Prism(out, proto, 0.0, 0.055 * h, 0.05 * h, 0.84 * h, h, 8);  // head
  const float c = float(std::cos(yaw)), s = float(std::sin(yaw));
  for (size_t i = first; i < out.size(); ++i) {
    for (auto& v : out[i].v) {
      v = Vector3f(c * v.x() - s * v.y() + float(w.p.x()), s * v.x() + c * v.y() + float(w.p.y()),
                   v.z() + float(w.p.z()));
    }
  }
}

ObstacleTruth Mover::TruthAt(double t) const {
  const Pose2 p = PoseAt(t);
  ObstacleTruth o;
  o.instance = instance;
  o.kind = "person";
  o.center_W = p.position_W + Vector3d(0, 0, height_m / 2);
  o.size_m = Vector3d(1.1 * radius_m + 0.3, 2 * radius_m, height_m);  // legs swing 0.15 m
  o.yaw_rad = p.yaw_rad;
  o.height_m = height_m;
  return o;
}

std::vector<ObstacleTruth> Scene::ObstaclesAt(double t) const {
  std::vector<ObstacleTruth> out = truth.obstacles;
  for (const auto& m : movers) out.push_back(m.TruthAt(t));
  return out;
}

}  // namespace wayfind::scenes
