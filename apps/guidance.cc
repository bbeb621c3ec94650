#include "guidance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "wayfind/feedback/wheelchair.h"

namespace wayfind::apps {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using feedback::MessageKind;
using Poly = std::vector<Vector2d>;  // convex, in W's xy plane; two points for a segment

constexpr double kInf = std::numeric_limits<double>::infinity();

// The walker's body frame at one moment: x along its heading, y to its left.
struct Body {
  Vector2d p;
  double c, s;
  Body(const Vector3d& p_W, double yaw) : p(p_W.head<2>()), c(std::cos(yaw)), s(std::sin(yaw)) {}
  Vector2d Local(const Vector2d& q_W) const {
    const Vector2d d = q_W - p;
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  }
  Vector2d Heading() const { return {c, s}; }
};

Vector2d ClosestOnSegment(const Vector2d& q, const Vector2d& a, const Vector2d& b) {
  const Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((q - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + t * d;
}

bool Inside(const Poly& poly, const Vector2d& q) {
  if (poly.size() < 3) return false;
  int sign = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vector2d e = poly[(i + 1) % poly.size()] - poly[i], r = q - poly[i];
    const double cr = e.x() * r.y() - e.y() * r.x();
    const int sg = cr > 0 ? 1 : cr < 0 ? -1 : 0;
    if (sg != 0 && sign != 0 && sg != sign) return false;
    if (sg != 0) sign = sg;
  }
  return true;
}

// The footprint's point nearest to q (q itself when inside).
Vector2d Nearest(const Poly& poly, const Vector2d& q) {
  if (Inside(poly, q)) return q;
  Vector2d best = poly[0];
  double bd = kInf;
  const size_t n = poly.size() == 2 ? 1 : poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Vector2d c = ClosestOnSegment(q, poly[i], poly[(i + 1) % poly.size()]);
    if ((c - q).squaredNorm() < bd) {
      bd = (c - q).squaredNorm();
      best = c;
    }
  }
  return best;
}

// Separating axes: two convex polygons (segments and points allowed) overlap.
bool Overlap(const Poly& a, const Poly& b) {
  auto separated = [](const Poly& p, const Poly& q) {
    for (size_t i = 0; i < p.size(); ++i) {
      const Vector2d e = p[(i + 1) % p.size()] - p[i];
      if (e.squaredNorm() < 1e-12) continue;
      const Vector2d ax(-e.y(), e.x());
      double p0 = kInf, p1 = -kInf, q0 = kInf, q1 = -kInf;
      for (const auto& v : p) p0 = std::min(p0, v.dot(ax)), p1 = std::max(p1, v.dot(ax));
      for (const auto& v : q) q0 = std::min(q0, v.dot(ax)), q1 = std::max(q1, v.dot(ax));
      if (p1 < q0 || q1 < p0) return true;
    }
    return false;
  };
  return !separated(a, b) && !separated(b, a);
}

Poly Rect(const Vector2d& a, const Vector2d& along, const Vector2d& across, double length,
          double width) {
  const Vector2d h = across * width / 2;
  return {a - h, a + h, a + h + along * length, a - h + along * length};
}

// The rectangle x in [x0, x1], |y| <= half of the body frame, in W.
Poly LaneW(const Body& b, double x0, double x1, double half) {
  const Vector2d f = b.Heading(), l(-f.y(), f.x());
  return {b.p + f * x0 - l * half, b.p + f * x1 - l * half, b.p + f * x1 + l * half,
          b.p + f * x0 + l * half};
}

// Whether a wall or door stands in `lane` (W) for a walker on ground at height z: a
// doorway's head 2 m up or higher does not (ADA 307.4 asks for 80 in of headroom).
bool WallIn(const scenes::Scene& scene, const Poly& lane, double z) {
  for (const auto& tri : scene.triangles) {
    if (tri.cls != sensors::LabelId::kWall && tri.cls != sensors::LabelId::kDoor) continue;
    if (std::min({tri.v[0].z(), tri.v[1].z(), tri.v[2].z()}) >= z + 2.0) continue;
    const Poly p = {tri.v[0].head<2>().cast<double>(), tri.v[1].head<2>().cast<double>(),
                    tri.v[2].head<2>().cast<double>()};
    if (Overlap(p, lane)) return true;
  }
  return false;
}

struct Hazard {
  std::string kind, what;
  int truth_index = 0;
  Poly foot;
  // Obstacles from meshes: each obstacle triangle of the mesh at body height (their bounding
  // box spans the gaps between the parts); else just `foot`.
  std::vector<Poly> parts;
  Vector2d dir = Vector2d::Zero();  // stairs and ramps: travel on them in truth's direction
  int vertical = 0;                 // along dir: +1 up, -1 down
  int steps = 0;
  double slope_deg = 0;
  double floor_z = 0;
  bool lane_rule = false;  // obstacles and bumps: in the path when in the walker's lane
  const scenes::Mover* mover = nullptr;  // a person walking: `foot` moves with time
};

Poly BoxFoot(const scenes::ObstacleTruth& ob) {
  const Vector2d ax(std::cos(ob.yaw_rad), std::sin(ob.yaw_rad)), ay(-ax.y(), ax.x());
  return Rect(ob.center_W.head<2>() - ax * ob.size_m.x() / 2, ax, ay, ob.size_m.x(), ob.size_m.y());
}

// The hazard where it is at time t: a person's foot moves, everything else stays.
const Hazard& At(const Hazard& h, double t, Hazard& tmp) {
  if (!h.mover) return h;
  tmp = h;
  tmp.foot = BoxFoot(h.mover->TruthAt(t));
  return tmp;
}

std::vector<Hazard> Hazards(const scenes::Scene& scene, const GuidanceTolerances& tol) {
  const scenes::SceneTruth& t = scene.truth;
  std::vector<Hazard> hs;
  for (size_t i = 0; i < t.stairs.size(); ++i) {
    const auto& s = t.stairs[i];
    Hazard h;
    h.kind = "stairs";
    h.truth_index = static_cast<int>(i);
    h.dir = s.direction_W.head<2>().normalized();
    h.foot = Rect(s.first_edge_W.head<2>(), h.dir, Vector2d(-h.dir.y(), h.dir.x()),
                  std::max(1, s.steps) * s.tread_m, s.width_m);
    h.vertical = s.up ? 1 : -1;
    h.steps = s.steps;
    h.floor_z = s.first_edge_W.z();
    hs.push_back(h);
  }
  for (size_t i = 0; i < t.ramps.size(); ++i) {
    const auto& r = t.ramps[i];
    Hazard h;
    h.kind = "ramp";
    h.truth_index = static_cast<int>(i);
    const Vector2d run = (r.end_W - r.start_W).head<2>();
    h.dir = run.normalized();
    h.foot =
        Rect(r.start_W.head<2>(), h.dir, Vector2d(-h.dir.y(), h.dir.x()), run.norm(), r.width_m);
    h.vertical = r.up ? 1 : -1;
    h.slope_deg = r.slope_deg;
    h.floor_z = r.start_W.z();
    hs.push_back(h);
  }
  for (size_t i = 0; i < t.dropoffs.size(); ++i) {
    const auto& d = t.dropoffs[i];
    Hazard h;
    h.kind = "dropoff";
    h.truth_index = static_cast<int>(i);
    h.foot = {d.edge_a_W.head<2>(), d.edge_b_W.head<2>()};
    h.floor_z = d.edge_a_W.z();
    std::ostringstream o;
    o << "drop-off (" << d.kind << ") of " << std::round(d.drop_m * 100) / 100 << " m";
    h.what = o.str();
    hs.push_back(h);
  }
  for (size_t i = 0; i < t.obstacles.size(); ++i) {
    const auto& ob = t.obstacles[i];
    Hazard h;
    const bool bump = ob.traversable || ob.height_m < tol.obstacle_min_height_m;
    h.kind = bump ? "bump" : "obstacle";
    h.truth_index = static_cast<int>(i);
    const Vector2d ax(std::cos(ob.yaw_rad), std::sin(ob.yaw_rad)), ay(-ax.y(), ax.x());
    h.foot =
        Rect(ob.center_W.head<2>() - ax * ob.size_m.x() / 2, ax, ay, ob.size_m.x(), ob.size_m.y());
    h.floor_z = ob.center_W.z() - ob.size_m.z() / 2;
    h.lane_rule = true;
    if (ob.kind == "mesh") {
      const double floor_z = ob.center_W.z() + ob.size_m.z() / 2 - ob.height_m;
      h.floor_z = floor_z;
      for (const auto& tri : scene.triangles) {
        if (tri.instance != ob.instance || tri.cls != sensors::LabelId::kObstacle) continue;
        const double z0 = std::min({tri.v[0].z(), tri.v[1].z(), tri.v[2].z()}),
                     z1 = std::max({tri.v[0].z(), tri.v[1].z(), tri.v[2].z()});
        if (z1 < floor_z + 0.05 || z0 > floor_z + 2.0) continue;
        h.parts.push_back({tri.v[0].head<2>().cast<double>(), tri.v[1].head<2>().cast<double>(),
                           tri.v[2].head<2>().cast<double>()});
      }
    }
    std::ostringstream o;
    o << h.kind << " (" << ob.kind << ", " << std::round(ob.height_m * 100) << " cm high)";
    h.what = o.str();
    hs.push_back(h);
  }
  for (size_t i = 0; i < scene.movers.size(); ++i) {
    const auto& m = scene.movers[i];
    Hazard h;
    h.kind = "obstacle";
    h.truth_index = static_cast<int>(t.obstacles.size() + i);  // as Scene::ObstaclesAt
    h.mover = &m;
    h.foot = BoxFoot(m.TruthAt(0));
    h.floor_z = m.path_W.front().z();
    h.lane_rule = true;
    std::ostringstream o;
    o << "obstacle (person walking, " << std::round(m.height_m * 100) << " cm high)";
    h.what = o.str();
    hs.push_back(h);
  }
  return hs;
}

const std::vector<Poly>& Parts(const Hazard& h) {
  static thread_local std::vector<Poly> one(1);
  if (!h.parts.empty()) return h.parts;
  one[0] = h.foot;
  return one;
}

Vector2d NearestOf(const Hazard& h, const Vector2d& q) {
  Vector2d best = q;
  double bd = kInf;
  for (const auto& p : Parts(h)) {
    const Vector2d c = Nearest(p, q);
    if ((c - q).squaredNorm() < bd) bd = (c - q).squaredNorm(), best = c;
  }
  return best;
}

bool OverlapOf(const Hazard& h, const Poly& lane) {
  for (const auto& p : Parts(h))
    if (Overlap(p, lane)) return true;
  return false;
}

// Up or down for a walker heading `heading` onto it.
int VerticalSeen(const Hazard& h, const Vector2d& heading) {
  return heading.dot(h.dir) >= 0 ? h.vertical : -h.vertical;
}

std::string Describe(const Hazard& h, int vertical) {
  std::ostringstream o;
  if (h.kind == "stairs") {
    o << "stairs " << (vertical > 0 ? "up" : "down") << ", " << h.steps << " steps";
  } else if (h.kind == "ramp") {
    o << "ramp " << (vertical > 0 ? "up" : "down") << ", " << std::round(h.slope_deg * 10) / 10
      << " deg";
  } else {
    return h.what;
  }
  return o.str();
}

// Room beside an obstacle (body frame of `b`): from its left (side +1) or right (-1) edge to
// the nearest wall, door or other obstacle, by rays across at three heights; capped at 3 m.
// Distance from `o` along the unit vector `dir` to the nearest wall or door (and obstacle,
// with `obstacles`) triangle, capped at `cap`.
double ToWalls(const scenes::Scene& scene, const Vector3d& o, const Vector3d& dir, double cap,
               bool obstacles) {
  double best = cap;
  for (const auto& tri : scene.triangles) {
    if (tri.cls != sensors::LabelId::kWall && tri.cls != sensors::LabelId::kDoor &&
        !(obstacles && tri.cls == sensors::LabelId::kObstacle))
      continue;
    // Möller-Trumbore.
    const Vector3d v0 = tri.v[0].cast<double>(), e1 = tri.v[1].cast<double>() - v0,
                   e2 = tri.v[2].cast<double>() - v0;
    const Vector3d pv = dir.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-12) continue;
    const Vector3d tv = o - v0;
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) continue;
    const Vector3d qv = tv.cross(e1);
    const double v = dir.dot(qv) / det;
    if (v < 0 || u + v > 1) continue;
    const double d = e2.dot(qv) / det;
    if (d > 0 && d < best) best = d;
  }
  return best;
}

