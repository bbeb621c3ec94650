// wayfind noise-stats: how real a depth frame's noise, holes and edges are, measured the same
// way on a rendered frame and a real one (sensors/depth_stats.h), so the two compare.
#include <iostream>

#include "commands.h"
#include "wayfind/sensors/depth_stats.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"

namespace wayfind::apps {
namespace {

struct NoiseStatsArgs {
  std::string depth;
  std::string intrinsics = "kinect1";
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double depth_per_metre = 0;  // 0: the camera.yaml's depth_scale, else 1000
  double baseline = 0.075;
  int patch = 32;
  bool json = false;
};

int Run(const NoiseStatsArgs& a) {
  sensors::Intrinsics k;
  double yaml_scale = 1000;
  sensors::RgbdFrame frame;
  try {
    if (a.fx > 0) {
      const sensors::DepthImage d = sensors::ReadDepthPng(a.depth);
      k.width = d.width;
      k.height = d.height;
      k.fx = a.fx;
      k.fy = a.fy > 0 ? a.fy : a.fx;
      k.cx = a.cx > 0 ? a.cx : 0.5 * (d.width - 1);
      k.cy = a.cy > 0 ? a.cy : 0.5 * (d.height - 1);
    } else if (a.intrinsics == "kinect1") {
      k = sensors::Intrinsics::KinectV1();
    } else if (a.intrinsics == "kinect2") {
      k = sensors::Intrinsics::KinectV2();
    } else {
      k = sensors::ReadCameraYaml(a.intrinsics, &yaml_scale);
    }
    const double per_metre = a.depth_per_metre > 0 ? a.depth_per_metre : yaml_scale;
    frame = sensors::ReadRealFrame(a.depth, per_metre, k, "");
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
  cmd->add_option("DEPTH", args.depth, "16-bit depth PNG")->required();
  cmd->add_option("--intrinsics", args.intrinsics, "kinect1, kinect2 or a camera.yaml")
      ->capture_default_str();
  cmd->add_option("--fx", args.fx, "Focal length (px), instead of --intrinsics")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--fy", args.fy, "Focal length y (px); default fx")->check(CLI::PositiveNumber);
  cmd->add_option("--cx", args.cx, "Principal point x (px); default the centre");
  cmd->add_option("--cy", args.cy, "Principal point y (px); default the centre");
  cmd->add_option("--depth-per-metre", args.depth_per_metre,
                  "Depth PNG units per metre (default: the camera.yaml's, else 1000)")
      ->check(CLI::PositiveNumber);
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
