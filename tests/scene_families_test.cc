// Scene families: reproducible, loadable, with the truth each family promises and a walker
// path that clears every obstacle and hole.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "wayfind/scenes/families.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/sim/scenario.h"

namespace wayfind {
namespace {

using scenes::FamilyNames;
using scenes::GenerateSequence;

// Writes a sequence's two files under `dir` as `scenes generate` does, and loads the scenario.
sim::Scenario Load(const scenes::GeneratedSequence& g, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir / "scenes");
  std::ofstream(dir / "scenes" / (g.name + ".yaml")) << g.scene_yaml;
  return sim::LoadScenarioFromString(g.scenario_yaml, (dir / (g.name + ".yaml")).string(),
                                     dir.string());
}

// Distance from p to the segment a-b in the horizontal plane.
double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t =
      d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

TEST(SceneFamilies, OneFamilySeedAndIndexGiveTheSameBytes) {
  for (const auto& f : FamilyNames()) {
    for (int i = 0; i < 5; ++i) {
      const auto a = GenerateSequence(f, 7, i), b = GenerateSequence(f, 7, i);
      EXPECT_EQ(a.scene_yaml, b.scene_yaml) << a.name;
      EXPECT_EQ(a.scenario_yaml, b.scenario_yaml) << a.name;
    }
    EXPECT_NE(GenerateSequence(f, 7, 0).scene_yaml, GenerateSequence(f, 8, 0).scene_yaml) << f;
    EXPECT_NE(GenerateSequence(f, 7, 0).scene_yaml, GenerateSequence(f, 7, 1).scene_yaml) << f;
  }
}

TEST(SceneFamilies, UnknownFamilyIsRefusedWithTheList) {
  try {
    GenerateSequence("stair", 1, 0);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stairs, ramps"), std::string::npos) << e.what();
  }
}

// The elements of a generated scene file (its own layout: "  - type: T", then one
// "    key: value" a line), each with its numeric fields (a vector's first number; true 1).
struct Element {
  std::string type;
  std::map<std::string, double> fields;
  double operator[](const std::string& key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? 0.0 : it->second;
  }
};

std::vector<Element> Elements(const std::string& yaml) {
  std::vector<Element> out;
  std::istringstream in(yaml);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  - type: ", 0) == 0) {
      out.push_back({line.substr(10), {}});
      continue;
    }
    const size_t colon = line.find(": ");
    if (out.empty() || line.rfind("    ", 0) != 0 || colon == std::string::npos) continue;
    const char* v = line.c_str() + colon + 2;
    if (std::string_view(v) == "true") {
      out.back().fields[line.substr(4, colon - 4)] = 1;
      continue;
    }
    if (*v == '[') ++v;
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end != v) out.back().fields[line.substr(4, colon - 4)] = x;
  }
  return out;
}

struct Doorway {
  double x = 0, clear_width = 0, offset = 0;
};

std::vector<Doorway> Doorways(const std::string& yaml) {
  std::vector<Doorway> out;
  for (const Element& e : Elements(yaml)) {
    if (e.type == "doorway") out.push_back({e["position"], e["clear_width"], e["offset"]});
  }
  return out;
}

// Where each corridor, stairs, ramp and piece of floor begins and ends along x.
std::vector<std::pair<double, double>> Extents(const std::string& yaml) {
  std::vector<std::pair<double, double>> out;
  for (const Element& e : Elements(yaml)) {
    const double x = e["position"];
    if (e.type == "corridor") out.emplace_back(x, x + e["length"]);
    if (e.type == "floor") out.emplace_back(x - e["size"] / 2, x + e["size"] / 2);
    if (e.type == "stairs") out.emplace_back(x, x + (e["count"] - 1) * e["tread"] + e["landing"]);
    if (e.type == "ramp") out.emplace_back(x, x + e["run"] + e["landing"]);
  }
  return out;
}

// The path's y where it first reaches x (its last point's y beyond its end).
double PathYAt(const std::vector<Eigen::Vector2d>& path, double x) {
  for (size_t k = 1; k < path.size(); ++k) {
    const Eigen::Vector2d a = path[k - 1], b = path[k];
    if ((a.x() - x) * (b.x() - x) <= 0 && a.x() != b.x())
      return a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
  }
  return path.back().y();
}

// Every family over many seeds: both files load, the family's hazard is in the truth, the
// drawn ranges hold, and the walker's path keeps clear of obstacles and holes and goes
// through each doorway on its line.
TEST(SceneFamilies, EverySequenceLoadsWithItsTruthAndAClearPath) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("wayfind_families_" + std::to_string(::getpid()));
  int stairs_up = 0, stairs_down = 0, wheelchairs = 0;
  for (const auto& f : FamilyNames()) {
    for (int i = 0; i < 40; ++i) {
      const auto g = GenerateSequence(f, 1000, i);
      SCOPED_TRACE(g.summary);
      sim::Scenario s;
      ASSERT_NO_THROW(s = Load(g, dir)) << g.scenario_yaml;
      const auto& t = s.scene.truth;
      EXPECT_GE(s.walker.camera_height_m, 0.8);
      EXPECT_LE(s.walker.camera_height_m, 1.8);
      EXPECT_GE(s.walker.camera_pitch_deg, 0);
      EXPECT_LE(s.walker.camera_pitch_deg, 60);
      wheelchairs += s.walker.type == sim::WalkerParams::Type::kWheelchair;
      if (f == "stairs") {
        ASSERT_EQ(t.stairs.size(), 1u);
        const auto& st = t.stairs[0];
        EXPECT_GE(st.steps, 1);
        EXPECT_LE(st.steps, 16);
        EXPECT_GE(st.riser_m, 0.10);
        EXPECT_LE(st.riser_m, 0.20);
        EXPECT_GE(st.tread_m, 0.25);
        EXPECT_LE(st.tread_m, 0.38);
        (st.up ? stairs_up : stairs_down)++;
      }
      if (f == "ramps") {
        ASSERT_FALSE(t.ramps.empty());
        for (const auto& r : t.ramps) {
          EXPECT_GE(r.rise_m / r.run_m, 1 / 20.0 - 1e-9);
          EXPECT_LE(r.rise_m / r.run_m, 1 / 6.0 + 1e-9);
          if (s.walker.type == sim::WalkerParams::Type::kWheelchair) {
            EXPECT_LE(r.slope_deg, s.walker.max_climb_deg);  // a chair can climb it
          }
        }
      }
      if (f == "dropoffs") {
        EXPECT_EQ(t.dropoffs.size(), 1u);
      }
      if (f == "clutter") {
        EXPECT_FALSE(t.obstacles.empty());
      }
      // The path: start, waypoints, goal; horizontal clearance from every solid obstacle's
      // bounding circle and from every hole.
      std::vector<Eigen::Vector2d> path = {s.start_W.head<2>()};
      for (const auto& w : s.waypoints_W) path.push_back(w.head<2>());
      for (const auto& o : t.obstacles) {
        if (o.traversable) continue;
        // Distance to the footprint: a circle for cylinders, else the turned rectangle.
        const Eigen::Rotation2Dd to_local(-o.yaw_rad);
        double nearest = 1e9;
        for (size_t k = 1; k < path.size(); ++k) {
          for (double u = 0; u <= 1; u += 0.01) {
            const Eigen::Vector2d q =
                to_local * ((1 - u) * path[k - 1] + u * path[k] - o.center_W.head<2>());
            const double d = o.kind == "cylinder"
                                 ? q.norm() - o.size_m.x() / 2
                                 : std::hypot(std::max(std::abs(q.x()) - o.size_m.x() / 2, 0.0),
                                              std::max(std::abs(q.y()) - o.size_m.y() / 2, 0.0));
            nearest = std::min(nearest, d);
          }
        }
        // The pedestrian is a 0.25 m cylinder, the wheelchair 0.35 m long from its centre.
        EXPECT_GT(nearest, 0.35) << o.kind << " at " << o.center_W.transpose();
      }
      // Through a doorway on the opening's line: where the body (0.25 m) meets the wall
      // (0.12 m thick) and where it leaves it, the path lies inside the opening with 5 cm to
      // spare (mixed_s7_000 of seed 7 once cut across a frame).
      for (const Doorway& d : Doorways(g.scene_yaml)) {
        for (double dx : {-0.31, 0.0, 0.31}) {
          const double y = PathYAt(path, d.x + dx);
          EXPECT_LE(std::abs(y - d.offset), d.clear_width / 2 - 0.3)
              << "doorway at x " << d.x << ", path at y " << y << " " << dx << " m from it";
        }
      }
      // Each piece of floor begins where another ends, to the printed millimetre: a seam
      // is a crack in the rendered floor (three walkers once fell through 1 mm ones).
      const auto ext = Extents(g.scene_yaml);
      for (const auto& [x0, x1] : ext) {
        double gap = std::abs(x0);
        for (const auto& e : ext) gap = std::min(gap, std::abs(x0 - e.second));
        EXPECT_TRUE(gap < 1e-6 || gap > 0.02) << "a seam of " << gap << " m at x " << x0;
      }
      // A corridor open at its end, and an X-junction's floor, go on into another piece:
      // a floor ending in a void is a drop no real place has (an X-junction turned off
      // once had nothing straight on).
      for (const Element& e : Elements(g.scene_yaml)) {
        const bool x_floor = e.type == "floor" && g.summary.find("X-junction") != std::string::npos;
        if (!(e.type == "corridor" && e["closed_end"] == 0) && !x_floor) continue;
        const double end =
            e.type == "floor" ? e["position"] + e["size"] / 2 : e["position"] + e["length"];
        double gap = 1e9;
        for (const auto& x : ext) gap = std::min(gap, std::abs(x.first - end));
        for (const auto& d : t.dropoffs) {  // a platform edge or a kerb is meant
          if (std::abs(d.edge_a_W.x() - end) < 0.01 && std::abs(d.edge_b_W.x() - end) < 0.01)
            gap = 0;
        }
        EXPECT_LT(gap, 1e-6) << e.type << " open at x " << end;
      }
      // A wheelchair's goal lies 1.2 m short of a wall across its corridor: its advisor
      // stops the camera 0.8 m short, 0.3 m ahead of the chair's origin, and a goal 0.7 m
      // short (a pedestrian's) was never reached.
      if (s.walker.type == sim::WalkerParams::Type::kWheelchair) {
        const Eigen::Vector3d goal = s.waypoints_W.back();
        for (const Element& e : Elements(g.scene_yaml)) {
          if (e.type != "corridor" || e["closed_end"] == 0) continue;
          const double end = e["position"] + e["length"];
          if (goal.x() > e["position"] && goal.x() < end) {
            EXPECT_GE(end - goal.x(), 1.2 - 1e-3)
                << "goal " << end - goal.x() << " m short of a wall";
          }
        }
      }
      for (const auto& d : t.dropoffs) {
        if (d.kind != "hole") continue;
        const Eigen::Vector2d a = d.edge_a_W.head<2>(), b = d.edge_b_W.head<2>();
        for (const auto& p : path) {
          EXPECT_GT(SegmentDistance(p, a, b), 0.3);
        }
      }
    }
  }
  std::filesystem::remove_all(dir);
  EXPECT_GT(stairs_up, 5);
  EXPECT_GT(stairs_down, 5);
  EXPECT_GT(wheelchairs, 5);
}

}  // namespace
}  // namespace wayfind
