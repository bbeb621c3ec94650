// The guidance score: what the guide said in a closed-loop walk, checked against the scene's
// truth. For every hazard in the walker's path (stairs with their count and direction, ramps
// with their slope, drop-offs, obstacles of 10 cm or more, bumps) whether and when it was told,
// and for every message whether it was true: the right kind, count, direction, distance and,
// past an obstacle, the side with the room. Doorways and junctions carry no truth yet and are
// not scored; nor is the way (Table I, "Available way is ...").
//
// Frames: the scene's world frame W (x forward, y left, z up, metres); "ahead", "left" and
// distances are in the walker's body frame at the moment a message was said (x forward along
// its heading, y left, origin on the ground under the body).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "loop.h"
#include "wayfind/feedback/wheelchair.h"
#include "wayfind/scenes/scene.h"

namespace wayfind::apps {

struct GuidanceTolerances {
  // A spoken distance is true when the hazard's nearest point lies within its interval
  // (feedback::SpokenInterval) widened by this much either side.
  double distance_m = 0.5;
  double slope_deg = 2.0;  // a ramp's slope said within this of the truth
  // A claim is about something ahead: nearest point in front of the body (x > -0.3 m) and
  // within this lateral distance.
  double lateral_m = 1.5;
  // Stairs and ramps are in the path when the walker comes this near with them in front,
  // drop-offs this near (the guide warns at 2.5 m); obstacles when they stood in its lane
  // (body half-width) within lane_ahead_m and it then passes within reach_obstacle_m; bumps
  // when they stood in its lane within bump_lane_ahead_m.
  double approach_m = 2.0;
  double approach_dropoff_m = 2.5;
  double body_half_width_m = 0.3;
  double lane_ahead_m = 2.0;
  double bump_lane_ahead_m = 1.0;
  double lane_hold_s = 0.2;  // ... for this long running (not swept past in a turn)
  // A message of the right kind whose distance is off by up to this much more is about that
  // hazard ("wrong"); beyond it, about nothing ("false_alarm").
  double wrong_distance_m = 1.5;
  // Reached: the body this near (stairs, ramps, bumps: stepping onto; drop-offs: at the edge;
  // obstacles: beside it).
  double reach_m = 0.3;
  double reach_obstacle_m = 0.6;
  double obstacle_min_height_m = 0.10;  // lower ones are bumps to be told, not obstacles
  double lead_s = 1.5;                  // a hazard told later than this before it is reached
  double pass_gap_m = 0.6;              // room a walker needs beside an obstacle
  double words_per_min = feedback::kSpeechWordsPerMin;  // for speech durations
};

struct HazardScore {
  std::string kind;  // "stairs", "ramp", "dropoff", "obstacle", "bump"
  std::string what;  // e.g. "stairs down, 5 steps"
  int truth_index = 0;
  bool reached = false;
  double t_reached = -1;    // or of the nearest approach when never reached
  double t_announced = -1;  // first message about it; < 0 never
  double lead_s = 0;        // t_reached - t_announced, when both exist
  bool missed = false;      // in the path and never told before it was reached
  // Reached under lead_s + 0.5 s after the walk began: no timely word was possible, so it
  // counts as neither missed nor late.
  bool at_start = false;
  bool late = false;  // told, but less than lead_s before it was reached
  int messages = 0;
  int contradictions = 0;
};

struct MessageVerdict {
  size_t message = 0;   // index into LoopResult::messages
  std::string verdict;  // "true", "wrong", "false_alarm", "not_scored"
  std::string why;      // what was wrong, for "wrong" and "false_alarm"
  int hazard = -1;      // index into GuidanceScore::hazards when it is about one
};

struct GuidanceScore {
  std::vector<HazardScore> hazards;  // those in the walker's path only
  std::vector<MessageVerdict> verdicts;
  int scored_messages = 0, true_messages = 0;
  int false_alarms = 0;    // about nothing of that kind near where it says
  int wrong_details = 0;   // the right hazard, a wrong count, direction, distance or slope
  int wrong_side = 0;      // past an obstacle, a side without the room while the other had it
  int missed_hazards = 0;  // in the path, never told before reaching it
  int late_hazards = 0;    // told under lead_s before reaching it
  int at_start = 0;        // reached too soon after the start to be scored
  // For one hazard: a count, direction or side flipping, a distance growing on approach, a
  // drop-off said of stairs already told.
  int contradictions = 0;
  // Time with two or more sentences at once (a sentence cut short by a danger ends there).
  double overlapping_speech_s = 0;
  double lead_time_s_min = -1;  // over the hazards reached and told; < 0 none
  double minutes = 0;
  double false_alarms_per_min = 0;
};

/// The wheelchair advisor over a walk (LoopResult::commands, one per frame): its steadiness,
/// how fast the chair crossed the scene's bumps and entered its ramps, and its slow-downs
/// for nothing.
struct WheelchairScore {
  int command_changes = 0;    // stop <-> go, or the reason changing
  double changes_per_s = 0;   // over the walk
  int stop_go_stop_fast = 0;  // STOP -> go -> STOP within 0.5 s
  double seconds = 0;
  // Bumps in the chair's path that it reached, and ramps it drove onto; "fast": at more than
  // the advisor's bump or ramp speed + 0.05 m/s (the chair's speed over the 0.3 s about).
  int bumps_crossed = 0, bumps_crossed_fast = 0;
  int ramps_entered = 0, ramps_entered_fast = 0;
  double bump_speed_max_mps = 0, ramp_entry_speed_max_mps = 0;
  // Slow-downs ("slow: bump ...", "slow: ramp ...", "slow: rough ground ..."), and those
  // with nothing of that kind within 3.5 m ahead and 1 m either side of the chair's axis.
  int slow_downs = 0, false_slow_downs = 0;
};
WheelchairScore ScoreWheelchair(const scenes::Scene& scene, const LoopResult& walk,
                                const feedback::WheelchairParams& advisor = {});
nlohmann::json WheelchairJson(const WheelchairScore& w);

/// The walk's pose sample nearest time t (trajectory in time order, not empty).
const PoseSample& PoseAt(const std::vector<PoseSample>& trajectory, double t);
/// The walker's speed over the 0.3 s about t (m/s, along the ground, climb included).
double SpeedAt(const std::vector<PoseSample>& trajectory, double t);

/// Each hazard of the scene's truth as drawn on a map: its kind ("stairs", "ramp",
/// "dropoff", "obstacle", "bump"), a description and its footprint in W (a person walking:
/// where it starts).
struct HazardOutline {
  std::string kind, what;
  std::vector<std::vector<Eigen::Vector2d>> parts;
  bool moving = false;
};
std::vector<HazardOutline> HazardOutlines(const scenes::Scene& scene);

GuidanceScore ScoreGuidance(const scenes::Scene& scene, const LoopResult& walk,
                            const GuidanceTolerances& tol = {});

/// The totals (and with `detail`, the hazards and every judged message with its text).
nlohmann::json GuidanceJson(const GuidanceScore& s, const LoopResult& walk, bool detail);

}  // namespace wayfind::apps
