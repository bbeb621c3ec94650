#include "wayfind/feedback/guide.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <sstream>

namespace wayfind::feedback {
namespace {

constexpr const char* kKindNames[] = {"path",   "obstacle", "stairs", "ramp",   "dropoff", "wall",
                                      "sensor", "bump",     "rough",  "layout", "other"};
static_assert(std::size(kKindNames) == kMessageKinds, "one name per message kind");
constexpr const char* kActionNames[] = {"none",      "stop",       "no_way",     "go_straight",
                                        "step_left", "step_right", "turn_left",  "turn_right",
                                        "step_over", "stairs_up",  "stairs_down"};

int KindIndex(MessageKind k) { return static_cast<int>(k); }

// What may cut what short: a danger, then a warning, then a bump (a trip one steps over
// yields to a collision: an obstacle 2 m ahead cannot wait for a 2 s sentence about a
// cable), then news of a hazard (a ramp), then routine news (the way, the sensor back).
int Urgency(const Message& m) {
  if (m.priority == Priority::kDanger) return 4;
  if (m.priority == Priority::kWarning) return m.kind == MessageKind::kBump ? 2 : 3;
  return m.kind == MessageKind::kPath || m.kind == MessageKind::kSensor ? 0 : 1;
}

// Reports running with a finding going one way: 0 without it, 1 when it starts or turns.
int Streak(int streak, bool now, bool same_way) {
  return now ? (streak > 0 && same_way ? streak + 1 : 1) : 0;
}

// Half metres are what a listener can use; SpokenInterval inverts this rounding.
double HalfMetres(double d) { return std::round(d * 2) / 2; }

std::string Metres(double d) {
  std::ostringstream o;
  const double r = HalfMetres(d);
  if (r < 1.0) {
    o << "less than 1 metre";
  } else {
    o << r << (r == 1.0 ? " metre" : " metres");
  }
  return o.str();
}

}  // namespace

double SpeechSeconds(const std::string& text, double wpm) {
  int words = 0;
  bool in = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool sp = c == ' ' || c == '\t' || c == '\n';
    if (!sp && !in) ++words;
    in = !sp;
    // "2.5" is said "two point five".
    if (c == '.' && i > 0 && i + 1 < text.size() &&
        std::isdigit(static_cast<unsigned char>(text[i - 1])) &&
        std::isdigit(static_cast<unsigned char>(text[i + 1])))
      words += 2;
  }
  return words * 60.0 / std::max(1.0, wpm) + 0.3;
}

std::pair<double, double> SpokenInterval(double d) {
  const double r = HalfMetres(d);
  if (r < 1.0) return {0.0, 1.0};
  return {r - 0.25, r + 0.25};
}

const char* MessageKindName(MessageKind k) {
  const int i = static_cast<int>(k);
  return i >= 0 && i < kMessageKinds ? kKindNames[i] : "invalid";
}

const char* ActionName(Action a) {
  const size_t i = static_cast<size_t>(a);
  return i < std::size(kActionNames) ? kActionNames[i] : "invalid";
}

std::optional<int> MotorForBearing(double b) {
  if (!std::isfinite(b) || std::abs(b) > M_PI / 2) return std::nullopt;
  // Motor 0 at +90 deg (left) ... 6 at -90 deg (right).
  const int m = static_cast<int>(std::floor((M_PI / 2 - b) / (M_PI / 7)));
  return std::clamp(m, 0, 6);
}

BeltPattern BeltFor(const std::vector<std::pair<double, double>>& things) {
  BeltPattern p;
  for (const auto& [bearing, dist] : things) {
    const auto m = MotorForBearing(bearing);
    if (!m || !(dist < 3.0) || dist < 0) continue;
    const double intensity = std::clamp(1.0 - dist / 3.0, 0.2, 1.0);
    const double hz = dist < 0.5 ? 8.0 : dist < 1.0 ? 4.0 : dist < 2.0 ? 2.0 : 1.0;
    if (intensity > p.intensity[*m]) {
      p.intensity[*m] = intensity;
      p.pulse_hz[*m] = hz;
    }
  }
  return p;
}

