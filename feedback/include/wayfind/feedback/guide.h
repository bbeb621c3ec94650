// Guidance for a blind pedestrian from the stack's SceneReport: spoken messages (the NAVI
// paper's Table I, plus stairs, ramps, drop-offs, walls and sensor loss), stereo beeps (Table
// II, sound_map.h) and the guide paper's 7-motor belt. Messages are rate limited: one repeats
// only when the situation changes or after a hold time. One voice speaks: a sentence waits for
// the one being said, a more urgent one cuts it short, and a stale one is dropped.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wayfind/feedback/sound_map.h"
#include "wayfind/stack/report.h"

namespace wayfind::feedback {

enum class Priority { kInfo = 0, kWarning = 1, kDanger = 2 };

/// What a message is about. Each kind has its own repetition slot in the guide.
enum class MessageKind : uint8_t {
  kPath,      // the free directions (Table I)
  kObstacle,  // an obstacle in front and the way around it (Table I)
  kStairs,
  kRamp,
  kDropoff,
  kWall,
  kSensor,  // cannot see, sensor lost, sensor back
  kBump,
  kRough,   // rough ground (grass, gravel) ahead or beside the way
  kLayout,  // the way beyond what the depth sees (colour floor): a junction, the corridor going on
  kOther,
};
inline constexpr int kMessageKinds = 11;
/// "path", "obstacle", "stairs", "ramp", "dropoff", "wall", "sensor", "bump", "rough",
/// "layout", "other".
const char* MessageKindName(MessageKind k);

/// What a message asks of the user; the simulated user acts on this, never on the text.
enum class Action : uint8_t {
  kNone,   // news: a ramp, the way that is free, the sensor back
  kStop,   // danger: a drop-off, the sensor lost
  kNoWay,  // "there's no way": stop and turn back
  kGoStraight,
  kStepLeft,
  kStepRight,
  kTurnLeft,
  kTurnRight,
  kStepOver,    // a bump in the way
  kStairsUp,    // stairs going up ahead
  kStairsDown,  // stairs going down ahead: take them carefully
};
const char* ActionName(Action a);

/// What a message claims, for checking it against the scene's truth (guidance score).
struct Claim {
  double distance_m = -1.0;  // the report's distance (spoken rounded, Metres()); < 0 none
  int steps = 0;             // stairs: the count said
  int vertical = 0;          // stairs and ramps: +1 going up, -1 going down, 0 not said
  double slope_deg = 0.0;    // ramps: the slope said (rounded to whole degrees)
  int side = 0;  // rough ground, junctions: +1 on the left, -1 on the right, 2 both, 0 ahead
};

struct Message {
  double t = 0.0;
  Priority priority = Priority::kInfo;
  MessageKind kind = MessageKind::kOther;
  std::string text;  // what is spoken
  Action action = Action::kNone;
  Claim claim;
};

/// espeak-ng's speaking rate in words a minute, as AudioTrack and the speech queue use it.
inline constexpr double kSpeechWordsPerMin = 170.0;
/// Seconds it takes to say `text` at `words_per_min`, with a short pause after.
double SpeechSeconds(const std::string& text, double words_per_min = kSpeechWordsPerMin);

/// The interval of true distances a spoken distance stands for: "less than 1 metre" is
/// [0, 1), "1.5 metres" [1.25, 1.75) (Metres rounds to half metres).
std::pair<double, double> SpokenInterval(double distance_m);

/// The 7-motor belt (guide paper): motor 0 far left (-90 deg... sign: left is positive
/// bearing), motor 3 ahead, motor 6 far right. Each motor covers about 25.7 deg. Intensity
/// 0..1 and pulse rate grow as the nearest thing in that sector comes closer (docs/belt.md).
struct BeltPattern {
  std::array<double, 7> intensity{};  // 0 = off
  std::array<double, 7> pulse_hz{};   // 0 = steady / off
};
/// Motor index for a bearing (radians, positive left); nullopt beyond +-90 deg.
std::optional<int> MotorForBearing(double bearing_rad);
/// Pattern for things at (bearing, distance): closer is stronger and faster; beyond 3 m off.
BeltPattern BeltFor(const std::vector<std::pair<double, double>>& bearing_distance);

struct GuideParams {
  double hold_s = 4.0;            // a message repeats only after this, if nothing changed
  double sensor_timeout_s = 0.5;  // "Sensor lost" after this long without a valid report
  double stairs_warn_m = 3.0;     // announce stairs within this distance
  double dropoff_warn_m = 2.5;
  // A drop-off onto level ground no deeper than this (a kerb; ADA's tallest riser is
  // 0.178 m) is a step down: told as a warning once seen this many reports running, not as a
  // danger. Deeper, or onto ground not seen level, is a danger.
  double step_down_max_m = 0.2;
  int step_down_confirm_frames = 3;
  // At or on a flight going down (stairs down told near), a drop-off no deeper than the
  // flight (its steps times its riser, plus this margin; or unseen), within 1.5 m or short of
  // where the flight was told to end (plus 0.5 m), is the flight, not told; off_stairs_s after
  // the last of these or of the stairs the walker is taken to be off the flight.
  double step_drop_margin_m = 0.15;
  double off_stairs_s = 2.0;
  // An obstacle in the way is told within this: NAVI's 2 m safety distance leaves a walker
  // at 1.4 m/s 1.0 s before it is beside it (0.6 m); 2.8 m leaves 1.5 s.
  double obstacle_warn_m = 2.8;
  // ... and is in the way when it reaches within this of the walker's line: half a body
  // (0.3 m) and 5 cm to spare. The jambs of an ADA doorway (0.815 m clear, 0.41 m from its
  // middle), measured 2-4 cm in by the depth noise at 3 m, are not in the way of one walking
  // through its middle.
  double front_half_width_m = 0.35;
  // Room a walker needs beside an obstacle to step past it (shoulder width and a margin).
  double pass_gap_m = 0.6;
  // The way (Table I) is told once the same sentence comes this many reports running: the
  // advice does not swap with one noisy frame.
  int path_confirm_frames = 3;
  // Stairs are told once seen this many reports running, one way: one frame of stairs is
  // now and then a person's legs or a wall's foot.
  int stairs_confirm_frames = 2;
  int ramp_confirm_frames = 3;   // a ramp is told once seen this many reports running, one way
  double bump_warn_m = 2.5;      // a bump (a cable, a threshold) in the way is told within this
  int bump_confirm_frames = 5;   // ... once seen this many reports running (3 let through 10
                                 // more false bumps on 24 generated walks)
  double rough_warn_m = 3.0;     // rough ground (stack::RoughReport) is told within this
  int rough_confirm_frames = 5;  // ... once seen this many reports running
  // The way with nothing in front ("available way is ...") is routine: the same sentence is
  // repeated only after this long (a change is told at once).
  double path_repeat_s = 20.0;
  // The colour floor's layout (with stack color_floor on; NAVI uses it for planning): a
  // junction or opening seen farther than the free directions look (Table I tells nearer
  // ones), and the floor going on well beyond what the depth sees. Told once seen this many
  // reports running; the same again only after layout_repeat_s.
  double junction_min_m = 2.5, junction_max_m = 6.0;  // farther, the floor's sides blur
  double continues_margin_m = 2.0;                    // colour reach beyond the depth floor's, and
  double continues_min_m = 6.0;                       // at least this far
  int layout_confirm_frames = 5;
  double layout_repeat_s = 30.0;
  // One voice at a time: a sentence waits while another is said (SpeechSeconds); a more
  // urgent one (a danger, then a warning, then news of a hazard, then routine news) cuts a
  // lesser sentence short; a waiting sentence whose situation has not been seen again
  // for this long is dropped, not said late.
  // A sensor danger is never dropped; it stops when the sensor is back.
  double speech_stale_s = 1.0;
  bool one_voice = true;  // false: every sentence at once, as offered (unit tests of the rest)
};

struct GuideOutput {
  std::vector<Message> speech;  // sentences that start now (at most one; t = now)
  bool cut_speech = false;      // the sentence being said is cut short now (by a danger)
  std::vector<Beep> beeps;
  BeltPattern belt;
};

class Guide {
 public:
  explicit Guide(const GuideParams& p = {}) : p_(p) {}
  /// One report at time t (seconds).
  GuideOutput Update(double t, const stack::SceneReport& report);
  /// No frame at time t: the belt keeps the last frame's pattern; says "Sensor lost" (and the
  /// belt stops) once the timeout has passed.
  GuideOutput Tick(double t);

 private:
  void Say(double t, Priority pr, MessageKind kind, const std::string& text,
           const std::string& key = "", Action action = Action::kNone, const Claim& claim = {});
  // "Stairs going up/down, [N steps, ]D ahead.", with the count told for this flight; near
  // (going down): a danger.
  // Notes what a message delivered now tells (the ramp told).
  void Told(const Message& m);
  void SayStairs(double t, bool up, double distance_m, bool near);
  // Starts the next waiting sentence when the voice is free (or a danger pre-empts).
  void Speak(double t, GuideOutput& out);

  struct Pending {
    Message m;
    std::string key;
    double offered_t;
  };
  std::vector<Pending> pending_;  // at most one per kind: the newest offer
  double voice_free_t_ = -1e9;
  int voice_urgency_ = 0;  // of the sentence being said (see Urgency in guide.cc)
  std::string voice_text_;
  MessageKind voice_kind_ = MessageKind::kOther;

  GuideParams p_;
  bool started_ = false;
  double last_valid_t_ = 0;
  bool sensor_lost_ = false;
  BeltPattern belt_;  // the last frame's, kept by Tick
  bool stairs_near_ = false;
  int stairs_count_ = 0;  // the count told for the flight in view (0: not yet whole)
  bool stairs_up_ = true;
  bool stairs_reached_ = false;   // the flight in view has come within 0.5 m
  bool descending_ = false;       // a flight going down told, and it or its steps seen since
  bool descending_near_ = false;  // ... and told as near (a danger)
  double descending_seen_t_ = -1e9;
  double descending_drop_m_ = 0;  // the flight's height: its steps times its riser
  double descending_len_m_ = 0;   // how far ahead it ends, when first told, plus 0.5 m
  double stairs_seen_t_ = -1e9;
  int stairs_streak_ = 0;  // consecutive reports with stairs near, going the same way
  bool stairs_streak_up_ = true;
  int ramp_streak_ = 0;  // consecutive reports with a ramp going the same way
  bool ramp_up_ = false;
  // The ramp last told: its way, distance and when (-1e9: none).
  bool ramp_told_up_ = false;
  double ramp_told_d_ = 0, ramp_told_t_ = -1e9;
  int bump_streak_ = 0;  // consecutive reports with the same bump in the way
  // Its distance and y extent (m), last report.
  Eigen::Vector3d bump_at_ = Eigen::Vector3d::Zero();
  int step_streak_ = 0;   // consecutive reports with a step down ahead
  int rough_streak_ = 0;  // consecutive reports with rough ground near
  // The layout: reports running with a junction on the same sides (and its distance then),
  // and with the floor going on; what was told and when.
  int junction_streak_ = 0, junction_sides_ = 0;
  double junction_d_ = 0;
  int continues_streak_ = 0;
  double junction_told_t_ = -1e9, junction_told_d_ = 0, continues_told_t_ = -1e9;
  int junction_told_sides_ = 0;
  // The side last offered past an obstacle in front (0 none, 1 left, 2 right) and when: it is
  // kept while it still fits, so the advice does not swap sides with the noise.
  int pass_side_ = 0;
  double pass_side_t_ = -1e9;
  std::string path_pending_;  // the Table I sentence of the last reports, and how many running
  int path_streak_ = 0;
  // The obstacle in front being told about: its distance in the last report and when it was
  // seen; one that appears farther than it (an obstacle does not recede from a walker coming
  // closer) or after a gap is another obstacle, told even within hold_s.
  int obstacle_id_ = 0;
  std::string way_text_;  // the way (Table I) last told, obstacle or not, and when
  double way_t_ = -1e9;
  double obstacle_d_ = 1e9, obstacle_t_ = -1e9;
  std::string last_text_;
  double last_said_t_ = -1e9;
  std::string last_by_kind_[kMessageKinds];
  double last_by_kind_t_[kMessageKinds] = {-1e9, -1e9, -1e9, -1e9, -1e9, -1e9,
                                           -1e9, -1e9, -1e9, -1e9, -1e9};
};

/// The NAVI paper's Table I sentence for the free directions and an obstacle in front, and
/// what it asks of the user.
struct Instruction {
  std::string text;
  Action action = Action::kNone;
};
/// Room on each side of the obstacle `ob` (ground frame G: x forward, y left), from its edge to
/// the nearest wall plane or other obstacle beside it within its depth (+- 0.5 m; one that
/// begins within 5 cm inside its edge counts, with no room), else to `open_m` (nothing seen
/// there), and never more than the camera sees beside it (`seen_left_m`, `seen_right_m`).
struct SideGaps {
  double left_m = 0.0, right_m = 0.0;
  // The room on that side ends where the view does, not at a wall or an obstacle.
  bool left_unseen = false, right_unseen = false;
};
SideGaps GapsBeside(const stack::ObstacleReport& ob, const stack::SceneReport& r,
                    double open_m = 3.0);

/// What the guide says for a Table I sentence: the same advice in few words, so that one
/// voice keeps up with a walker ("Obstacle ahead, step right." for "Attention, obstacle in
/// front of you. Step to the right.", "Way open left and ahead." for "Attention, available
/// way is left and ahead.").
std::string SpokenInstruction(const std::string& table_one);

Instruction TableOneInstruction(bool obstacle_in_front, bool left_free, bool ahead_free,
                                bool right_free, bool wall_left, bool wall_right);

}  // namespace wayfind::feedback
