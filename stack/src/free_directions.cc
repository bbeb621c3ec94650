// Stage: free directions within the safety distance (NAVI). A heading is free as far as a
// path 0.5 m wide along it meets no obstacle cell of the grid; a direction (left 20-60 deg,
// ahead +-10 deg, right) is free when one of its headings is free to the safety distance.
// Ahead is free no farther than a drop-off.
#include <algorithm>
#include <cmath>

#include "stages.h"

namespace wayfind::stack::internal {

void FindFreeDirections(const FreeParams& p, FrameState& s) {
  SceneReport& r = s.report;
  if (!r.floor_found) return;
  const DrivabilityGrid& g = r.grid;
  auto heading_free = [&](double a) {
    const double c = std::cos(a), sn = std::sin(a);
    for (double d = 0.3; d <= p.safety_distance_m; d += g.cell_m / 2) {
      for (double off : {-0.25, 0.0, 0.25}) {
        const double x = d * c - off * sn, y = d * sn + off * c;
        const int i = static_cast<int>((x - g.x0) / g.cell_m),
                  j = static_cast<int>((y - g.y0) / g.cell_m);
        if (x < g.x0 || i >= g.nx || j < 0 || j >= g.ny) continue;
        if (g.at(i, j) == Drivability::kObstacle) return d;
      }
    }
    return p.safety_distance_m;
  };
  auto free_dist = [&](double a0, double a1) {
    double best = 0;
    for (double a = a0; a <= a1 + 1e-9; a += 5 * M_PI / 180) best = std::max(best, heading_free(a));
    if (r.dropoff.found && a0 <= 0 && a1 >= 0) best = std::min(best, r.dropoff.distance_m);
    return best;
  };
  const double d10 = 10 * M_PI / 180, d20 = 20 * M_PI / 180, d60 = 60 * M_PI / 180;
  r.free.left_m = free_dist(d20, d60);
  r.free.ahead_m = free_dist(-d10, d10);
  r.free.right_m = free_dist(-d60, -d20);
  r.free.left = r.free.left_m >= p.safety_distance_m;
  r.free.ahead = r.free.ahead_m >= p.safety_distance_m;
  r.free.right = r.free.right_m >= p.safety_distance_m;
}

}  // namespace wayfind::stack::internal
