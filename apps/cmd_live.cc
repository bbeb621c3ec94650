// wayfind live / wayfind record: a real camera (OpenNI2 device or .oni recording, or a recorded
// TUM folder) and a JY-901 attitude sensor, through the stack and the feedback (live), or
// written to disk in the dataset layout (record, or live --record).
#include <csignal>
#include <filesystem>
#include <iostream>

#include "commands.h"
#include "live.h"
#include "wayfind/sensors/jy901_serial.h"
#include "wayfind/sensors/oni_file.h"
#include "wayfind/sensors/openni2.h"

namespace wayfind::apps {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop.store(true); }

struct LiveArgs {
  std::string camera = "openni";
  std::string imu = "none";
  int baud = 9600;
  std::string user = "guide";
  std::string record;
  std::string record_oni;
  int64_t frames = -1;
  double duration = -1;
  double camera_height = 0;
  double chair_speed = 0.5;
  bool no_color = false;
  std::string belt;
  int belt_baud = 115200;
  std::string audio = "default";
  StackArgs stack;
};

std::unique_ptr<sensors::RgbdSource> OpenCamera(const LiveArgs& a) {
  if (fs::is_directory(a.camera)) {
    if (!a.record_oni.empty()) throw std::runtime_error("--record-oni needs an OpenNI2 camera");
    return std::make_unique<sensors::TumSequence>(a.camera);
  }
  if (a.camera.size() > 4 && a.camera.compare(a.camera.size() - 4, 4, ".oni") == 0) {
    if (!a.record_oni.empty())
      throw std::runtime_error("--record-oni records a camera; " + a.camera +
                               " is a recording already (--record DIR writes a TUM folder)");
    sensors::OniFileOptions o;
    o.path = a.camera;
    o.color = !a.no_color;
    o.paced = true;  // as the camera delivered it
    return sensors::OpenOniFile(o);
  }
  sensors::OpenNi2Options o;
  o.uri = a.camera;
  o.color = !a.no_color;
  o.record_oni = a.record_oni;
  return sensors::OpenOpenNi2(o);
}

