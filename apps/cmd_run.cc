// wayfind run: a scenario with simulator, stack and feedback in the loop; prints the feedback
// as it happens, then a summary, and writes a report folder.
#include <chrono>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "guidance.h"
#include "loop.h"
#include "report.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/safe_io.h"
#include "wayfind/sensors/visualize.h"

namespace wayfind::apps {
namespace {

namespace fs = std::filesystem;

struct RunArgs {
  std::string scenario = "walk_tour";
  std::string user;
  std::string out = "out/run";
  std::string belt;
  std::string camera, noise;  // empty: the scenario's
  StackArgs stack;
};

sensors::ColorImage GridImage(const stack::DrivabilityGrid& g) {
  // Top view: forward is up, left is left; 4 px a cell.
  static const uint8_t pal[5][3] = {
      {30, 30, 60}, {120, 200, 240}, {250, 220, 60}, {250, 140, 40}, {170, 20, 20}};
  sensors::ColorImage im;
  const int s = 4;
  im.Resize(std::max(1, g.ny * s), std::max(1, g.nx * s));
  for (int i = 0; i < g.nx; ++i) {
    for (int j = 0; j < g.ny; ++j) {
      const auto c = static_cast<int>(g.at(i, j));
      for (int a = 0; a < s; ++a) {
        for (int b = 0; b < s; ++b) {
          const int row = (g.nx - 1 - i) * s + a, col = (g.ny - 1 - j) * s + b;
          for (int k = 0; k < 3; ++k)
            im.rgb[3 * (static_cast<size_t>(row) * im.width + col) + k] = pal[c][k];
        }
      }
    }
  }
  return im;
}

int Run(const RunArgs& a) {
  sim::Scenario sc;
  try {
    sc = sim::LoadScenario(a.scenario);
  } catch (const scenes::SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  try {
    sim::OverrideCamera(sc, a.camera, a.noise);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  LoopOptions opt;
  if (!LoadStackArgs(a.stack, opt.stack)) return 1;
  if (a.user.empty()) {
    opt.user =
        sc.walker.type == sim::WalkerParams::Type::kWheelchair ? User::kWheelchair : User::kGuide;
  } else if (a.user == "guide") {
    opt.user = User::kGuide;
  } else if (a.user == "wheelchair") {
    opt.user = User::kWheelchair;
    if (sc.walker.type != sim::WalkerParams::Type::kWheelchair) {
      std::cerr
          << "error: --user wheelchair needs a wheelchair scenario (walker.type: wheelchair)\n";
      return 2;
    }
  } else {
    std::cerr << "error: --user must be guide or wheelchair\n";
    return 2;
  }
  std::error_code ec;
  // What an earlier run left in a reused --out (its audio, pictures, report) is not this
  // run's: removed first, and only where its summary.json says a run wrote there (a folder
  // of the user's own is never emptied).
  if (fs::is_regular_file(fs::path(a.out) / "summary.json", ec)) {
    for (const char* f : {"audio.wav", "index.html", "summary.json", "feedback.jsonl"}) {
      fs::remove(fs::path(a.out) / f, ec);
    }
    std::vector<fs::path> old_images;
    for (auto it = fs::directory_iterator(fs::path(a.out) / "images", ec);
         !ec && it != fs::directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file() && it->path().extension() == ".png") {
        old_images.push_back(it->path());
      }
    }
    for (const auto& p : old_images) fs::remove(p, ec);
    ec.clear();
  }
  fs::create_directories(fs::path(a.out) / "images", ec);
  if (ec) {
    std::cerr << "error: cannot create " << a.out << ": " << ec.message() << "\n";
    return 3;
  }
  opt.audio = opt.user == User::kGuide;
  std::unique_ptr<feedback::BeltLink> belt;
  if (!OpenBelt(a.belt, 115200, belt)) return 3;
  opt.belt = belt.get();
  std::optional<sensors::AtomicFile> events_file;
  try {
    events_file.emplace((fs::path(a.out) / "feedback.jsonl").string());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  std::ostream& events = events_file->stream();
  // A warning, a danger or a wheelchair stop asks for pictures at the next frame.
  std::string pending;
  bool chair_stopped = false;
  opt.on_command = [&](double t, const feedback::WheelchairCommand& c) {
    ClearProgress();
    std::cout << feedback::CommandLine(t, c) << "\n";
    if (c.stop && !chair_stopped) pending = "wheelchair STOP: " + c.reason;
    chair_stopped = c.stop;
    // The wheelchair's feedback is its commands: one JSON line each, as the guide's messages.
    nlohmann::json j = {{"t", std::round(t * 1000) / 1000},
                        {"kind", "wheelchair"},
                        {"stop", c.stop},
                        {"speed_limit_mps", std::round(c.speed_limit_mps * 100) / 100},
                        {"yaw_rate_radps", std::round(c.yaw_rate_radps * 1000) / 1000},
                        {"reason", c.reason}};
    events << j.dump() << "\n";
  };
  opt.on_message = [&](const feedback::Message& m) {
    ClearProgress();
    std::cout << feedback::ConsoleLine(m) << "\n";
    if (m.priority != feedback::Priority::kInfo) pending = "\"" + m.text + "\"";
    events << feedback::JsonLine(m) << "\n";
  };
  // Key moments: the first frame, each warning, danger and wheelchair stop, stairs near,
  // the stack going blind, and now and then (every 3 s, or a 40th of a long run). At most
  // 80, at least 0.5 s apart (a run of warnings is one moment).
  std::vector<ReportMoment> moments;
  std::vector<FrameStatus> status;
  double last_image_t = -1e9;
  bool was_valid = true;
  const double every_s = std::max(3.0, sc.duration_s / 40);
  LoopResult res;
  const auto expected_frames =
      static_cast<uint64_t>(std::llround(sc.duration_s * sc.camera_rate_hz));
  const auto started = std::chrono::steady_clock::now();
  opt.on_frame = [&](const sensors::RgbdFrame& f, const stack::SceneReport& r,
                     sim::ScenarioRun& run) {
    const double t = run.time_s();
    status.push_back({t, r.valid});
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    PrintProgress(sc.name, 1, 1, status.size(), std::max<uint64_t>(expected_frames, status.size()),
                  wall > 0 ? status.size() / wall : 0);
    std::string why;
    if (t - last_image_t >= every_s) why = "now and then";
    if (r.stairs.found && r.stairs.distance_m < 2.0 && t - last_image_t > 1.0) why = "stairs near";
    if (!pending.empty()) why = pending;
    if (!r.valid && was_valid) why = "cannot see: " + r.status;
    if (moments.empty()) why = "start";
    was_valid = r.valid;
    if (why.empty() || t - last_image_t < 0.5 || moments.size() >= 80) return;
    pending.clear();
    last_image_t = t;
    char name[32];
    std::snprintf(name, sizeof name, "t%06.2f", t);
    const std::string prefix = (fs::path(a.out) / "images" / name).string();
    const sensors::ColorImage& color = run.FrameColor();
    sensors::WriteColorPng(prefix + "_color.png",
                           color.empty() ? sensors::ColorizeDepth(f.depth) : color);
    sensors::WriteColorPng(prefix + "_depth.png", sensors::ColorizeDepth(f.depth));
    if (!r.labels.empty()) {
      sensors::WriteColorPng(prefix + "_labels.png",
                             sensors::ColorizeLabels(r.label_width, r.label_height, r.labels));
    }
    if (!r.grid.cells.empty()) sensors::WriteColorPng(prefix + "_grid.png", GridImage(r.grid));
    if (!r.smoothness_map.upd.empty())
      sensors::WriteColorPng(prefix + "_smooth.png", SmoothnessImage(r.smoothness_map));
    moments.push_back({t, why, name});
  };
  std::cout << "running " << sc.name << " (" << sc.scene.name << ", " << sc.duration_s
            << " s, user " << (opt.user == User::kGuide ? "guide" : "wheelchair") << ")\n";
  try {
    res = RunClosedLoop(sc, opt);
    ClearProgress();
  } catch (const std::exception& e) {
    ClearProgress();
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  try {
    events_file->Commit();
    if (opt.audio) res.audio.Write((fs::path(a.out) / "audio.wav").string());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  int warnings = 0;
  for (const auto& m : res.messages) warnings += m.priority != feedback::Priority::kInfo;
  const double fps = res.wall_s > 0 ? res.frames / res.wall_s : 0;
  nlohmann::json s = {{"scenario", sc.name},
                      {"scene", sc.scene.name},
                      {"user", opt.user == User::kGuide ? "guide" : "wheelchair"},
                      {"method", stack::PlaneMethodName(opt.stack.planes.method)},
                      {"params", a.stack.params.empty() ? "defaults" : a.stack.params},
                      {"frames", res.frames},
                      {"valid_frames", res.valid_frames},
                      {"wall_s", res.wall_s},
                      {"frames_per_s", fps},
                      {"stack_ms_median", res.stack_ms_median},
                      {"messages", res.messages.size()},
                      {"warnings", warnings},
                      {"collisions", res.collisions},
                      {"falls", res.falls},
                      {"goal_reached", res.goal_reached},
                      {"espeak", feedback::AudioTrack::espeak_found()}};
  nlohmann::json ev = nlohmann::json::array();
  for (const auto& e : res.events)
    ev.push_back({{"t", e.t}, {"kind", sim::EventName(e.kind)}, {"what", e.what}});
  s["sim_events"] = ev;
  // The guide's messages judged against the scene's truth (guidance.h).
  std::optional<GuidanceScore> g;
  if (opt.user == User::kGuide) {
    g = ScoreGuidance(sc.scene, res);
    s["guidance"] = GuidanceJson(*g, res, true);
  }
  std::optional<WheelchairScore> chair;
  if (opt.user == User::kWheelchair) {
    chair = ScoreWheelchair(sc.scene, res);
    s["wheelchair"] = WheelchairJson(*chair);
  }
  sensors::WriteFileAtomic((fs::path(a.out) / "summary.json").string(), s.dump(2) + "\n");
  ReportInput report;
  report.title = sc.name;
  report.scene = &sc.scene;
  report.walk = &res;
  report.guidance = g ? &*g : nullptr;
  report.wheelchair = chair ? &*chair : nullptr;
  report.moments = std::move(moments);
  report.status = std::move(status);
  report.out_dir = a.out;
  report.audio = opt.audio;
  report.frames_per_s = fps;
  sensors::WriteFileAtomic((fs::path(a.out) / "index.html").string(), RunReportHtml(report));
  std::cout << "\nsummary: " << res.frames << " frames in " << res.wall_s << " s (" << fps
            << " frames/s, stack median " << res.stack_ms_median << " ms), " << res.messages.size()
            << " messages (" << warnings << " warnings), " << res.collisions << " collisions, "
            << res.falls << " falls, goal " << (res.goal_reached ? "reached" : "not reached")
            << "\n"
            << (g ? "guidance: " + std::to_string(g->hazards.size()) + " hazards in the path, " +
                        std::to_string(g->missed_hazards) + " missed, " +
                        std::to_string(g->late_hazards) + " late; " +
                        std::to_string(g->scored_messages) + " messages judged, " +
                        std::to_string(g->false_alarms) + " false alarms, " +
                        std::to_string(g->wrong_details) + " wrong details, " +
                        std::to_string(g->wrong_side) + " wrong sides, " +
                        std::to_string(g->contradictions) + " contradictions\n"
                  : "")
            << (chair ? "wheelchair: " + std::to_string(chair->command_changes) +
                            " command changes, " + std::to_string(chair->stop_go_stop_fast) +
                            " STOP-go-STOP within 0.5 s; " +
                            std::to_string(chair->bumps_crossed_fast) + " of " +
                            std::to_string(chair->bumps_crossed) + " bumps crossed fast, " +
                            std::to_string(chair->ramps_entered_fast) + " of " +
                            std::to_string(chair->ramps_entered) + " ramps entered fast; " +
                            std::to_string(chair->slow_downs) + " slow-downs, " +
                            std::to_string(chair->false_slow_downs) + " false\n"
                      : "")
            << "report in " << a.out << " (index.html, summary.json, feedback.jsonl"
            << (opt.audio ? ", audio.wav" : "") << ", images/)\n";
  if (opt.audio && !feedback::AudioTrack::espeak_found()) {
    std::cout << "note: espeak-ng not found: the audio track has the beeps only (apt-get install "
                 "espeak-ng)\n";
  }
  return 0;
}

}  // namespace

void RegisterRun(CLI::App& app) {
  static RunArgs args;
  auto* cmd =
      app.add_subcommand("run", "Run a scenario with simulator, stack and feedback in the loop");
  cmd->add_option("SCENARIO", args.scenario, "Scenario file or bundled name (default: the tour)")
      ->capture_default_str();
  cmd->add_option("--user", args.user, "guide or wheelchair (default: from the scenario's walker)");
  cmd->add_option("--out", args.out, "Report folder")->capture_default_str();
  AddCameraOverrideOptions(cmd, args.camera, args.noise);
  AddStackOptions(cmd, args.stack);
  AddBeltOption(cmd, args.belt);
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps
