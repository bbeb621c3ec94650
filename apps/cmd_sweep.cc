// wayfind sweep: many scenarios in the closed loop, no reports; per scenario and in total,
// whether the goal was reached, collisions, falls, and the danger messages checked against
// the scene's truth (a drop-off or stairs-down danger with none of either near is false),
// and for pedestrian walks the guidance score (guidance.h).
#include <chrono>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "guidance.h"
#include "loop.h"
#include "wayfind/sensors/image_io.h"

namespace wayfind::apps {
namespace {

struct SweepArgs {
  std::vector<std::string> scenarios;
  std::string shard, json, camera, noise;
  double near_m = 4.0;
  bool detail = false;
  bool as_wheelchair = false;
  StackArgs stack;
};

// The scenario driven by the wheelchair (its own camera mount and speed) along the same
// start, waypoints and goal, with the time the walk was given stretched by the slower speed.
void AsWheelchair(sim::Scenario& sc) {
  if (sc.walker.type == sim::WalkerParams::Type::kWheelchair) return;
  const double walked = sc.walker.speed_mps;
  sc.walker = sim::WalkerParams::Wheelchair();
  sc.duration_s = std::min(3600.0, sc.duration_s * std::max(1.0, walked / sc.walker.speed_mps));
}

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
  stack::StackParams params;
  if (!LoadStackArgs(a.stack, params)) return 1;
  // Every file is checked before any is walked: a bad one is named at once, not an hour in.
  for (const auto& n : names) {
    try {
      sim::Scenario sc = sim::LoadScenario(n);
      sim::OverrideCamera(sc, a.camera, a.noise);
      if (a.as_wheelchair) AsWheelchair(sc);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  nlohmann::json rows = nlohmann::json::array();
  int reached = 0, collisions = 0, falls = 0, dangers = 0, false_dangers = 0, cannot_see = 0;
  double minutes = 0;
  // The guidance score (guidance.h) summed over the pedestrian walks.
  int g_hazards = 0, g_missed = 0, g_late = 0, g_false = 0, g_wrong = 0, g_side = 0, g_contra = 0,
      g_scored = 0, g_true = 0;
  double g_overlap = 0, g_lead_min = -1, g_minutes = 0;
  WheelchairScore w_sum;  // over the wheelchair walks
  double w_seconds = 0;
  std::cout << std::left << std::setw(28) << "scenario"
            << " goal  coll fall  danger false  "
            << "cannot-see  min   hazards missed late  msgs false wrong side contra overlap\n";
  for (size_t k = 0; k < names.size(); ++k) {
    sim::Scenario sc;
    try {
      sc = sim::LoadScenario(names[k]);
      sim::OverrideCamera(sc, a.camera, a.noise);
      if (a.as_wheelchair) AsWheelchair(sc);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    LoopOptions opt;
    opt.stack = params;
    opt.user =
        sc.walker.type == sim::WalkerParams::Type::kWheelchair ? User::kWheelchair : User::kGuide;
    const auto expected = static_cast<uint64_t>(std::llround(sc.duration_s * sc.camera_rate_hz));
    const auto started = std::chrono::steady_clock::now();
    uint64_t seen = 0;
    opt.on_frame = [&](const sensors::RgbdFrame&, const stack::SceneReport&, sim::ScenarioRun&) {
      ++seen;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      PrintProgress(sc.name, k + 1, names.size(), seen, std::max(expected, seen),
                    wall > 0 ? seen / wall : 0);
    };
    LoopResult res;
    try {
      res = RunClosedLoop(sc, opt);
      ClearProgress();
    } catch (const std::exception& e) {
      ClearProgress();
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
    nlohmann::json guidance = nullptr, chair = nullptr;
    std::ostringstream gcols;
    if (opt.user == User::kWheelchair) {
      const WheelchairScore w = ScoreWheelchair(sc.scene, res);
      chair = WheelchairJson(w);
      gcols << "   chair: " << w.command_changes << " changes (" << std::fixed
            << std::setprecision(2) << w.changes_per_s << "/s), " << w.stop_go_stop_fast
            << " STOP-go-STOP < 0.5 s, bumps " << w.bumps_crossed_fast << "/" << w.bumps_crossed
            << " fast, ramps " << w.ramps_entered_fast << "/" << w.ramps_entered << " fast, "
            << w.false_slow_downs << "/" << w.slow_downs << " slow-downs false"
            << std::defaultfloat;
      w_sum.command_changes += w.command_changes;
      w_sum.stop_go_stop_fast += w.stop_go_stop_fast;
      w_sum.bumps_crossed += w.bumps_crossed;
      w_sum.bumps_crossed_fast += w.bumps_crossed_fast;
      w_sum.bump_speed_max_mps = std::max(w_sum.bump_speed_max_mps, w.bump_speed_max_mps);
      w_sum.ramps_entered += w.ramps_entered;
      w_sum.ramps_entered_fast += w.ramps_entered_fast;
      w_sum.ramp_entry_speed_max_mps =
          std::max(w_sum.ramp_entry_speed_max_mps, w.ramp_entry_speed_max_mps);
      w_sum.slow_downs += w.slow_downs;
      w_sum.false_slow_downs += w.false_slow_downs;
      w_seconds += w.seconds;
    }
    if (opt.user == User::kGuide) {
      const GuidanceScore g = ScoreGuidance(sc.scene, res);
      guidance = GuidanceJson(g, res, a.detail);
      g_hazards += static_cast<int>(g.hazards.size());
      g_missed += g.missed_hazards;
      g_late += g.late_hazards;
      g_false += g.false_alarms;
      g_wrong += g.wrong_details;
      g_side += g.wrong_side;
      g_contra += g.contradictions;
      g_scored += g.scored_messages;
      g_true += g.true_messages;
      g_overlap += g.overlapping_speech_s;
      g_minutes += g.minutes;
      if (g.lead_time_s_min >= 0 && (g_lead_min < 0 || g.lead_time_s_min < g_lead_min))
        g_lead_min = g.lead_time_s_min;
      gcols << std::setw(10) << g.hazards.size() << std::setw(7) << g.missed_hazards << std::setw(5)
            << g.late_hazards << std::setw(6) << g.scored_messages << std::setw(6) << g.false_alarms
            << std::setw(6) << g.wrong_details << std::setw(5) << g.wrong_side << std::setw(7)
            << g.contradictions << std::setw(8) << std::fixed << std::setprecision(1)
            << g.overlapping_speech_s << std::defaultfloat;
    }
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
              << min << std::defaultfloat << gcols.str() << "\n";
    rows.push_back({{"scenario", sc.name},
                    {"walker", opt.user == User::kGuide ? "pedestrian" : "wheelchair"},
                    {"goal_reached", res.goal_reached},
                    {"collisions", res.collisions},
                    {"falls", res.falls},
                    {"danger_messages", d},
                    {"false_danger_messages", fd},
                    {"false_dangers", false_list},
                    {"cannot_see_messages", cs},
                    {"minutes", min},
                    {"guidance", guidance},
                    {"wheelchair", chair}});
  }
  const double fpm = minutes > 0 ? false_dangers / minutes : 0;
  std::cout << "total: " << names.size() << " scenarios, goal reached in " << reached << ", "
            << collisions << " collisions, " << falls << " falls, " << dangers
            << " danger messages of which " << false_dangers << " false (" << fpm
            << " a minute over " << minutes << " min), " << cannot_see << " 'cannot see' dangers\n";
  const double g_fpm = g_minutes > 0 ? g_false / g_minutes : 0;
  std::cout << "guidance (pedestrian walks): " << g_hazards << " hazards in the path, " << g_missed
            << " missed, " << g_late << " told under 1.5 s before; " << g_scored
            << " messages scored, " << g_true << " true, " << g_false << " false alarms (" << g_fpm
            << " a minute), " << g_wrong << " wrong details, " << g_side << " wrong sides, "
            << g_contra << " contradictions, " << g_overlap
            << " s of overlapping speech, shortest lead " << g_lead_min << " s\n";
  w_sum.seconds = w_seconds;
  w_sum.changes_per_s = w_seconds > 0 ? w_sum.command_changes / w_seconds : 0;
  if (w_seconds > 0) {
    std::cout << "wheelchair walks: " << w_sum.command_changes << " command changes ("
              << w_sum.changes_per_s << " a second), " << w_sum.stop_go_stop_fast
              << " STOP-go-STOP within 0.5 s; " << w_sum.bumps_crossed_fast << " of "
              << w_sum.bumps_crossed << " bumps crossed fast (fastest " << w_sum.bump_speed_max_mps
              << " m/s), " << w_sum.ramps_entered_fast << " of " << w_sum.ramps_entered
              << " ramps entered fast (fastest " << w_sum.ramp_entry_speed_max_mps << " m/s); "
              << w_sum.slow_downs << " slow-downs, " << w_sum.false_slow_downs << " false\n";
  }
  const nlohmann::json g_total = {{"hazards_in_path", g_hazards},
                                  {"missed_hazards", g_missed},
                                  {"late_hazards", g_late},
                                  {"scored_messages", g_scored},
                                  {"true_messages", g_true},
                                  {"false_alarms", g_false},
                                  {"false_alarms_per_min", g_fpm},
                                  {"wrong_details", g_wrong},
                                  {"wrong_side", g_side},
                                  {"contradictions", g_contra},
                                  {"overlapping_speech_s", g_overlap},
                                  {"lead_time_s_min", g_lead_min},
                                  {"minutes", g_minutes}};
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
                                  {"minutes", minutes},
                                  {"guidance", g_total},
                                  {"wheelchair", WheelchairJson(w_sum)}}},
                                {"provenance",
                                 {{"program", std::string("wayfind ") + WAYFIND_VERSION},
                                  {"shard", a.shard.empty() ? "all" : a.shard},
                                  {"danger_true_within_m", a.near_m},
                                  {"method", stack::PlaneMethodName(params.planes.method)},
                                  {"params", a.stack.params.empty() ? "defaults" : a.stack.params},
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
  cmd->add_flag("--as-wheelchair", args.as_wheelchair,
                "Drive every pedestrian scenario's path with the wheelchair (camera 1.0 m, 50 deg "
                "down, 0.5 m/s)");
  cmd->add_flag("--detail", args.detail,
                "In --json, every hazard in the path and every judged message with its verdict");
  cmd->add_option("--danger-within", args.near_m,
                  "A drop-off or stairs-down danger is true with such a hazard this near (m)")
      ->check(FiniteRange(0.5, 20))
      ->capture_default_str();
  AddCameraOverrideOptions(cmd, args.camera, args.noise);
  AddStackOptions(cmd, args.stack);
  cmd->callback([] { SetExitCode(Sweep(args)); });
}

}  // namespace wayfind::apps