// A message about the way beyond the depth (MessageKind::kLayout), judged from the walls: the
// corridor going on (side 0) is true when nothing closes the way ahead for the distance
// claimed; a junction at d on a side when, within 1.5 m of d and short of the wall ahead, the
// room to that side is 0.8 m more than where the walker is. Returns the verdict and why.
std::pair<std::string, std::string> JudgeLayout(const scenes::Scene& scene,
                                                const feedback::Message& m, const Body& b,
                                                double floor_z, const GuidanceTolerances& tol) {
  const Vector2d f = b.Heading(), left(-f.y(), f.x());
  const double z = floor_z + 1.0;
  auto ray = [&](const Vector2d& p, const Vector2d& d, double cap) {
    return ToWalls(scene, Vector3d(p.x(), p.y(), z), Vector3d(d.x(), d.y(), 0), cap, false);
  };
  const double ahead = ray(b.p, f, 30.0);
  std::ostringstream why;
  if (m.claim.side == 0) {
    if (ahead >= m.claim.distance_m - tol.distance_m) return {"true", ""};
    why << "a wall " << std::round(ahead * 10) / 10 << " m ahead";
    return {"false_alarm", why.str()};
  }
  const double d = m.claim.distance_m;
  auto opens = [&](int side) {
    const Vector2d dir = side > 0 ? left : Vector2d(-left);
    constexpr double kCap = 4.0;
    const double here = ray(b.p + f * 0.3, dir, kCap);
    for (double x = std::max(0.5, d - 1.5); x <= std::min(d + 1.5, ahead - 0.2); x += 0.25) {
      if (ray(b.p + f * x, dir, kCap) >= std::min(kCap, here + 0.8)) return true;
    }
    return false;
  };
  const bool l = opens(+1), r = opens(-1);
  const int side = m.claim.side;
  if (side == 2 ? l && r : side > 0 ? l : r) return {"true", ""};
  if (side == 2 ? l || r : side > 0 ? r : l) {
    return {"wrong", side == 2 ? "side: open on one side only" : "side: open on the other side"};
  }
  why << "no opening " << std::max(0.0, d - 1.5) << "-" << d + 1.5 << " m ahead";
  return {"false_alarm", why.str()};
}

double RoomBeside(const scenes::Scene& scene, const Hazard& h, const Body& b, int side) {
  constexpr double kCap = 3.0;
  double x0 = kInf, x1 = -kInf, edge = side > 0 ? -kInf : kInf;
  // The parts in front (a mesh's other parts may stand anywhere).
  std::vector<Vector2d> verts;
  for (const auto& p : Parts(h)) {
    if (Overlap(p, LaneW(b, 0.0, 3.0, 0.8))) verts.insert(verts.end(), p.begin(), p.end());
  }
  if (verts.empty()) verts = h.foot;
  for (const auto& v : verts) {
    const Vector2d l = b.Local(v);
    x0 = std::min(x0, l.x());
    x1 = std::max(x1, l.x());
    edge = side > 0 ? std::max(edge, l.y()) : std::min(edge, l.y());
  }
  const Vector2d f = b.Heading(), left(-f.y(), f.x());
  const Vector3d dir(side * left.x(), side * left.y(), 0);
  double room = kCap;
  for (double fx : {0.0, 0.5, 1.0}) {
    const double x = x0 + (x1 - x0) * fx;
    for (double z : {0.3, 0.9, 1.5}) {
      const Vector2d o2 = b.p + f * x + left * (edge + side * 0.01);
      const Vector3d o(o2.x(), o2.y(), h.floor_z + z);
      room = std::min(room, ToWalls(scene, o, dir, kCap, true));
    }
  }
  return room;
}

}  // namespace

std::vector<HazardOutline> HazardOutlines(const scenes::Scene& scene) {
  std::vector<HazardOutline> out;
  for (const Hazard& h : Hazards(scene, {})) {
    HazardOutline o;
    o.kind = h.kind;
    o.what = Describe(h, h.vertical);
    o.moving = h.mover != nullptr;
    for (const auto& p : Parts(h))
      if (!p.empty()) o.parts.push_back(p);
    if (!o.parts.empty()) out.push_back(std::move(o));
  }
  return out;
}

GuidanceScore ScoreGuidance(const scenes::Scene& scene, const LoopResult& walk,
                            const GuidanceTolerances& tol) {
  GuidanceScore out;
  const std::vector<Hazard> all = Hazards(scene, tol);
  // Which are in the path, and when each is reached (or passed nearest).
  std::vector<int> score_of(all.size(), -1);
  for (size_t k = 0; k < all.size(); ++k) {
    const Hazard& h = all[k];
    if (h.parts.empty() && h.foot.empty()) continue;
    Hazard moved;
    bool in_path = false, in_lane = false;
    int seen = 0;  // up or down, as first met
    const bool bump = h.kind == "bump";
    const double ahead = bump ? tol.bump_lane_ahead_m : tol.lane_ahead_m;
    const double approach = h.kind == "dropoff" ? tol.approach_dropoff_m : tol.approach_m;
    double t_reach = -1, best = kInf, t_best = -1, lane_since = -1;
    for (const auto& ps : walk.trajectory) {
      const Body b(ps.position_W, ps.yaw_rad);
      const Hazard& here = At(h, ps.t, moved);
      const Vector2d n = NearestOf(here, b.p);
      const double d = (n - b.p).norm();
      if (h.lane_rule) {
        // In the lane for a while, not swept past in a turn.
        if (OverlapOf(here, LaneW(b, 0.0, ahead, tol.body_half_width_m))) {
          if (lane_since < 0) lane_since = ps.t;
          if (ps.t - lane_since >= tol.lane_hold_s) in_lane = true;
        } else {
          lane_since = -1;
        }
        // An obstacle once in the lane is in the path when the walker then passes near it;
        // a bump when it stood in the lane just ahead (the feet meet it).
        if (in_lane && (bump || d <= tol.reach_obstacle_m)) in_path = true;
      } else if (d <= approach && b.Local(n).x() > -0.05) {
        in_path = true;
      }
      if (in_path && seen == 0) seen = VerticalSeen(h, b.Heading());
      if (d < best) best = d, t_best = ps.t;
      const double reach = h.kind == "obstacle" ? tol.reach_obstacle_m : tol.reach_m;
      if (in_path && t_reach < 0 && d <= reach) t_reach = ps.t;
    }
    if (!in_path) continue;
    HazardScore hs;
    hs.kind = h.kind;
    hs.truth_index = h.truth_index;
    hs.reached = t_reach >= 0;
    hs.t_reached = hs.reached ? t_reach : t_best;
    hs.what = Describe(h, seen);
    score_of[k] = static_cast<int>(out.hazards.size());
    out.hazards.push_back(hs);
  }
  // Every message about a hazard, judged.
  struct Told {
    double t, spoken_lo, spoken_hi, true_d;
    int steps, vertical;
    feedback::Action action;
  };
  std::vector<std::vector<Told>> told(out.hazards.size());
  for (size_t i = 0; i < walk.messages.size(); ++i) {
    const auto& m = walk.messages[i];
    MessageVerdict v;
    v.message = i;
    if (m.kind == MessageKind::kRough && i < walk.message_positions_W.size() &&
        i < walk.message_yaws_rad.size()) {
      // Rough ground: true when the scene's rough triangles lie within 4 m ahead on the side
      // said (in the lane for "ahead"); said of the wrong side when only the other has them.
      ++out.scored_messages;
      const Body b(walk.message_positions_W[i], walk.message_yaws_rad[i]);
      bool left = false, right = false, ahead = false;
      for (const auto& tri : scene.triangles) {
        if (tri.cls != sensors::LabelId::kRough) continue;
        const Vector2d c = ((tri.v[0] + tri.v[1] + tri.v[2]) / 3.0f).head<2>().cast<double>();
        const Vector2d l = b.Local(c);
        if (l.x() < -0.5 || l.x() > 4.0 || std::abs(l.y()) > 3.0) continue;
        ahead = ahead || std::abs(l.y()) < tol.body_half_width_m + 0.3;
        left = left || l.y() > 0;
        right = right || l.y() < 0;
      }
      const int side = m.claim.side;
      const bool there = side == 0 ? ahead : side > 0 ? left : right;
      if (there) {
        v.verdict = "true";
        ++out.true_messages;
      } else if (left || right) {
        v.verdict = "wrong";
        v.why = side == 0 ? "side: rough ground beside the way, not in it"
                          : "side: rough ground on the other side";
        ++out.wrong_side;
      } else {
        v.verdict = "false_alarm";
        v.why = "no rough ground there";
        ++out.false_alarms;
      }
      out.verdicts.push_back(v);
      continue;
    }
    if (m.kind == MessageKind::kLayout && i < walk.message_positions_W.size() &&
        i < walk.message_yaws_rad.size()) {
      ++out.scored_messages;
      const Body b(walk.message_positions_W[i], walk.message_yaws_rad[i]);
      const auto [verdict, why] = JudgeLayout(scene, m, b, walk.message_positions_W[i].z(), tol);
      v.verdict = verdict;
      v.why = why;
      if (verdict == "true") {
        ++out.true_messages;
      } else if (verdict == "wrong") {
        ++out.wrong_side;
      } else {
        ++out.false_alarms;
      }
      out.verdicts.push_back(v);
      continue;
    }
    const bool scored = m.kind == MessageKind::kStairs || m.kind == MessageKind::kDropoff ||
                        m.kind == MessageKind::kRamp || m.kind == MessageKind::kObstacle ||
                        m.kind == MessageKind::kBump;
    if (!scored || i >= walk.message_positions_W.size() || i >= walk.message_yaws_rad.size()) {
      v.verdict = "not_scored";
      out.verdicts.push_back(v);
      continue;
    }
    ++out.scored_messages;
    const Body b(walk.message_positions_W[i], walk.message_yaws_rad[i]);
    const auto [lo0, hi0] = m.claim.distance_m >= 0 ? feedback::SpokenInterval(m.claim.distance_m)
                                                    : std::pair<double, double>{0.0, 2.5};
    const double lo = lo0 - tol.distance_m, hi = hi0 + tol.distance_m;
    // Candidates of the kinds this message may be about, nearest first.
    int best = -1, best_any = -1;
    double best_d = kInf, best_any_d = kInf;
    std::string detail_wrong;
    Hazard moved;
    for (size_t k = 0; k < all.size(); ++k) {
      const Hazard& h = At(all[k], m.t, moved);
      const Vector2d n = NearestOf(h, b.p);
      const Vector2d l = b.Local(n);
      const double d = (n - b.p).norm();
      bool kind_ok = false;
      switch (m.kind) {
        case MessageKind::kStairs:
          kind_ok = h.kind == "stairs";
          break;
        case MessageKind::kDropoff:  // an edge, a hole or stairs going down
          kind_ok = h.kind == "dropoff" ||
                    (h.kind == "stairs" && VerticalSeen(h, b.Heading()) < 0 && d > 0);
          break;
        case MessageKind::kRamp:
          kind_ok = h.kind == "ramp";
          break;
        case MessageKind::kObstacle:
          kind_ok = h.kind == "obstacle" && OverlapOf(h, LaneW(b, 0.0, hi0 + tol.distance_m, 0.8));
          break;
        case MessageKind::kBump:
          kind_ok = h.kind == "bump" || h.kind == "obstacle";
          break;
        default:
          break;
      }
      if (!kind_ok || l.x() < -0.3 || std::abs(l.y()) > tol.lateral_m) continue;
      if (d < best_any_d && d <= hi + tol.wrong_distance_m && d >= lo - tol.wrong_distance_m)
        best_any_d = d, best_any = static_cast<int>(k);
      if (d >= lo && d <= hi && d < best_d) best_d = d, best = static_cast<int>(k);
    }
    const double ground_z = walk.message_positions_W[i].z();
    // A wall or door across the lane is something in front too.
    if (m.kind == MessageKind::kObstacle && best < 0 &&
        WallIn(scene, LaneW(b, 0.0, hi, tol.body_half_width_m), ground_z))
      best = -2;
    if (best == -2) {
      v.verdict = "true";
      v.why = "a wall in front";
      using feedback::Action;
      if (m.action == Action::kStepLeft || m.action == Action::kStepRight) {
        // The side told must open a way past the wall (a doorway, a corridor's side) when the
        // other side does: the smallest shift of the body's lane that clears the walls and
        // doors from 0.2 m before the first one in the lane to 0.5 m beyond it.
        auto blocked = [&](const Body& at, double x0, double x1) {
          return WallIn(scene, LaneW(at, x0, x1, tol.body_half_width_m), ground_z);
        };
        double x_wall = hi;
        for (double x = 0; x < hi; x += 0.1) {
          if (blocked(b, x, x + 0.1)) {
            x_wall = x;
            break;
          }
        }
        // The shift to a clear lane on `side`, or kInf: none within reach, or a wall on the
        // way there.
        auto way = [&](int side) {
          const Vector2d l(-b.s, b.c);
          const double x0 = std::max(0.0, x_wall - 0.2);
          for (double y = 0.05; y <= tol.lateral_m + 1e-9; y += 0.05) {
            Body at = b;
            at.p = b.p + side * y * l;
            if (x0 > 0 && blocked(at, 0.0, x0)) return kInf;
            if (!blocked(at, x0, x_wall + 0.5)) return y;
          }
          return kInf;
        };
        const double way_l = way(+1), way_r = way(-1);
        const bool told_l = m.action == Action::kStepLeft;
        const double told = told_l ? way_l : way_r, other = told_l ? way_r : way_l;
        if (told == kInf && other < kInf) {
          std::ostringstream o;
          o << "side: no way " << (told_l ? "left" : "right") << ", a way "
            << (told_l ? "right" : "left") << " " << std::round(other * 100) / 100 << " m over";
          v.verdict = "wrong";
          v.why = o.str();
          ++out.wrong_side;
        }
      }
    } else if (best < 0) {
      if (best_any >= 0) {
        v.verdict = "wrong";
        std::ostringstream o;
        o << "distance: said " << lo0 << "-" << hi0 << " m, is " << std::round(best_any_d * 10) / 10
          << " m";
        v.why = o.str();
        v.hazard = score_of[best_any];
        best = best_any;
      } else {
        v.verdict = "false_alarm";
        v.why = std::string("no ") + feedback::MessageKindName(m.kind) + " there";
      }
    } else {
      v.verdict = "true";
      v.hazard = score_of[best];
    }
    if (best >= 0) {
      const Hazard& h = At(all[best], m.t, moved);
      const int seen = h.kind == "stairs" || h.kind == "ramp" ? VerticalSeen(h, b.Heading()) : 0;
      std::ostringstream o;
      if (m.kind == MessageKind::kStairs) {
        if (m.claim.vertical != seen)
          o << "direction: said " << (m.claim.vertical > 0 ? "up" : "down") << "; ";
        // A sentence without a count ("Stairs going down, 2 metres ahead.") claims none.
        if (m.claim.steps > 0 && m.claim.steps != h.steps)
          o << "count: said " << m.claim.steps << "; ";
      } else if (m.kind == MessageKind::kRamp) {
        if (m.claim.vertical != seen)
          o << "direction: said " << (m.claim.vertical > 0 ? "up" : "down") << "; ";
        if (std::abs(m.claim.slope_deg - h.slope_deg) > tol.slope_deg)
          o << "slope: said " << m.claim.slope_deg << " deg; ";
      } else if (m.kind == MessageKind::kObstacle && h.kind == "obstacle") {
        using feedback::Action;
        const double room_l = RoomBeside(scene, h, b, +1), room_r = RoomBeside(scene, h, b, -1);
        const bool fits_l = room_l >= tol.pass_gap_m, fits_r = room_r >= tol.pass_gap_m;
        const bool side_wrong =
            (m.action == Action::kStepLeft && !fits_l && room_r > room_l + 0.1) ||
            (m.action == Action::kStepRight && !fits_r && room_l > room_r + 0.1);
        if (side_wrong) {
          o << "side: room left " << std::round(room_l * 100) / 100 << " m, right "
            << std::round(room_r * 100) / 100 << " m; ";
          ++out.wrong_side;
        } else if ((m.action == Action::kNoWay || m.action == Action::kStop) &&
                   (fits_l || fits_r)) {
          o << "no way said with room " << (fits_l ? "left" : "right") << "; ";
        }
      }
      if (!o.str().empty()) {
        v.why = (v.verdict == "wrong" ? v.why + "; " : "") + o.str();
        v.why.erase(v.why.find_last_not_of("; ") + 1);
        v.verdict = "wrong";
      }
      v.hazard = score_of[best];
      if (v.hazard >= 0) {
        told[v.hazard].push_back({m.t, lo0, hi0, (NearestOf(h, b.p) - b.p).norm(), m.claim.steps,
                                  m.claim.vertical, m.action});
      }
      // A drop-off said of stairs already told as stairs is a contradiction too.
      if (m.kind == MessageKind::kDropoff && h.kind == "stairs" && v.hazard >= 0 &&
          out.hazards[v.hazard].messages > 0) {
        ++out.hazards[v.hazard].contradictions;
      }
      if (v.hazard >= 0) ++out.hazards[v.hazard].messages;
    }
    if (v.verdict == "true") ++out.true_messages;
    if (v.verdict == "false_alarm") ++out.false_alarms;
    if (v.verdict == "wrong" && v.why.rfind("side", 0) != 0) ++out.wrong_details;
    out.verdicts.push_back(v);
  }
  // Per hazard: when first told, lead time, contradictions between successive messages.
  for (size_t k = 0; k < out.hazards.size(); ++k) {
    HazardScore& hs = out.hazards[k];
    const auto& tl = told[k];
    for (const auto& x : tl) {
      if (hs.reached && x.t > hs.t_reached) break;
      if (hs.t_announced < 0) hs.t_announced = x.t;
    }
    // Missed or late only when the walk began long enough before reaching it for a timely
    // word; else counted apart, as at the start.
    const double t0 = walk.trajectory.empty() ? 0.0 : walk.trajectory.front().t;
    hs.at_start = hs.reached && hs.t_reached - t0 < tol.lead_s + 0.5;
    hs.missed = hs.t_announced < 0 && !hs.at_start;
    if (hs.t_announced >= 0 && hs.reached) {
      hs.lead_s = hs.t_reached - hs.t_announced;
      hs.late = hs.lead_s < tol.lead_s && !hs.at_start;
    }
    out.at_start += hs.at_start;
    for (size_t j = 1; j < tl.size(); ++j) {
      const Told &a = tl[j - 1], &c = tl[j];
      using feedback::Action;
      auto side = [](Action x) {
        return x == Action::kStepLeft ? 1 : x == Action::kStepRight ? -1 : 0;
      };
      // A count, a direction or a side changing for one hazard.
      const bool flipped =
          (a.steps > 0 && c.steps > 0 && a.steps != c.steps) ||
          (a.vertical != 0 && c.vertical != 0 && a.vertical != c.vertical) ||
          (side(a.action) != 0 && side(c.action) != 0 && side(a.action) != side(c.action));
      // Said farther while the walker came nearer.
      const bool grew = c.spoken_lo >= a.spoken_hi && c.true_d < a.true_d - 0.25;
      hs.contradictions += flipped || grew;
    }
    out.missed_hazards += hs.missed;
    out.late_hazards += hs.late;
    out.contradictions += hs.contradictions;
    if (hs.t_announced >= 0 && hs.reached && !hs.at_start &&
        (out.lead_time_s_min < 0 || hs.lead_s < out.lead_time_s_min))
      out.lead_time_s_min = hs.lead_s;
  }
  // Overlapping speech: the time during which two or more are being said at once.
  std::vector<std::pair<double, int>> ev;
  for (size_t i = 0; i < walk.messages.size(); ++i) {
    const auto& m = walk.messages[i];
    double end = m.t + feedback::SpeechSeconds(m.text, tol.words_per_min);
    if (i < walk.message_cut_t.size() && walk.message_cut_t[i] >= 0)
      end = std::min(end, walk.message_cut_t[i]);
    ev.emplace_back(m.t, +1);
    ev.emplace_back(end, -1);
  }
  std::sort(ev.begin(), ev.end());
  int voices = 0;
  for (size_t i = 0; i < ev.size(); ++i) {
    voices += ev[i].second;
    if (voices >= 2 && i + 1 < ev.size()) out.overlapping_speech_s += ev[i + 1].first - ev[i].first;
  }
  if (walk.trajectory.size() >= 2)
    out.minutes = (walk.trajectory.back().t - walk.trajectory.front().t) / 60.0;
  out.false_alarms_per_min = out.minutes > 0 ? out.false_alarms / out.minutes : 0;
  return out;
}

