// wayfind noise-stats: how real a depth frame's noise, holes and edges are, measured the same
// way on a rendered frame and a real one (sensors/depth_stats.h), so the two compare.
#include <iostream>

#include "commands.h"
#include "wayfind/sensors/depth_stats.h"

namespace wayfind::apps {
namespace {

struct NoiseStatsArgs {
  DepthFileArgs file;
  double baseline = 0.075;
  int patch = 32;
  bool json = false;
};

int Run(const NoiseStatsArgs& a) {
  sensors::RgbdFrame frame;
  try {
    frame = ReadDepthFile(a.file);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  sensors::DepthStatsOptions o;
  o.patch_px = a.patch;
  o.baseline_m = a.baseline;
  const sensors::DepthStats s = sensors::MeasureDepthStats(frame.depth, frame.intrinsics, o);
  std::cout << (a.json ? sensors::DepthStatsJson(s) + "\n" : sensors::DepthStatsText(s));
  return 0;
}

}  // namespace

void RegisterNoiseStats(CLI::App& app) {
  static NoiseStatsArgs args;
  auto* cmd = app.add_subcommand(
      "noise-stats",
      "Measure a depth frame's residual noise correlation, floor reach by range, dead bands, "
      "shadow gaps, edge dropouts, mixed pixels and edge wander (the same on rendered and "
      "real frames)");
  AddDepthFileOptions(cmd, args.file);
  cmd->add_option("--baseline", args.baseline,
                  "Projector (or second imager) baseline in metres, for the shadow's width")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  cmd->add_option("--patch", args.patch, "Residual patch size in pixels (multiple of 8)")
      ->check(CLI::Range(8, 256))
      ->capture_default_str();
  cmd->add_flag("--json", args.json, "Print one JSON object");
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps
