#include "wayfind/feedback/wheelchair.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace wayfind::feedback {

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
  auto consider = [&](double d, const std::string& what) {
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
  // The drivability grid: obstacle cells in the lane ahead (walls, unseen objects).
  const auto& g = r.grid;
  for (int i = 0; i < g.nx; ++i) {
    const double x = g.x0 + (i + 0.5) * g.cell_m;
    if (x > hazard) break;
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
  if (held_m_ < 1e8) held_m_ -= std::max(0.0, speed) * std::max(0.0, t - held_t_);
  held_t_ = t;
  if (held_m_ < hazard - 0.3 && t - held_seen_t_ <= p_.hazard_hold_s) {
    hazard = held_m_;
    why = held_why_;
  } else {
    held_m_ = hazard;
    held_why_ = why;
    held_seen_t_ = t;
  }
  // What is left to brake in, after the distance covered at the current speed before the
  // command takes effect.
  const double room = hazard - p_.front_m - p_.margin_m - std::max(0.0, speed) * p_.reaction_s;
  double limit = p_.max_speed_mps;
  std::ostringstream o;
  o.precision(2);
  o << std::fixed;
  if (room <= 0) {
    limit = 0;
    o << "stop: " << why << " " << hazard << " m ahead";
  } else {
    limit = std::min(limit, std::sqrt(2 * p_.decel_mps2 * room));  // can still brake in time
    if (hazard < 1e8)
      o << why << " " << hazard << " m ahead";
    else
      o << "ok";
  }
  if (r.ramp.found && r.ramp.distance_m < 1.0 && r.ramp.slope_deg <= p_.max_slope_deg + 0.5) {
    limit = std::min(limit, p_.ramp_speed_mps);
  }
  // Steering: toward the free side when ahead is blocked within the safety distance.
  double yaw = 0;
  if (!r.free.ahead) {
    if (r.free.left && !r.free.right) yaw = 0.5;
    if (r.free.right && !r.free.left) yaw = -0.5;
    if (r.free.left && r.free.right) yaw = r.free.left_m >= r.free.right_m ? 0.5 : -0.5;
  }
  last_ = {limit, yaw, limit < 0.05, o.str()};
  return last_;
}

}  // namespace wayfind::feedback
