// Driving advice for a smart wheelchair from the stack's SceneReport and drivability grid:
// a speed limit, a stop before drop-offs, stairs and obstacles that respects the braking
// distance at the current speed, refusal of slopes beyond ADA limits, and steering toward
// free space. Bumps (the voxel stage's and the grid's bump class), ramps (the ramp plane and
// the grid's ramp class) and rough ground in the lane are slow zones: the chair brakes to
// their speed before its front meets them and keeps to it until its rear is past, counted
// by the distance driven since they were seen (the camera loses them under the chair). A
// stop holds at least 0.5 s and lifts only with room to spare, so STOP and go do not
// flicker. A watchdog stops the chair when no valid frame has come for 200 ms. Speeds in m/s,
// yaw rates in rad/s (positive left), distances from the camera along the chair's heading.
#pragma once

#include <string>
#include <vector>

#include "wayfind/stack/report.h"

namespace wayfind::feedback {

struct WheelchairParams {
  double max_speed_mps = 1.0;
  double decel_mps2 = 0.8;  // braking deceleration
  double margin_m = 0.35;   // kept between the chair's front and any hazard
  double front_m = 0.45;    // camera-to-front-of-chair offset: hazards are measured from the camera
  double ramp_speed_mps = 0.4;
  double bump_speed_mps = 0.25;  // over bumps, cables and thresholds
  double rough_speed_mps = 0.5;  // on rough ground
  double chair_length_m = 0.8;   // camera to the rear wheels: a slow zone holds this far past
  double slow_within_m = 3.0;    // slow zones farther than this are not yet acted on
  // Bumps count from this near only: farther, a depth camera's floor noise makes bump-sized
  // blobs (a RealSense's at 2-3 m), and from here braking to bump speed is still easy.
  double bump_within_m = 1.5;
  // A slow zone acts once seen in this many frames, each within zone_confirm_s of the last
  // (a small bump is seen in one frame of three).
  int zone_confirm_frames = 3;
  double zone_confirm_s = 0.3;
  int ramp_cells_min = 3;       // grid ramp cells in the lane, at one distance, that make a ramp
  double max_slope_deg = 4.76;  // ADA 405.2: 1:12
  double watchdog_s = 0.2;
  double reaction_s = 0.1;          // frame age plus the chair's response: travelled before braking
  double lane_half_width_m = 0.45;  // obstacles inside this lane block the way
  /// Against flapping between STOP and go: a hazard missed in a frame or two (or seen 0.3 m
  /// farther) is kept this long, brought nearer by the distance driven.
  double hazard_hold_s = 0.5;
  /// A stop for a hazard lasts at least min_stop_s (half a second: a person hears one change,
  /// not a flicker), and the chair goes again only with go_room_m more than the braking
  /// distance (0.15 m: three times the hazard distance's frame-to-frame noise at 1 m).
  double min_stop_s = 0.5;
  double go_room_m = 0.15;
};

struct WheelchairCommand {
  double speed_limit_mps = 0.0;  // 0 = stop
  double yaw_rate_radps = 0.0;   // steering advice
  bool stop = true;
  std::string reason;  // "ok", "drop-off 1.2 m ahead", "no valid frame", ...
};

/// The reason without its numbers ("drop-off . m ahead"): it changes when the situation does,
/// not with every distance.
std::string ReasonGist(const std::string& reason);
/// One console line for a command: "[  12.30 s] wheelchair: STOP, limit 0.00 m/s: <reason>".
std::string CommandLine(double t, const WheelchairCommand& c);

class WheelchairAdvisor {
 public:
  explicit WheelchairAdvisor(const WheelchairParams& p = {}) : p_(p) {}
  /// A report at time t with the chair moving at `speed_mps`.
  WheelchairCommand Update(double t, const stack::SceneReport& report, double speed_mps);
  /// No report at time t: the watchdog's verdict.
  WheelchairCommand Tick(double t);

 private:
  WheelchairParams p_;
  double last_valid_t_ = -1e9;
  WheelchairCommand last_;
  // The nearest hazard of recent frames (from the camera, as of held_t_), seen at held_seen_t_.
  double held_m_ = 1e9, held_t_ = -1e9, held_seen_t_ = -1e9;
  std::string held_why_;
  std::string last_kind_;  // the hazard the last command named
  bool stopped_for_hazard_ = false;
  double stop_since_ = 0;
  // Slow zones along the distance driven (s_, from the camera), kept until passed.
  struct Zone {
    const char* what;
    double start_s, end_s, speed_mps;
    int seen;   // frames that saw it
    int frame;  // the last of them
    double seen_t;
    double first_at_s, last_at_s;  // where its nearest edge was first and last seen
  };
  double s_ = 0;
  int frame_ = 0;
  std::vector<Zone> zones_;
  void SeeZone(double t, const char* what, double distance_m, double extent_m, double speed_mps);
};

}  // namespace wayfind::feedback
