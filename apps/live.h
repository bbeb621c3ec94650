// Live sessions: a real (or recorded) camera and attitude sensor -> stack -> feedback, on the
// host's clock. Used by `wayfind live` and `wayfind record`; links no simulator.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "session.h"
#include "wayfind/feedback/audio_out.h"
#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sinks.h"
#include "wayfind/feedback/wheelchair.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/sources.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {

struct LiveOptions {
  stack::StackParams stack;              // camera.height_m is set from camera_height_m below
  bool wheelchair = false;               // the wheelchair advisor instead of the pedestrian guide
  bool run_stack = true;                 // false: acquisition only (`wayfind record`)
  double chair_speed_mps = 0.5;          // the chair's speed assumed for braking distances
  double camera_height_m = 0;            // expected camera height above the floor (0 = any)
  double poll_s = 0.02;                  // longest wait for a frame before the watchdog is asked
  double imu_max_age_s = 0.5;            // an attitude sample older than this is no attitude
  int64_t max_frames = -1;               // stop after this many frames (-1 = no limit)
  double max_duration_s = -1;            // stop after this long (-1 = no limit)
  sensors::TumWriter* record = nullptr;  // where to write what was seen, if anywhere
  feedback::BeltLink* belt = nullptr;    // the guide's belt patterns go here, if anywhere
  feedback::AudioOut* audio = nullptr;   // the guide's speech and beeps go here, if anywhere
  const std::atomic<bool>* stop = nullptr;        // set from a signal handler to end the session
  std::function<void(const std::string&)> print;  // console lines as they happen
};

struct LiveCommand {
  double t;
  double speed_limit_mps;
  bool stop;
  std::string reason;
};

struct LiveResult {
  int64_t frames = 0, valid_frames = 0, imu_samples = 0;
  int64_t camera_timeouts = 0;  // polls that found no frame
  std::vector<feedback::Message> messages;
  std::vector<LiveCommand> commands;  // every change of the wheelchair's command
  double stack_ms_median = 0;
  double wall_s = 0;
  std::string ended;  // why the session ended
};

/// Runs until the camera stream ends, a limit is reached or `stop` is set. `imu` may be null.
LiveResult RunLive(sensors::RgbdSource& camera, sensors::ImuSource* imu, const LiveOptions& opt);

}  // namespace wayfind::apps
