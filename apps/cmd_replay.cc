// wayfind replay: the stack and the feedback on a recorded sequence (TUM layout: ours from
// `wayfind dataset` / `record`, or a public TUM sequence), printing the feedback as it happens.
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "eval.h"
#include "session.h"
#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sinks.h"
#include "wayfind/feedback/wheelchair.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {
namespace {

struct ReplayArgs {
  std::string dir;
  std::string user = "guide";
  std::string intrinsics;
  double camera_height = 0;
  bool no_imu = false;
  std::string belt;
  StackArgs stack;
  std::string depth_format = "depth";
};

int Run(const ReplayArgs& a) {
  std::unique_ptr<sensors::TumSequence> seq;
  try {
    std::optional<sensors::Intrinsics> k;
    if (!a.intrinsics.empty()) k = sensors::ReadCameraYaml(a.intrinsics);
    seq = std::make_unique<sensors::TumSequence>(a.dir, k);
    seq->set_depth_format(sensors::DepthFormatFromName(a.depth_format));
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (a.user != "guide" && a.user != "wheelchair") {
    std::cerr << "error: --user must be guide or wheelchair\n";
    return 2;
  }
  std::unique_ptr<feedback::BeltLink> belt;
  if (!OpenBelt(a.belt, 115200, belt)) return 3;
  SessionOptions so;
  if (!LoadStackArgs(a.stack, so.stack)) return 1;
  // A recorded scenario knows the camera's height (as eval uses it); otherwise the stack
  // measures it.
  const auto scenario = std::filesystem::path(a.dir) / "scenario.yaml";
  so.stack.camera.height_m = a.camera_height > 0 ? a.camera_height
                             : std::filesystem::exists(scenario)
                                 ? eval::ScenarioCameraHeight(scenario.string())
                                 : 0;
  so.wheelchair = a.user == "wheelchair";
  so.use_attitude = !a.no_imu;
  Session session(so);
  const auto& imu = seq->imu_samples();
  size_t ii = 0;
  sensors::RgbdFrame f;
  int frames = 0, valid = 0;
  while (true) {
    try {
      if (!seq->Next(f)) break;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    FeedAttitude(imu, f.stamp_ns, ii, session);
    const double t = f.stamp_ns * 1e-9;
    const Session::Output& out = session.Frame(t, f);
    ++frames;
    valid += out.report->valid;
    if (so.wheelchair) {
      if (out.command_changed) std::cout << feedback::CommandLine(t, out.command) << "\n";
    } else {
      feedback::GuideOutput g = out.guide;
      if (belt) belt->Deliver(t, g);
      for (const auto& m : g.speech) std::cout << feedback::ConsoleLine(m) << "\n";
    }
  }
  if (belt) belt->Off(static_cast<double>(f.stamp_ns) * 1e-9);
  std::cout << "replayed " << frames << " frames of " << a.dir << " (" << valid
            << " the stack could see)\n";
  return frames > 0 ? 0 : 1;
}

}  // namespace

void RegisterReplay(CLI::App& app) {
  static ReplayArgs args;
  auto* cmd = app.add_subcommand(
      "replay", "Run the stack and the feedback on a recorded sequence (TUM layout)");
  cmd->add_option("DIR", args.dir, "Sequence folder (associations.txt or depth.txt)")->required();
  cmd->add_option("--user", args.user, "guide or wheelchair")->capture_default_str();
  cmd->add_option("--intrinsics", args.intrinsics, "camera.yaml when the folder has none");
  cmd->add_option("--camera-height", args.camera_height,
                  "Expected camera height above the floor (m)");
  cmd->add_flag("--no-imu", args.no_imu, "Ignore recorded attitude");
  AddStackOptions(cmd, args.stack);
  AddDepthFormatOption(cmd, args.depth_format);
  AddBeltOption(cmd, args.belt);
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps
