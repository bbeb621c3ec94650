// The closed loop: simulator -> stack -> feedback -> a simulated user or the wheelchair
// advisor -> the walker. Used by `wayfind run` and the scenario tests.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "session.h"
#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sinks.h"
#include "wayfind/feedback/wheelchair.h"
#include "wayfind/sim/scenario.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {

enum class User { kGuide, kWheelchair };

struct Fault {
  enum class Kind { kCameraSilent, kZeroFrames, kBadValues, kImuGone };
  Kind kind = Kind::kCameraSilent;
  double from_s = 0, to_s = 0;
};

struct LoopOptions {
  User user = User::kGuide;
  /// The stack's parameters; camera.height_m 0 takes the scenario walker's camera height.
  stack::StackParams stack;
  std::vector<Fault> faults;
  bool audio = false;  // mix beeps (and speech when espeak-ng is there) into `audio`
  feedback::BeltLink* belt = nullptr;  // the guide's belt patterns go here, if anywhere
  std::function<void(const feedback::Message&)> on_message;
  /// The wheelchair advisor's command, each time its stop, limit or reason changes.
  std::function<void(double t, const feedback::WheelchairCommand&)> on_command;
  /// Render colour in every frame (the stack's colour floor reads it). Without it frames
  /// carry none, and on_frame gets a frame's colour from run.FrameColor().
  bool color = false;
  /// Called for every processed frame with the frame, the report and the run (its clean
  /// view, and FrameColor).
  std::function<void(const sensors::RgbdFrame&, const stack::SceneReport&, sim::ScenarioRun&)>
      on_frame;
};

struct CommandSample {
  double t;
  double speed_limit;
  bool stop;
  std::string reason;
};

/// The walker's body in the world frame W at one frame: position and heading (yaw about +z).
struct PoseSample {
  double t = 0;
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
};

struct LoopResult {
  std::vector<sim::SimEvent> events;
  std::vector<feedback::Message> messages;
  std::vector<Eigen::Vector3d> message_positions_W;  // the walker's body when each was said
  std::vector<double> message_yaws_rad;              // and its heading
  std::vector<PoseSample> trajectory;                // the walker's body at every frame
  std::vector<double> message_cut_t;    // when each was cut short by a more urgent one; < 0 not
  std::vector<CommandSample> commands;  // wheelchair advice per frame (and watchdog ticks)
  int frames = 0;
  int valid_frames = 0;
  double wall_s = 0;
  double stack_ms_median = 0;
  bool goal_reached = false;
  int collisions = 0, falls = 0;
  feedback::AudioTrack audio;
  Eigen::Vector3d final_position_W = Eigen::Vector3d::Zero();
};

LoopResult RunClosedLoop(const sim::Scenario& scenario, const LoopOptions& options);

}  // namespace wayfind::apps