const PoseSample& PoseAt(const std::vector<PoseSample>& tr, double t) {
  auto it = std::lower_bound(tr.begin(), tr.end(), t,
                             [](const PoseSample& p, double v) { return p.t < v; });
  if (it == tr.end()) return tr.back();
  if (it != tr.begin() && t - std::prev(it)->t < it->t - t) --it;
  return *it;
}

double SpeedAt(const std::vector<PoseSample>& tr, double t) {
  const PoseSample &a = PoseAt(tr, t - 0.15), &b = PoseAt(tr, t + 0.15);
  return b.t > a.t ? (b.position_W - a.position_W).norm() / (b.t - a.t) : 0.0;
}

WheelchairScore ScoreWheelchair(const scenes::Scene& scene, const LoopResult& walk,
                                const feedback::WheelchairParams& advisor) {
  WheelchairScore w;
  const auto& c = walk.commands;
  if (c.size() < 2) return w;
  w.seconds = c.back().t - c.front().t;
  double last_go_from_stop = -1;  // when a STOP last turned to go
  for (size_t i = 1; i < c.size(); ++i) {
    // A reason changes when its gist does, not its numbers ("drop-off 1.2 m ahead").
    if (c[i].stop != c[i - 1].stop ||
        feedback::ReasonGist(c[i].reason) != feedback::ReasonGist(c[i - 1].reason))
      ++w.command_changes;
    if (c[i - 1].stop && !c[i].stop) last_go_from_stop = c[i].t;
    if (!c[i - 1].stop && c[i].stop && last_go_from_stop >= 0 && c[i].t - last_go_from_stop < 0.5)
      ++w.stop_go_stop_fast;
  }
  w.changes_per_s = w.seconds > 0 ? w.command_changes / w.seconds : 0;
  if (walk.trajectory.empty()) return w;
  // Crossing speeds, at the hazards of the chair's path that it reached.
  const GuidanceScore g = ScoreGuidance(scene, walk);
  for (const auto& h : g.hazards) {
    if (!h.reached || (h.kind != "bump" && h.kind != "ramp")) continue;
    const double v = SpeedAt(walk.trajectory, h.t_reached);
    if (h.kind == "bump") {
      ++w.bumps_crossed;
      w.bumps_crossed_fast += v > advisor.bump_speed_mps + 0.05;
      w.bump_speed_max_mps = std::max(w.bump_speed_max_mps, v);
    } else {
      ++w.ramps_entered;
      w.ramps_entered_fast += v > advisor.ramp_speed_mps + 0.05;
      w.ramp_entry_speed_max_mps = std::max(w.ramp_entry_speed_max_mps, v);
    }
  }
  // Each slow-down, against the truth near the chair when it began.
  const std::vector<Hazard> all = Hazards(scene, {});
  auto kind_of = [](const std::string& reason) -> std::string {
    if (reason.rfind("slow: ", 0) != 0) return "";
    const std::string rest = reason.substr(reason.rfind("slow: on ", 0) == 0 ? 9 : 6);
    for (const char* k : {"bump", "ramp", "rough ground"})
      if (rest.rfind(k, 0) == 0) return k;
    return "";
  };
  std::string was;
  for (const auto& cmd : c) {
    const std::string k = cmd.stop ? "" : kind_of(cmd.reason);
    if (!k.empty() && k != was) {
      ++w.slow_downs;
      const PoseSample& ps = PoseAt(walk.trajectory, cmd.t);
      const Body b(ps.position_W, ps.yaw_rad);
      auto near = [&](const Vector2d& q_W) {
        const Vector2d l = b.Local(q_W);
        return l.x() > -1.0 && l.x() < 3.5 && std::abs(l.y()) < 1.0;
      };
      bool there = false;
      if (k == "rough ground") {
        for (const auto& tri : scene.triangles) {
          if (tri.cls == sensors::LabelId::kRough &&
              near(((tri.v[0] + tri.v[1] + tri.v[2]) / 3.0f).head<2>().cast<double>())) {
            there = true;
            break;
          }
        }
      } else {
        // A bump is also where a ramp begins or ends: its change of slope jolts the chair.
        for (const auto& h : all) {
          Hazard tmp;
          const Hazard& here = At(h, cmd.t, tmp);
          if ((h.kind == k || (k == "bump" && h.kind == "ramp")) &&
              !(here.parts.empty() && here.foot.empty()) && near(NearestOf(here, b.p))) {
            there = true;
            break;
          }
        }
      }
      w.false_slow_downs += !there;
    }
    was = k;
  }
  return w;
}