int Run(const LiveArgs& a, bool record_only) {
  if (a.user != "guide" && a.user != "wheelchair") {
    std::cerr << "error: --user must be guide or wheelchair\n";
    return 2;
  }
  if (record_only && a.record.empty()) {
    std::cerr << "error: --out is required\n";
    return 2;
  }
  stack::StackParams params;
  if (!LoadStackArgs(a.stack, params)) return 1;
  std::unique_ptr<sensors::RgbdSource> camera;
  try {
    camera = OpenCamera(a);
  } catch (const std::exception& e) {
    std::cerr << "error: camera: " << e.what() << "\n";
    return 3;
  }
  std::unique_ptr<sensors::Jy901Serial> imu;
  if (a.imu != "none") {
    try {
      imu = std::make_unique<sensors::Jy901Serial>(a.imu, a.baud);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 3;
    }
  }
  if (a.user != "guide" && a.audio != "default" && a.audio != "none") {
    std::cerr << "error: --audio is for the pedestrian guide (--user guide)\n";
    return 2;
  }
  if (!a.belt.empty() && a.user != "guide") {
    std::cerr << "error: --belt is for the pedestrian guide (--user guide)\n";
    return 2;
  }
  std::unique_ptr<feedback::BeltLink> belt;
  if (!OpenBelt(a.belt, a.belt_baud, belt)) return 3;
  std::unique_ptr<feedback::AudioOut> audio;
  if (!record_only && a.user == "guide" && !OpenAudio(a.audio, audio)) return 3;
  std::cout << "camera: " << camera->description() << "\n"
            << "attitude: " << (imu ? imu->description() : "none (tilt from the floor plane)")
            << "\n";
  std::unique_ptr<sensors::TumWriter> writer;
  if (!a.record.empty()) {
    try {
      writer = std::make_unique<sensors::TumWriter>(a.record, camera->intrinsics(),
                                                    camera->description());
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  LiveOptions o;
  o.stack = params;
  o.wheelchair = a.user == "wheelchair";
  o.run_stack = !record_only;
  o.chair_speed_mps = a.chair_speed;
  o.camera_height_m = a.camera_height;
  o.max_frames = a.frames;
  o.max_duration_s = a.duration;
  o.record = writer.get();
  o.belt = belt.get();
  o.audio = audio.get();
  o.stop = &g_stop;
  o.print = [](const std::string& s) { std::cout << s << std::endl; };
  g_stop = false;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  LiveResult r;
  int code = 0;
  try {
    r = RunLive(*camera, imu.get(), o);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    code = 3;  // what was recorded so far is still closed below
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  camera.reset();  // finishes an .oni recording
  if (audio) {
    try {
      audio->Close();  // lets the last sentence end
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 3;
    }
  }
  if (writer) {
    try {
      writer->Close();
      std::cout << "recorded " << writer->frames() << " frames and " << writer->imu_samples()
                << " attitude samples to " << a.record << "\n";
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      code = 1;
    }
  }
  if (code != 0) return code;
  std::cout << r.frames << " frames in " << r.wall_s << " s";
  if (!record_only)
    std::cout << " (" << r.valid_frames << " the stack could see, stack median "
              << r.stack_ms_median << " ms)";
  std::cout << ", " << r.imu_samples << " attitude samples; " << r.ended << "\n";
  return r.frames > 0 ? 0 : 3;
}

void AddSourceOptions(CLI::App* cmd, LiveArgs& args) {
  cmd->add_option("--camera", args.camera,
                  "openni (the first OpenNI2 device), a device URI, Dummy (OpenNI2's test "
                  "device), a FILE.oni recording, or a recorded folder (TUM layout)")
      ->capture_default_str();
  cmd->add_option("--imu", args.imu,
                  "JY-901 serial device (e.g. /dev/ttyUSB0), a byte file, or none")
      ->capture_default_str();
  cmd->add_option("--baud", args.baud, "Serial baud rate of the attitude sensor")
      ->capture_default_str();
  cmd->add_option("--frames", args.frames, "Stop after this many frames (1 or more)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--duration", args.duration, "Stop after this many seconds (above 0)")
      ->check(FiniteRange(1e-3, 1e9));
  cmd->add_option("--record-oni", args.record_oni, "Also write an OpenNI2 .oni recording");
  cmd->add_flag("--no-color", args.no_color, "Depth only");
}

}  // namespace

void RegisterLive(CLI::App& app) {
  static LiveArgs live;
  auto* cmd = app.add_subcommand(
      "live", "Guide a pedestrian or advise a wheelchair from a real camera and attitude sensor");
  AddSourceOptions(cmd, live);
  cmd->add_option("--user", live.user, "guide or wheelchair")->capture_default_str();
  cmd->add_option("--record", live.record, "Also write what was seen to this folder");
  AddBeltOption(cmd, live.belt);
  AddAudioOption(cmd, live.audio, " (the pedestrian guide; the wheelchair has none)");
  cmd->add_option("--belt-baud", live.belt_baud, "Serial baud rate of the belt")
      ->capture_default_str();
  cmd->add_option("--camera-height", live.camera_height,
                  "Expected camera height above the floor (m)");
  cmd->add_option("--chair-speed", live.chair_speed,
                  "The chair's speed for braking distances (m/s)")
      ->capture_default_str();
  AddStackOptions(cmd, live.stack);
  cmd->callback([] { SetExitCode(Run(live, false)); });

  static LiveArgs rec;
  auto* rcmd = app.add_subcommand(
      "record", "Write what a live camera and attitude sensor deliver, in the dataset layout");
  AddSourceOptions(rcmd, rec);
  rcmd->add_option("--out", rec.record, "Output folder (TUM layout, as `wayfind dataset`)")
      ->required();
  rcmd->callback([] { SetExitCode(Run(rec, true)); });
}

}  // namespace wayfind::apps