// Table I's opening for an obstacle in front, alone when no way past it can be told.
constexpr char kObstacleInFront[] = "Attention, obstacle in front of you.";

std::string SpokenInstruction(const std::string& table_one) {
  std::string s = table_one;
  auto swap = [&](const std::string& from, const std::string& to) {
    const size_t at = s.find(from);
    if (at != std::string::npos) s.replace(at, from.size(), to);
  };
  swap("Attention, obstacle in front of you. ", "Obstacle ahead, ");
  swap("Attention, obstacle in front of you.", "Obstacle ahead.");
  swap("Step to the left.", "step left.");
  swap("Step to the right.", "step right.");
  swap("Go straight.", "go straight.");
  swap("You should turn right.", "turn right.");
  swap("You should turn left.", "turn left.");
  swap("Attention, there's no way.", "No way through.");
  swap("Attention, available way is ", "Way open ");
  return s;
}

Instruction TableOneInstruction(bool obstacle, bool left, bool ahead, bool right, bool wall_left,
                                bool wall_right) {
  if (obstacle) {
    const std::string head = std::string(kObstacleInFront) + " ";
    if (ahead) return {head + "Go straight.", Action::kGoStraight};
    if (left) return {head + "Step to the left.", Action::kStepLeft};
    if (right) return {head + "Step to the right.", Action::kStepRight};
    if (wall_left && wall_right) return {"Attention, there's no way.", Action::kNoWay};
    if (wall_left) return {head + "You should turn right.", Action::kTurnRight};
    return {head + "You should turn left.", Action::kTurnLeft};
  }
  if (left && ahead && right) return {"Attention, available way is left, ahead and right."};
  if (left && ahead) return {"Attention, available way is left and ahead."};
  if (ahead && right) return {"Attention, available way is ahead and right."};
  if (left && right) return {"Attention, available way is left and right."};
  if (ahead) return {"Attention, available way is ahead."};
  if (left) return {"Attention, available way is left."};
  if (right) return {"Attention, available way is right."};
  return {"Attention, there's no way.", Action::kNoWay};
}

SideGaps GapsBeside(const stack::ObstacleReport& ob, const stack::SceneReport& r, double open_m) {
  // No room is claimed where the camera does not see.
  SideGaps g{std::min(open_m, ob.seen_left_m), std::min(open_m, ob.seen_right_m)};
  const double x0 = ob.min_G.x() - 0.5, x1 = ob.max_G.x() + 0.5;
  // What begins beside it, or within 5 cm inside its edge (a wall whose end it is), bounds
  // the room on that side.
  constexpr double kTouch = 0.05;
  auto limit = [&](double lo_y, double hi_y) {
    if (lo_y >= ob.max_G.y() - kTouch)
      g.left_m = std::min(g.left_m, std::max(0.0, lo_y - ob.max_G.y()));
    if (hi_y <= ob.min_G.y() + kTouch)
      g.right_m = std::min(g.right_m, std::max(0.0, ob.min_G.y() - hi_y));
  };
  for (const auto& o : r.obstacles) {
    if (&o == &ob || o.max_G.x() < x0 || o.min_G.x() > x1) continue;
    limit(o.min_G.y(), o.max_G.y());
  }
  for (const auto& pl : r.planes) {
    if (pl.cls != stack::Label::kWall || pl.max_G.x() < x0 || pl.min_G.x() > x1) continue;
    // A wall along the way bounds the room where it runs beside the obstacle (within 10 cm
    // of its depth), not over its whole extent: seen at an angle, as one turns, its box
    // would overlap the obstacle's and bound nothing.
    const Eigen::Vector3d& n = pl.normal_G;
    if (std::abs(n.y()) > 0.5) {
      const double xa = std::clamp(ob.min_G.x() - 0.1, pl.min_G.x(), pl.max_G.x()),
                   xb = std::clamp(ob.max_G.x() + 0.1, pl.min_G.x(), pl.max_G.x());
      auto y_at = [&](double x) { return -(n.x() * x + n.z() * pl.centroid_G.z() + pl.d) / n.y(); };
      const double ya = std::clamp(y_at(xa), pl.min_G.y(), pl.max_G.y()),
                   yb = std::clamp(y_at(xb), pl.min_G.y(), pl.max_G.y());
      limit(std::min(ya, yb), std::max(ya, yb));
    } else {
      limit(pl.min_G.y(), pl.max_G.y());
    }
  }
  g.left_unseen = ob.seen_left_m < open_m && g.left_m >= ob.seen_left_m;
  g.right_unseen = ob.seen_right_m < open_m && g.right_m >= ob.seen_right_m;
  g.left_m = std::max(0.0, g.left_m);
  g.right_m = std::max(0.0, g.right_m);
  return g;
}

