// wayfind replay: the stack and the feedback on a recorded sequence (TUM layout: ours from
// `wayfind dataset` / `record`, or a public TUM sequence), printing the feedback as it happens.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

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
  std::string audio = "none";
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
  if (a.user != "guide" && a.audio != "none") {
    std::cerr << "error: --audio is for the pedestrian guide (--user guide)\n";
    return 2;
  }
  std::unique_ptr<feedback::AudioOut> audio;
  if (!OpenAudio(a.audio, audio)) return 3;
  // A sound device hears the sequence at its recorded pace; a file takes every sound at
  // its recorded time, so it needs no waiting.
  const bool paced = audio && !feedback::IsAudioFile(a.audio);
  const auto wall0 = std::chrono::steady_clock::now();
  double first_t = -1;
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
      ClearProgress();
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
    PrintProgress(
        a.dir, 1, 1, frames + 1, seq->size(),
        frames /
            std::max(
                1e-9,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count()));
    FeedAttitude(imu, f.stamp_ns, ii, session);
    const double t = f.stamp_ns * 1e-9;
    if (first_t < 0) first_t = t;
    if (paced) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(t - first_t));
    const Session::Output& out = session.Frame(t, f);
    ++frames;
    valid += out.report->valid;
    if (so.wheelchair) {
      if (out.command_changed) {
        ClearProgress();
        std::cout << feedback::CommandLine(t, out.command) << "\n";
      }
    } else {
      feedback::GuideOutput g = out.guide;
      if (belt) belt->Deliver(t, g);
      if (audio) audio->Deliver(t, g);
      for (const auto& m : g.speech) {
        ClearProgress();
        std::cout << feedback::ConsoleLine(m) << "\n";
      }
    }
  }
  ClearProgress();
  if (belt) belt->Off(static_cast<double>(f.stamp_ns) * 1e-9);
  if (audio) {
    try {
      audio->Close();
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 3;
    }
    if (!audio->ok()) std::cout << "audio: " << audio->status() << "\n";
  }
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
  AddAudioOption(cmd, args.audio,
                 "; a device plays the sequence at its recorded pace, a file takes each sound "
                 "at its recorded time");
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps
