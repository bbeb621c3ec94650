// wayfind sweep: many scenarios in the closed loop, no reports; per scenario and in total,
// whether the goal was reached, collisions, falls, and the danger messages checked against
// the scene's truth (a drop-off or stairs-down danger with none of either near is false).
#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <iostream>

#include "commands.h"
#include "loop.h"
#include "wayfind/sensors/image_io.h"

namespace wayfind::apps {
namespace {

struct SweepArgs {
  std::vector<std::string> scenarios;
  std::string shard, json, camera, noise;
  double near_m = 4.0;
};

double SegmentDistance2(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                        const Eigen::Vector3d& b) {
  const Eigen::Vector2d q = p.head<2>(), u = a.head<2>(), d = b.head<2>() - u;
  const double t =
      d.squaredNorm() > 0 ? std::clamp((q - u).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (u + t * d - q).norm();
}

// A danger about a drop or stairs going down is true when a drop-off edge, a hole or the top
// of a stair going down lies within `near_m` of the walker (horizontally) when it is said.
bool DangerIsTrue(const scenes::SceneTruth& t, const Eigen::Vector3d& p, double near_m) {
  for (const auto& d : t.dropoffs) {
    if (SegmentDistance2(p, d.edge_a_W, d.edge_b_W) < near_m) return true;
  }
  for (const auto& s : t.stairs) {
    // A stair is "down" from the side its top is on: walking along direction_W for a stair
    // going down, against it for one going up.
    const Eigen::Vector3d top_edge = s.TopEdgeW();
    const Eigen::Vector3d side = Eigen::Vector3d(-s.direction_W.y(), s.direction_W.x(), 0);
    const Eigen::Vector3d a = top_edge + side * s.width_m / 2, b = top_edge - side * s.width_m / 2;
    // Standing above it: at or higher than the top (0.3 m of tolerance for the body height).
    if (SegmentDistance2(p, a, b) < near_m && p.z() > top_edge.z() - 0.3) return true;
  }
  return false;
}

int Sweep(const SweepArgs& a) {
  std::vector<std::string> names = a.scenarios;
  if (!ApplyShard(a.shard, names)) return 2;
  // Every file is checked before any is walked: a bad one is named at once, not an hour in.
  for (const auto& n : names) {
    try {
      sim::Scenario sc = sim::LoadScenario(n);
      sim::OverrideCamera(sc, a.camera, a.noise);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  nlohmann::json rows = nlohmann::json::array();
  int reached = 0, collisions = 0, falls = 0, dangers = 0, false_dangers = 0, cannot_see = 0;
  double minutes = 0;
  std::cout << std::left << std::setw(28) << "scenario"
            << " goal  coll fall  danger false  "
            << "cannot-see  min\n";
  for (size_t k = 0; k < names.size(); ++k) {
    sim::Scenario sc;
    try {
      sc = sim::LoadScenario(names[k]);
      sim::OverrideCamera(sc, a.camera, a.noise);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    LoopOptions opt;
    opt.user =
        sc.walker.type == sim::WalkerParams::Type::kWheelchair ? User::kWheelchair : User::kGuide;
    LoopResult res;
    try {
      res = RunClosedLoop(sc, opt);
    } catch (const std::exception& e) {
      std::cerr << "error: " << sc.name << ": " << e.what() << "\n";
      return 3;
    }
    int d = 0, fd = 0, cs = 0;
    nlohmann::json false_list = nlohmann::json::array();
    for (size_t m = 0; m < res.messages.size(); ++m) {
      const auto& msg = res.messages[m];
      if (msg.priority != feedback::Priority::kDanger) continue;
      if (msg.kind == feedback::MessageKind::kSensor) {
        ++cs;
        continue;
      }
      ++d;
      if (!DangerIsTrue(sc.scene.truth, res.message_positions_W[m], a.near_m)) {
        ++fd;
        false_list.push_back({{"t", msg.t}, {"text", msg.text}});
      }
    }
    const double min = res.frames / sc.camera_rate_hz / 60.0;
    reached += res.goal_reached;
    collisions += res.collisions;
    falls += res.falls;
    dangers += d;
    false_dangers += fd;
    cannot_see += cs;
    minutes += min;
    std::cout << std::left << std::setw(28) << sc.name << " "
              << (res.goal_reached ? "yes " : "NO  ") << std::right << std::setw(5)
              << res.collisions << std::setw(5) << res.falls << std::setw(8) << d << std::setw(6)
              << fd << std::setw(12) << cs << std::setw(6) << std::fixed << std::setprecision(2)
              << min << std::defaultfloat << "\n";
    rows.push_back({{"scenario", sc.name},
                    {"walker", opt.user == User::kGuide ? "pedestrian" : "wheelchair"},
                    {"goal_reached", res.goal_reached},
                    {"collisions", res.collisions},
                    {"falls", res.falls},
                    {"danger_messages", d},
                    {"false_danger_messages", fd},
                    {"false_dangers", false_list},
                    {"cannot_see_messages", cs},
                    {"minutes", min}});
  }
  const double fpm = minutes > 0 ? false_dangers / minutes : 0;
  std::cout << "total: " << names.size() << " scenarios, goal reached in " << reached << ", "
            << collisions << " collisions, " << falls << " falls, " << dangers
            << " danger messages of which " << false_dangers << " false (" << fpm
            << " a minute over " << minutes << " min), " << cannot_see << " 'cannot see' dangers\n";
  if (!a.json.empty()) {
    const nlohmann::json out = {{"scenarios", rows},
                                {"total",
                                 {{"scenarios", names.size()},
                                  {"goal_reached", reached},
                                  {"collisions", collisions},
                                  {"falls", falls},
                                  {"danger_messages", dangers},
                                  {"false_danger_messages", false_dangers},
                                  {"false_danger_messages_per_min", fpm},
                                  {"cannot_see_messages", cannot_see},
                                  {"minutes", minutes}}},
                                {"provenance",
                                 {{"program", std::string("wayfind ") + WAYFIND_VERSION},
                                  {"shard", a.shard.empty() ? "all" : a.shard},
                                  {"danger_true_within_m", a.near_m},
                                  {"camera", a.camera.empty() ? "each scenario's" : a.camera}}}};
    try {
      sensors::WriteFileAtomic(a.json, out.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 3;
    }
  }
  return 0;
}

}  // namespace

void RegisterSweep(CLI::App& app) {
  static SweepArgs args;
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run many scenarios in the closed loop and score goals, collisions, falls and dangers");
  cmd->add_option("SCENARIO", args.scenarios, "Scenario files or bundled names")->required();
  cmd->add_option("--shard", args.shard, "Only shard i of N (0-based) of the list, as i/N");
  cmd->add_option("--json", args.json, "Write per-scenario results and totals as JSON");
  cmd->add_option("--danger-within", args.near_m,
                  "A drop-off or stairs-down danger is true with such a hazard this near (m)")
      ->check(FiniteRange(0.5, 20))
      ->capture_default_str();
  AddCameraOverrideOptions(cmd, args.camera, args.noise);
  cmd->callback([] { SetExitCode(Sweep(args)); });
}

}  // namespace wayfind::apps