nlohmann::json WheelchairJson(const WheelchairScore& w) {
  return {{"command_changes", w.command_changes},
          {"changes_per_s", w.changes_per_s},
          {"stop_go_stop_within_0_5_s", w.stop_go_stop_fast},
          {"bumps_crossed", w.bumps_crossed},
          {"bumps_crossed_fast", w.bumps_crossed_fast},
          {"bump_speed_max_mps", w.bump_speed_max_mps},
          {"ramps_entered", w.ramps_entered},
          {"ramps_entered_fast", w.ramps_entered_fast},
          {"ramp_entry_speed_max_mps", w.ramp_entry_speed_max_mps},
          {"slow_downs", w.slow_downs},
          {"false_slow_downs", w.false_slow_downs}};
}

nlohmann::json GuidanceJson(const GuidanceScore& s, const LoopResult& walk, bool detail) {
  nlohmann::json j = {{"hazards_in_path", s.hazards.size()},
                      {"scored_messages", s.scored_messages},
                      {"true_messages", s.true_messages},
                      {"false_alarms", s.false_alarms},
                      {"wrong_details", s.wrong_details},
                      {"wrong_side", s.wrong_side},
                      {"missed_hazards", s.missed_hazards},
                      {"late_hazards", s.late_hazards},
                      {"hazards_at_start", s.at_start},
                      {"contradictions", s.contradictions},
                      {"overlapping_speech_s", s.overlapping_speech_s},
                      {"lead_time_s_min", s.lead_time_s_min},
                      {"minutes", s.minutes},
                      {"false_alarms_per_min", s.false_alarms_per_min}};
  if (!detail) return j;
  nlohmann::json hz = nlohmann::json::array();
  for (const auto& h : s.hazards) {
    hz.push_back({{"kind", h.kind},
                  {"what", h.what},
                  {"truth_index", h.truth_index},
                  {"reached", h.reached},
                  {"t_reached", h.t_reached},
                  {"t_announced", h.t_announced},
                  {"lead_s", h.lead_s},
                  {"missed", h.missed},
                  {"late", h.late},
                  {"at_start", h.at_start},
                  {"messages", h.messages},
                  {"contradictions", h.contradictions}});
  }
  nlohmann::json ms = nlohmann::json::array();
  for (const auto& v : s.verdicts) {
    if (v.verdict == "not_scored") continue;
    const auto& m = walk.messages[v.message];
    ms.push_back({{"t", m.t},
                  {"kind", feedback::MessageKindName(m.kind)},
                  {"text", m.text},
                  {"verdict", v.verdict},
                  {"why", v.why},
                  {"hazard", v.hazard}});
  }
  j["hazards"] = hz;
  j["messages"] = ms;
  return j;
}

}  // namespace wayfind::apps
