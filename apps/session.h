// One session of the stack and the feedback, whatever the source: `run` (on the simulator's
// clock), `live` (the host's), `replay` and `eval` (the recording's stamps). Times t are
// seconds on the session's clock.
//
// Attitude pairing, the one rule: a frame at t takes the newest attitude sample that has
// arrived by t (within 1 us), if it arrived no more than imu_max_age_s before t. Once a sample with
// a fused attitude (roll, pitch) has arrived, samples without one (a JY-901's raw accelerometer
// packets) are not used; from a source that never gives one (a Kinect's accelerometer in a
// TUM sequence) the accelerometer's tilt is used.
//
// Wheelchair commands: a command is news (command_changed) when its stop flag or the gist of
// its reason changes; numbers inside the reason do not count.
#pragma once

#include <optional>
#include <vector>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/wheelchair.h"
#include "wayfind/sensors/frames.h"
#include "wayfind/stack/stack.h"

namespace wayfind::apps {

struct SessionOptions {
  stack::StackParams stack;
  bool wheelchair = false;     // the wheelchair advisor instead of the pedestrian guide
  double imu_max_age_s = 0.5;  // an older attitude sample is no attitude
  bool use_attitude = true;    // false: gravity always from the floor
};

class Session {
 public:
  explicit Session(const SessionOptions& o);

  /// An attitude sample that arrived at t; false when the rule above does not use it.
  bool AddAttitude(double t, const sensors::ImuSample& s);
  /// The attitude sensor failed: the last sample no longer counts.
  void LoseAttitude();
  /// The sample a frame at t is paired with (the rule above), or none.
  std::optional<sensors::ImuSample> AttitudeFor(double t) const;
  /// Seconds since the last usable attitude sample arrived (infinity: none yet).
  double AttitudeAge(double t) const;

  struct Output {
    const stack::SceneReport* report = nullptr;  // this frame's; null on a tick
    feedback::GuideOutput guide;                 // the guide's speech, beeps and belt
    feedback::WheelchairCommand command;         // the advisor's
    bool command_changed = false;                // news by the rule above
  };
  /// A frame at t: the stack with the paired attitude, then the guide or the advisor
  /// (`chair_speed_mps` is the chair's speed for braking distances).
  const Output& Frame(double t, const sensors::RgbdFrame& f, double chair_speed_mps = 0.5);
  /// No frame at t: the watchdog ("Sensor lost", STOP).
  const Output& Tick(double t);

  const SessionOptions& options() const { return o_; }

 private:
  void Advise(const feedback::WheelchairCommand& c);

  SessionOptions o_;
  stack::Stack stack_;
  feedback::Guide guide_;
  feedback::WheelchairAdvisor advisor_;
  std::optional<sensors::ImuSample> attitude_;
  double attitude_t_ = 0;
  bool fused_seen_ = false;
  bool said_any_ = false;
  feedback::WheelchairCommand said_;
  Output out_;
};

/// Recorded attitude samples (in stamp order) up to a frame's stamp (+1 us) into `session`,
/// each arriving at its stamp; `next` is the first not yet given.
void FeedAttitude(const std::vector<sensors::ImuSample>& samples, sensors::TimestampNs frame_ns,
                  size_t& next, Session& session);

}  // namespace wayfind::apps