void Guide::Say(double t, Priority pr, MessageKind kind, const std::string& text,
                const std::string& key_in, Action action, const Claim& claim) {
  // The situation (key) decides repetition, not the wording: "ramp up, 2 m" and "ramp up,
  // 1.5 m" are one situation, repeated only after the hold time.
  const std::string key = key_in.empty() ? text : key_in;
  const int k = KindIndex(kind);
  if (key == last_by_kind_[k] && t - last_by_kind_t_[k] < p_.hold_s) return;
  // It waits for the voice; a newer offer of the same kind replaces it (fresher words).
  const Message m{t, pr, kind, text, action, claim};
  for (auto& p : pending_) {
    if (p.m.kind == kind) {
      p = {m, key, t};
      return;
    }
  }
  pending_.push_back({m, key, t});
}

void Guide::Speak(double t, GuideOutput& out) {
  // Drop what was not offered again lately: its situation is gone.
  for (auto it = pending_.begin(); it != pending_.end();) {
    // A sensor danger holds until the sensor is back.
    const bool sensor_danger =
        it->m.kind == MessageKind::kSensor && it->m.priority == Priority::kDanger;
    if (t - it->offered_t > p_.speech_stale_s && !sensor_danger) {
      // The way it would have told was never heard: it may be offered again.
      if (it->m.kind == MessageKind::kPath || it->m.kind == MessageKind::kObstacle)
        way_text_.clear();
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  if (pending_.empty()) return;
  if (!p_.one_voice) {
    std::stable_sort(pending_.begin(), pending_.end(), [](const Pending& a, const Pending& b) {
      return a.m.priority > b.m.priority;
    });
    for (auto& p : pending_) {
      last_by_kind_[KindIndex(p.m.kind)] = p.key;
      last_by_kind_t_[KindIndex(p.m.kind)] = t;
      p.m.t = t;
      Told(p.m);
      out.speech.push_back(p.m);
    }
    pending_.clear();
    return;
  }
  // The most urgent first; among equals the nearest hazard, then the first offered.
  auto nearer = [](const Message& a, const Message& b) {
    const double da = a.claim.distance_m < 0 ? 1e9 : a.claim.distance_m;
    const double db = b.claim.distance_m < 0 ? 1e9 : b.claim.distance_m;
    return da < db;
  };
  auto best = pending_.begin();
  for (auto it = pending_.begin(); it != pending_.end(); ++it) {
    const int u = Urgency(it->m), ub = Urgency(best->m);
    if (u > ub || (u == ub && nearer(it->m, best->m))) best = it;
  }
  const bool busy = t < voice_free_t_;
  // Stairs going down found where a drop-off is being told explain it: they are said now.
  const bool explains = best->m.kind == MessageKind::kStairs && best->m.claim.vertical < 0 &&
                        voice_kind_ == MessageKind::kDropoff;
  const bool preempt = busy && (Urgency(best->m) > voice_urgency_ || explains);
  if (busy && !preempt) return;
  if (preempt && best->m.text == voice_text_) {
    // The same words, more urgent now (stairs come near): what is being said stands.
    last_by_kind_[KindIndex(best->m.kind)] = best->key;
    last_by_kind_t_[KindIndex(best->m.kind)] = t;
    voice_urgency_ = Urgency(best->m);
    pending_.erase(best);
    return;
  }
  Message m = best->m;
  m.t = t;
  Told(m);
  if (m.kind == MessageKind::kLayout) {  // what of the layout has been said, and when
    if (best->key == "continues") {
      continues_told_t_ = t;
    } else {
      junction_told_t_ = t;
      junction_told_d_ = m.claim.distance_m;
      junction_told_sides_ = m.claim.side == 2 ? 3 : m.claim.side > 0 ? 1 : 2;
    }
  }
  const int k = KindIndex(m.kind);
  last_by_kind_[k] = best->key;
  last_by_kind_t_[k] = t;
  pending_.erase(best);
  out.cut_speech = out.cut_speech || preempt;
  voice_free_t_ = t + SpeechSeconds(m.text);
  voice_urgency_ = Urgency(m);
  voice_text_ = m.text;
  voice_kind_ = m.kind;
  out.speech.push_back(m);
}

void Guide::Told(const Message& m) {
  if (m.kind != MessageKind::kRamp) return;
  ramp_told_up_ = m.claim.vertical > 0;
  ramp_told_d_ = m.claim.distance_m;
  ramp_told_t_ = m.t;
}

void Guide::SayStairs(double t, bool up, double distance_m, bool near) {
  std::ostringstream o;
  o << "Stairs going " << (up ? "up" : "down") << ", ";
  if (stairs_count_ > 0) o << stairs_count_ << " steps, ";
  o << Metres(distance_m) << " ahead.";
  Say(t, near ? Priority::kDanger : Priority::kWarning, MessageKind::kStairs, o.str(),
      std::string(up ? "up" : "down") + (stairs_count_ > 0 ? " counted" : "") +
          (near ? " near" : ""),
      up ? Action::kStairsUp : Action::kStairsDown,
      Claim{distance_m, stairs_count_, up ? 1 : -1, 0.0});
}

GuideOutput Guide::Tick(double t) {
  GuideOutput out;
  if (!started_) {
    started_ = true;
    last_valid_t_ = t;  // the clock starts with the first call
  }
  // Silence after an invalid report is the same situation: said once until a valid report.
  if (t - last_valid_t_ > p_.sensor_timeout_s && !sensor_lost_) {
    last_by_kind_[KindIndex(MessageKind::kSensor)].clear();
    sensor_lost_ = true;
    Say(t, Priority::kDanger, MessageKind::kSensor, "Sensor lost. Stop.", "lost", Action::kStop);
  }
  // Between frames the belt keeps what the last frame showed; without frames it stops.
  if (!sensor_lost_) out.belt = belt_;
  Speak(t, out);
  return out;
}

GuideOutput Guide::Update(double t, const stack::SceneReport& r) {
  GuideOutput out;
  if (!started_) {
    started_ = true;
    last_valid_t_ = t;
  }
  if (!r.valid) {
    if (!sensor_lost_) last_by_kind_[KindIndex(MessageKind::kSensor)].clear();
    sensor_lost_ = true;
    Say(t, Priority::kDanger, MessageKind::kSensor, "Cannot see: " + r.status + ". Stop.", "lost",
        Action::kStop);
    Speak(t, out);
    return out;
  }
  if (sensor_lost_) {
    sensor_lost_ = false;
    last_by_kind_[KindIndex(MessageKind::kSensor)].clear();
    // "Cannot see" no longer holds: it stops (if still being said) and is not said later.
    std::erase_if(pending_, [](const Pending& p) { return p.m.kind == MessageKind::kSensor; });
    if (t < voice_free_t_ && voice_kind_ == MessageKind::kSensor) {
      out.cut_speech = true;
      voice_free_t_ = t;
      voice_urgency_ = 0;
    }
    Say(t, Priority::kInfo, MessageKind::kSensor, "Sensor back.");
  }
  last_valid_t_ = t;
  std::vector<std::pair<double, double>> belt;
  bool danger = false;
  const bool stairs_now = r.stairs.found && r.stairs.distance_m < p_.stairs_warn_m;
  stairs_streak_ = Streak(stairs_streak_, stairs_now, stairs_streak_up_ == r.stairs.up);
  stairs_streak_up_ = r.stairs.up;
  const bool stairs_told = stairs_now && stairs_streak_ >= p_.stairs_confirm_frames;
  if (stairs_told) {
    // The count is told once it is whole (the flight's end in view); until then the stairs
    // are told without one. The first whole count stays for this flight (on the stairs,
    // fewer are left ahead).
    // A count first seen once at the stairs is of the steps left, not of the flight.
    if (t - stairs_seen_t_ > 2.0 || r.stairs.up != stairs_up_) {
      stairs_count_ = 0;
      stairs_reached_ = false;
    }
    stairs_seen_t_ = t;
    stairs_up_ = r.stairs.up;
    // ... and of steps measured: levels with no tread between them (a ramp's heights, seen
    // as two levels) are no count to keep.
    if (r.stairs.complete && r.stairs.tread_m > 0 && stairs_count_ == 0 && !stairs_reached_)
      stairs_count_ = r.stairs.steps;
    stairs_reached_ = stairs_reached_ || r.stairs.distance_m < 0.5;
    // Danger under 1.5 m, with hysteresis so that distance jitter does not repeat it.
    const bool near_down =
        !r.stairs.up && (r.stairs.distance_m < 1.5 || (stairs_near_ && r.stairs.distance_m < 1.9));
    stairs_near_ = near_down;
    if (!r.stairs.up) {  // a drop-off from here on, no deeper than this flight, is the flight
      if (!descending_) {
        descending_drop_m_ = descending_len_m_ = 0;
        descending_near_ = false;
      }
      descending_ = true;
      descending_near_ = descending_near_ || near_down;
      descending_seen_t_ = t;
      descending_drop_m_ = std::max(descending_drop_m_, r.stairs.steps * r.stairs.riser_m);
      descending_len_m_ = std::max(descending_len_m_,
                                   r.stairs.distance_m + r.stairs.steps * r.stairs.tread_m + 0.5);
    }
    danger = danger || near_down;
    SayStairs(t, r.stairs.up, r.stairs.distance_m, near_down);
    belt.emplace_back(r.stairs.bearing_rad, r.stairs.distance_m);
  }
  const bool dropoff_now =
      !stairs_told && r.dropoff.found && r.dropoff.distance_m < p_.dropoff_warn_m;
  const bool step_down = dropoff_now && r.dropoff.level_below && r.dropoff.drop_m > 0 &&
                         r.dropoff.drop_m <= p_.step_down_max_m;
  step_streak_ = step_down ? step_streak_ + 1 : 0;
  if (dropoff_now) {
    // Towards or on a flight going down, the floor ends where its steps begin: that is the
    // stairs already told, not a new drop-off. A drop deeper than the flight is told. The
    // flight's edge come near while the stairs themselves are not in view is told as the
    // stairs, near (a danger), once.
    const bool next_step = descending_ && r.dropoff.distance_m < std::max(1.5, descending_len_m_) &&
                           r.dropoff.drop_m < descending_drop_m_ + p_.step_drop_margin_m;
    if (next_step) {
      descending_seen_t_ = t;
      if (!descending_near_ && r.dropoff.distance_m < 1.5) {
        descending_near_ = true;
        danger = true;
        SayStairs(t, false, r.dropoff.distance_m, true);
      }
    } else if (step_down) {
      // A kerb: taken with care, not a stop. Said once it holds (one frame of level ground
      // below may be the top of a deeper face).
      if (step_streak_ >= p_.step_down_confirm_frames)
        Say(t, Priority::kWarning, MessageKind::kDropoff,
            "Step down, " + Metres(r.dropoff.distance_m) + " ahead.", "step", Action::kStairsDown,
            Claim{r.dropoff.distance_m, 0, -1, 0.0});
    } else {
      danger = true;
      Say(t, Priority::kDanger, MessageKind::kDropoff,
          "Danger, drop-off " + Metres(r.dropoff.distance_m) + " ahead. Stop.", "dropoff",
          Action::kStop, Claim{r.dropoff.distance_m, 0, -1, 0.0});
    }
    belt.emplace_back(r.dropoff.bearing_rad, r.dropoff.distance_m);
  }
  // Off the flight: nothing stair-like seen for a while. (Stairs going up seen on the way down
  // do not end it: one frame of them is often a flight's lower steps seen from above.)
  if (descending_ && t - descending_seen_t_ > p_.off_stairs_s) descending_ = false;
  // A ramp must persist: a rough floor shows tilted facets that flip up and down frame by frame.
  const bool ramp_now = r.ramp.found && r.ramp.distance_m < 3.0;
  ramp_streak_ = Streak(ramp_streak_, ramp_now, ramp_up_ == r.ramp.up);
  ramp_up_ = r.ramp.up;
  // The same ramp again only once 1 m nearer, or after path_repeat_s: news that did not
  // change is not repeated to one standing still.
  const bool ramp_new = r.ramp.up != ramp_told_up_ || r.ramp.distance_m <= ramp_told_d_ - 1.0 ||
                        t - ramp_told_t_ >= p_.path_repeat_s;
  if (ramp_now && ramp_streak_ >= p_.ramp_confirm_frames && ramp_new) {
    std::ostringstream o;
    o << "Ramp going " << (r.ramp.up ? "up" : "down") << ", " << std::lround(r.ramp.slope_deg)
      << " degrees, " << Metres(r.ramp.distance_m) << " ahead.";
    Say(t, Priority::kInfo, MessageKind::kRamp, o.str(), r.ramp.up ? "up" : "down", Action::kNone,
        Claim{r.ramp.distance_m, 0, r.ramp.up ? 1 : -1,
              static_cast<double>(std::lround(r.ramp.slope_deg))});
  }
  // A bump in the way (a cable, a threshold: traversable, but a trip for a cane user), once it
  // persists: the floor's noise makes a lone bump now and then. The streak is of one bump: a
  // report within 0.25 m of the last one's distance (a walker moves some 5 cm a frame) and
  // across the way where it was (a cable seen in pieces changes pieces) goes on with it, even
  // when a noise bump is nearer this frame; else the nearest starts a new one.
  const stack::ObstacleReport* bump = nullptr;
  const stack::ObstacleReport* same = nullptr;
  for (const auto& b : r.bumps) {
    const bool in_way = b.min_G.y() < 0.5 && b.max_G.y() > -0.5;
    if (!in_way || b.distance_m >= p_.bump_warn_m) continue;
    if (!bump || b.distance_m < bump->distance_m) bump = &b;
    const bool here = bump_streak_ > 0 && std::abs(b.distance_m - bump_at_.x()) < 0.25 &&
                      b.min_G.y() < bump_at_.z() + 0.2 && b.max_G.y() > bump_at_.y() - 0.2;
    if (here && (!same || b.distance_m < same->distance_m)) same = &b;
  }
  if (same) bump = same;
  bump_streak_ = !bump ? 0 : (same ? bump_streak_ + 1 : 1);
  if (bump) bump_at_ = Eigen::Vector3d(bump->distance_m, bump->min_G.y(), bump->max_G.y());
  if (bump && bump_streak_ >= p_.bump_confirm_frames) {
    Say(t, Priority::kWarning, MessageKind::kBump, "Bump ahead, step over it.", "bump",
        Action::kStepOver, Claim{bump->distance_m, 0, 0, 0.0});
  }
  // Rough ground near (grass, gravel), once it persists: in the way first, else the nearest,
  // on the side it lies.
  const stack::RoughReport* rough = nullptr;
  for (const auto& g : r.rough) {
    if (g.distance_m >= p_.rough_warn_m) continue;
    if (!rough || (g.in_path && !rough->in_path)) rough = &g;
  }
  rough_streak_ = rough ? rough_streak_ + 1 : 0;
  if (rough && rough_streak_ >= p_.rough_confirm_frames) {
    const int side = rough->in_path ? 0 : rough->bearing_rad > 0 ? 1 : -1;
    const std::string where = side == 0 ? "ahead" : side > 0 ? "on your left" : "on your right";
    Claim c{rough->distance_m, 0, 0, 0.0};
    c.side = side;
    Say(t, Priority::kInfo, MessageKind::kRough, "Rough ground " + where + ".", where,
        Action::kNone, c);
  }
  // The layout beyond the depth (colour floor): a junction farther than Table I looks, once
  // it persists on the same sides; the corridor going on well past the depth floor's end.
  const int jsides =
      r.color_floor && r.junction_m >= p_.junction_min_m && r.junction_m <= p_.junction_max_m
          ? (r.junction_left ? 1 : 0) | (r.junction_right ? 2 : 0)
          : 0;
  // The same junction: a side in common with the last report's, no farther than it was.
  const bool jsame = (jsides & junction_sides_) && r.junction_m < junction_d_ + 1.0;
  junction_streak_ = jsides ? (jsame ? junction_streak_ + 1 : 1) : 0;
  junction_sides_ = jsides;
  junction_d_ = r.junction_m;
  if (junction_streak_ >= p_.layout_confirm_frames) {
    // Told once: the same sides again only after the repeat time, or farther than the one told
    // (another junction beyond it).
    const bool told = jsides == junction_told_sides_ && t - junction_told_t_ < p_.layout_repeat_s &&
                      r.junction_m < junction_told_d_ + 1.5;
    if (!told) {  // offered each report until it is said (Speak notes it)
      const std::string where = jsides == 3   ? "on both sides"
                                : jsides == 1 ? "on your left"
                                              : "on your right";
      Claim c{r.junction_m, 0, 0, 0.0};
      c.side = jsides == 3 ? 2 : jsides == 1 ? 1 : -1;
      Say(t, Priority::kInfo, MessageKind::kLayout,
          "Junction ahead " + where + ", " + Metres(r.junction_m) + ".", "junction " + where,
          Action::kNone, c);
    }
  }
  const bool goes_on = r.color_floor && !jsides && r.free.ahead &&
                       r.lane_floor_m >= p_.continues_min_m &&
                       r.lane_floor_m >= r.range_lane_floor_m + p_.continues_margin_m;
  continues_streak_ = goes_on ? continues_streak_ + 1 : 0;
  if (continues_streak_ >= p_.layout_confirm_frames &&
      t - continues_told_t_ >= p_.layout_repeat_s) {
    // Said without a distance: it claims the way goes on past the depth floor's end.
    Claim c{std::min(r.lane_floor_m, r.range_lane_floor_m + p_.continues_margin_m), 0, 0, 0.0};
    Say(t, Priority::kInfo, MessageKind::kLayout, "Corridor continues ahead.", "continues",
        Action::kNone, c);
  }
  // Table I from the free directions and the nearest obstacle in front.
  bool obstacle_front = false;
  const stack::ObstacleReport* front = nullptr;
  for (const auto& ob : r.obstacles) {
    belt.emplace_back(ob.bearing_rad, ob.distance_m);
    const double side = ob.bearing_rad > 0.35 ? 0 : ob.bearing_rad < -0.35 ? 2 : 1;
    const auto beep = BeepFor(side == 0   ? Side::kLeft
                              : side == 2 ? Side::kRight
                                          : Side::kFront,
                              ob.distance_m);
    if (beep) out.beeps.push_back(*beep);
    if (ob.distance_m < p_.obstacle_warn_m && ob.min_G.y() < p_.front_half_width_m &&
        ob.max_G.y() > -p_.front_half_width_m) {
      obstacle_front = true;
      if (!front || ob.distance_m < front->distance_m) front = &ob;
    }
  }
  // Past an obstacle on the side with room: a side is offered only when the walker fits
  // there, and when both fit, the one with more room (never left just because it is first).
  bool left_way = r.free.left, right_way = r.free.right;
  bool sides_unseen = false;  // no side with room, and the room on one is out of view
  if (front) {
    const SideGaps gap = GapsBeside(*front, r);
    // The side offered a moment ago stays while it nearly fits (10 cm of noise) and the other
    // is not clearly roomier (30 cm).
    const bool recent = t - pass_side_t_ < 2.0;
    const double keep = recent ? 0.1 : 0.0;
    left_way = gap.left_m >= p_.pass_gap_m - (pass_side_ == 1 ? keep : 0.0);
    right_way = gap.right_m >= p_.pass_gap_m - (pass_side_ == 2 ? keep : 0.0);
    if (left_way && right_way) {
      const double bias = recent ? (pass_side_ == 1 ? 0.3 : pass_side_ == 2 ? -0.3 : 0.0) : 0.0;
      (gap.left_m + bias >= gap.right_m ? right_way : left_way) = false;
    }
    if (left_way || right_way) {
      pass_side_ = left_way ? 1 : 2;
      pass_side_t_ = t;
    }
    sides_unseen = !left_way && !right_way && (gap.left_unseen || gap.right_unseen);
  }
  bool wall_left = false, wall_right = false;
  for (const auto& pl : r.planes) {
    if (pl.cls != stack::Label::kWall || pl.min_G.x() > 2.0) continue;
    const double dist = std::abs(pl.centroid_G.y());
    if (dist > 1.5) continue;
    (pl.centroid_G.y() > 0 ? wall_left : wall_right) = true;
  }
  // Where the room beside it is out of view, neither a side nor "no way" is claimed.
  const Instruction path =
      sides_unseen ? Instruction{kObstacleInFront, Action::kNone}
                   : TableOneInstruction(obstacle_front, left_way, r.free.ahead && !obstacle_front,
                                         right_way, wall_left, wall_right);
  path_streak_ = path.text == path_pending_ ? path_streak_ + 1 : 1;
  path_pending_ = path.text;
  if (front) {
    if (front->distance_m > obstacle_d_ + 0.5 || t - obstacle_t_ > 1.0) ++obstacle_id_;
    obstacle_d_ = front->distance_m;
    obstacle_t_ = t;
  }
  // Nothing in front for as long as it takes to confirm: a sentence about an obstacle in
  // front still waiting for the voice (one that crossed the way) is stale.
  if (!obstacle_front && path_streak_ >= p_.path_confirm_frames)
    std::erase_if(pending_, [](const Pending& q) { return q.m.kind == MessageKind::kObstacle; });
  if (!danger && path_streak_ >= p_.path_confirm_frames) {
    if (obstacle_front) {
      Say(t, Priority::kWarning, MessageKind::kObstacle, SpokenInstruction(path.text),
          "#" + std::to_string(obstacle_id_), path.action, Claim{front->distance_m, 0, 0, 0.0});
      way_text_ = path.text;
    } else if (path.text != way_text_ || t - way_t_ >= p_.path_repeat_s) {
      // Routine: the same way as last told (no obstacle between) only after path_repeat_s.
      Say(t, Priority::kInfo, MessageKind::kPath, SpokenInstruction(path.text), "", path.action);
      way_text_ = path.text;
      way_t_ = t;
    }
  }
  out.belt = BeltFor(belt);
  belt_ = out.belt;
  Speak(t, out);
  return out;
}

}  // namespace wayfind::feedback
