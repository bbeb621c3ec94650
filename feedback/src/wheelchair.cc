#include "wayfind/feedback/wheelchair.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string_view>

namespace wayfind::feedback {

namespace {
constexpr double kCreepMps = 0.05;  // a limit below this is a stop, and is said so
}  // namespace

std::string ReasonGist(const std::string& r) {
  std::string g;
  for (char ch : r)
    if (!std::isdigit(static_cast<unsigned char>(ch)) && ch != '.') g += ch;
  return g;
}

std::string CommandLine(double t, const WheelchairCommand& c) {
  char line[200];
  std::snprintf(line, sizeof line, "[%7.2f s] wheelchair: %s, limit %.2f m/s: %s", t,
                c.stop ? "STOP" : "go", c.speed_limit_mps, c.reason.c_str());
  return line;
}

WheelchairCommand WheelchairAdvisor::Tick(double t) {
  if (last_valid_t_ < -1e8) {
    last_ = {0.0, 0.0, true, "no valid frame yet"};
  } else if (t - last_valid_t_ > p_.watchdog_s) {
    last_ = {
        0.0, 0.0, true,
        "no valid frame for " + std::to_string(std::lround((t - last_valid_t_) * 1000)) + " ms"};
  }
  return last_;
}

WheelchairCommand WheelchairAdvisor::Update(double t, const stack::SceneReport& r, double speed) {
  if (!r.valid) {
    last_ = {0.0, 0.0, true, "cannot see: " + r.status};
    return last_;
  }
  last_valid_t_ = t;
  // The nearest hazard ahead, measured from the camera.
  double hazard = 1e9;
  std::string why;
  double same_as_last = 1e9;  // the nearest hazard of the kind last reported
  auto consider = [&](double d, const std::string& what) {
    if (what == last_kind_) same_as_last = std::min(same_as_last, d);
    if (d < hazard) {
      hazard = d;
      why = what;
    }
  };
  if (r.dropoff.found) consider(r.dropoff.distance_m, "drop-off");
  if (r.stairs.found) consider(r.stairs.distance_m, r.stairs.up ? "stairs up" : "stairs down");
  if (r.ramp.found && r.ramp.slope_deg > p_.max_slope_deg + 0.5)
    consider(r.ramp.distance_m, "ramp too steep");
  for (const auto& ob : r.obstacles) {
    if (std::abs(ob.center_G.y()) < p_.lane_half_width_m + ob.width_m / 2)
      consider(ob.distance_m, "obstacle");
  }
  // The drivability grid: obstacle cells in the lane ahead (walls, unseen objects). Not
  // those between the camera and the chair's front: the chair itself stands there.
  const auto& g = r.grid;
  for (int i = 0; i < g.nx; ++i) {
    const double x = g.x0 + (i + 0.5) * g.cell_m;
    if (x > hazard) break;
    if (x < p_.front_m) continue;
    bool blocked = false;
    for (int j = 0; j < g.ny && !blocked; ++j) {
      const double y = g.y0 + (j + 0.5) * g.cell_m;
      blocked = std::abs(y) < p_.lane_half_width_m && g.at(i, j) == stack::Drivability::kObstacle;
    }
    if (blocked) {
      consider(x, "blocked");
      break;
    }
  }
  // A hazard of the last moments that this frame misses (or sees 0.3 m farther or more)
  // still counts for hazard_hold_s, nearer by what was driven since.
  const double driven = held_t_ > -1e8 ? std::max(0.0, speed) * std::max(0.0, t - held_t_) : 0.0;
  if (held_m_ < 1e8) held_m_ -= driven;
  // One thing seen by two detectors ("obstacle", "blocked") keeps the name it was given while
  // that one sees it within 0.3 m of the nearest, or the last frame's hazard was there.
  // (Drop-offs, stairs and steep ramps are always named as what they are.)
  auto solid = [](const std::string& k) { return k == "obstacle" || k == "blocked"; };
  if (solid(why) && solid(last_kind_) && why != last_kind_ &&
      (same_as_last <= hazard + 0.3 || std::abs(held_m_ - hazard) <= 0.3))
    why = last_kind_;
  held_t_ = t;
  if (held_m_ < hazard - 0.3 && t - held_seen_t_ <= p_.hazard_hold_s) {
    hazard = held_m_;
    why = held_why_;
  } else {
    held_m_ = hazard;
    held_why_ = why;
    held_seen_t_ = t;
  }
  // Slow zones seen in this frame, then those of earlier frames not yet passed.
  s_ += driven;
  ++frame_;
  for (const auto& b : r.bumps) {
    if (std::abs(b.center_G.y()) < p_.lane_half_width_m + b.width_m / 2 &&
        b.distance_m <= p_.bump_within_m)
      SeeZone(t, "bump", b.distance_m, b.max_G.x() - b.min_G.x(), p_.bump_speed_mps);
  }
  if (r.ramp.found && r.ramp.slope_deg <= p_.max_slope_deg + 0.5)
    SeeZone(t, "ramp", r.ramp.distance_m, 0.5, p_.ramp_speed_mps);
  // The grid's ramp class: the nearest and farthest distance at which the lane holds
  // ramp_cells_min ramp cells.
  double ramp_near = -1, ramp_far = -1;
  for (int i = 0; i < g.nx; ++i) {
    const double x = g.x0 + (i + 0.5) * g.cell_m;
    if (x > p_.slow_within_m) break;
    int n = 0;
    for (int j = 0; j < g.ny; ++j) {
      const double y = g.y0 + (j + 0.5) * g.cell_m;
      n += std::abs(y) < p_.lane_half_width_m && g.at(i, j) == stack::Drivability::kRamp;
    }
    if (n >= p_.ramp_cells_min) {
      if (ramp_near < 0) ramp_near = x - g.cell_m / 2;
      ramp_far = x + g.cell_m / 2;
    }
  }
  if (ramp_near >= 0) SeeZone(t, "ramp", ramp_near, ramp_far - ramp_near, p_.ramp_speed_mps);
  for (const auto& rg : r.rough) {
    if (rg.in_path) {
      const double across = std::max(0.3, rg.max_y_m - rg.min_y_m);
      SeeZone(t, "rough ground", rg.distance_m, std::clamp(rg.area_m2 / across, 0.3, 3.0),
              p_.rough_speed_mps);
    }
  }
  // A zone goes once the chair's rear is past it, when it was seen too few times, or not
  // for a second while still well in view, or moved along with the chair (false sightings). A
  // "bump" at a ramp's foot or crest is the ramp's change of slope (seen before the ramp's plane
  // is): the ramp holds it.
  auto on_ramp = [&](const Zone& z) {
    if (std::string_view(z.what) != "bump") return false;
    for (const auto& q : zones_) {
      if (q.seen >= p_.zone_confirm_frames && std::string_view(q.what) == "ramp" &&
          z.start_s >= q.start_s - 0.6 && z.start_s <= q.end_s)
        return true;
    }
    return false;
  };
  zones_.erase(std::remove_if(
                   zones_.begin(), zones_.end(),
                   [&](const Zone& z) {
                     const double ahead = z.start_s - s_;
                     // A bump that keeps ahead of the chair as it drives is a
                     // ghost of the sensor's noise, not a thing on the ground
                     // (until the chair meets it: then its far side is seen).
                     const bool ghost = std::string_view(z.what) != "ramp" && ahead > p_.front_m &&
                                        z.last_at_s - z.first_at_s > 0.3;
                     return s_ > z.end_s || ghost ||
                            (z.seen < p_.zone_confirm_frames && t - z.seen_t > p_.zone_confirm_s) ||
                            (ahead > 1.2 && t - z.seen_t > 1.0);
                   }),
               zones_.end());
  for (auto& z : zones_) z.seen = on_ramp(z) ? -1 : z.seen;
  zones_.erase(
      std::remove_if(zones_.begin(), zones_.end(), [](const Zone& z) { return z.seen < 0; }),
      zones_.end());
  // What is left to brake in, after the distance covered at the current speed before the
  // command takes effect.
  const double room = hazard - p_.front_m - p_.margin_m - std::max(0.0, speed) * p_.reaction_s;
  double limit = p_.max_speed_mps;
  std::ostringstream o;
  o.precision(2);
  o << std::fixed;
  // A stop for a hazard holds min_stop_s, and the chair goes again only with go_room_m to
  // brake in: no STOP -> go -> STOP at the edge of the braking distance.
  bool stop = room <= 0;
  if (!stop && stopped_for_hazard_ && (room < p_.go_room_m || t - stop_since_ < p_.min_stop_s))
    stop = true;
  if (!stop && room > 0 && std::sqrt(2 * p_.decel_mps2 * room) < kCreepMps) stop = true;
  if (stop) {
    if (!stopped_for_hazard_) stop_since_ = t;
    limit = 0;
    o << "stop: " << why << " " << hazard << " m ahead";
  } else {
    limit = std::min(limit, std::sqrt(2 * p_.decel_mps2 * room));  // can still brake in time
    // The binding slow zone: braked to its speed by the time the chair's front meets it.
    const Zone* slow = nullptr;
    double slow_limit = limit, slow_ahead = 0;
    for (const auto& z : zones_) {
      if (z.seen < p_.zone_confirm_frames) continue;
      const double ahead = z.start_s - s_ - p_.front_m;  // from the chair's front
      const double zroom = ahead - std::max(0.0, speed) * p_.reaction_s;
      const double v =
          ahead <= 0
              ? z.speed_mps
              : std::sqrt(z.speed_mps * z.speed_mps + 2 * p_.decel_mps2 * std::max(0.0, zroom));
      if (v < slow_limit) {
        slow = &z;
        slow_limit = v;
        slow_ahead = ahead + p_.front_m;
      }
    }
    if (slow) {
      limit = slow_limit;
      if (slow_ahead <= p_.front_m)
        o << "slow: on " << slow->what;
      else
        o << "slow: " << slow->what << " " << slow_ahead << " m ahead";
    } else if (hazard < 1e8) {
      o << why << " " << hazard << " m ahead";
    } else {
      o << "ok";
    }
  }
  // Steering: toward the free side when ahead is blocked within the safety distance.
  double yaw = 0;
  if (!r.free.ahead) {
    if (r.free.left && !r.free.right) yaw = 0.5;
    if (r.free.right && !r.free.left) yaw = -0.5;
    if (r.free.left && r.free.right) yaw = r.free.left_m >= r.free.right_m ? 0.5 : -0.5;
  }
  stopped_for_hazard_ = stop;
  last_kind_ = hazard < 1e8 ? why : std::string();
  last_ = {limit, yaw, stop, o.str()};
  return last_;
}

void WheelchairAdvisor::SeeZone(double t, const char* what, double distance_m, double extent_m,
                                double speed_mps) {
  if (distance_m > p_.slow_within_m) return;
  const double a = s_ + distance_m, b = a + std::max(0.0, extent_m) + p_.chair_length_m;
  const bool ramp = std::string_view(what) == "ramp";
  for (auto& z : zones_) {
    if (std::string_view(z.what) != what) continue;
    // One bump or patch of rough ground is seen where it was last seen (the distance driven
    // since counted off); a ramp grows as more of it comes into view.
    if (ramp ? (a > z.end_s + 0.3 || b < z.start_s - 0.3) : std::abs(a - z.last_at_s) > 0.3)
      continue;
    // The same zone: the nearer start, the farther end, one more frame that saw it.
    z.start_s = std::min(z.start_s, a);
    z.end_s = std::max(z.end_s, b);
    if (z.frame != frame_) ++z.seen;
    z.frame = frame_;
    z.seen_t = t;
    z.last_at_s = a;
    return;
  }
  zones_.push_back({what, a, b, speed_mps, 1, frame_, t, a, a});
}

}  // namespace wayfind::feedback
