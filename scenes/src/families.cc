// Scene families: seeded chains of segments along +x written as scene and scenario YAML.
#include "wayfind/scenes/families.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

namespace wayfind::scenes {
namespace {

uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

uint64_t Fnv1a(std::string_view s) {
  uint64_t h = 1469598103934665603ULL;
  for (const char c : s) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ULL;
  return h;
}

// Draws from mt19937_64's raw output only: the standard fixes those bits, so the files are
// the same with every standard library.
class Rng {
 public:
  explicit Rng(uint64_t seed) : g_(seed) {}
  double U(double a, double b) { return a + (b - a) * static_cast<double>(g_() >> 11) * 0x1p-53; }
  int I(int a, int b) { return a + static_cast<int>(g_() % static_cast<uint64_t>(b - a + 1)); }
  bool Chance(double p) { return U(0, 1) < p; }
  template <typename T>
  const T& Pick(const std::vector<T>& v) {
    return v[static_cast<size_t>(I(0, static_cast<int>(v.size()) - 1))];
  }

 private:
  std::mt19937_64 g_;
};

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  std::string s(b);
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

// Lengths and levels on the millimetre the files print, so that consecutive elements meet
// without a seam.
double Mm(double v) { return std::round(v * 1000) / 1000; }

std::string Vec(double x, double y, double z) {
  return "[" + Num(x) + ", " + Num(y) + ", " + Num(z) + "]";
}

struct Point {
  double x, y, z;
};

// One element as YAML lines.
class El {
 public:
  explicit El(const std::string& type) { s_ << "  - type: " << type << "\n"; }
  El& F(const std::string& key, const std::string& value) {
    s_ << "    " << key << ": " << value << "\n";
    return *this;
  }
  El& F(const std::string& key, double value) { return F(key, Num(value)); }
  std::string str() const { return s_.str(); }

 private:
  std::ostringstream s_;
};

std::string Color(Rng& r, double lo, double hi) {
  // One draw per statement: the order of a call's arguments is unspecified.
  const double base = r.U(lo, hi);
  const double cr = std::clamp(base + r.U(-0.08, 0.08), 0.0, 1.0);
  const double cg = std::clamp(base + r.U(-0.08, 0.08), 0.0, 1.0);
  const double cb = std::clamp(base + r.U(-0.08, 0.08), 0.0, 1.0);
  return Vec(cr, cg, cb);
}

std::string Surface(Rng& r, double lo, double hi, bool textured) {
  std::string s = "{color: " + Color(r, lo, hi);
  if (textured) {
    static const std::vector<std::string> kTex = {"none", "checker", "speckle", "carpet",
                                                  "stripes"};
    s += ", texture: " + r.Pick(kTex);
    s += ", texture_scale: " + Num(r.U(0.1, 0.6));
    if (r.Chance(0.3)) s += ", gloss: " + Num(r.U(0.1, 0.6));
  }
  return s + "}";
}

constexpr double kStartX = 0.5;  // the walker starts this far into the first segment

// A scene grown along +x: segments at the current front `x` and floor level `z`.
class Chain {
 public:
  Chain(Rng& r, double width, double height) : W(width), H(height), r_(r) {
    ceiling = r_.Chance(0.5);
    appearance_ = "{floor: " + Surface(r_, 0.3, 0.75, true);
    const bool wall_textured = r_.Chance(0.3);
    appearance_ += ", wall: " + Surface(r_, 0.55, 0.95, wall_textured);
    appearance_ += ", ceiling: " + Surface(r_, 0.8, 0.98, false) + "}";
    stair_appearance_ = "{stair_tread: " + Surface(r_, 0.3, 0.75, true);
    stair_appearance_ += ", stair_riser: " + Surface(r_, 0.4, 0.9, false);
    stair_appearance_ += ", floor: " + Surface(r_, 0.3, 0.75, true) + "}";
  }

  double x = 0, z = 0, y_walk = 0;
  double W, H;
  bool ceiling = false;

  void Add(const El& e) { elements_ += e.str(); }
  void Note(const std::string& s) { notes_ += (notes_.empty() ? "" : "; ") + s; }
  void Waypoint(double wx, double wy) { waypoints_.push_back({wx, wy, z}); }

  // Corridor walls (and floor) from x over `length`, at level z.
  void Corridor(double length, bool floor, bool closed_end, double extra_height = 0,
                double z_base = NAN) {
    El e("corridor");
    e.F("position", Vec(x, 0, std::isnan(z_base) ? z : z_base))
        .F("length", length)
        .F("width", W)
        .F("height", H + extra_height)
        .F("ceiling", ceiling && extra_height == 0 ? "true" : "false");
    if (!floor) e.F("floor", "false");
    if (closed_end) e.F("closed_end", "true");
    e.F("appearance", appearance_);
    Add(e);
  }

  void Flat(double length, bool closed_end = false) {
    length = Mm(length);
    Corridor(length, true, closed_end);
    MaybeLight(x + length / 2);
    x = Mm(x + length);
  }

  void Stairs(bool up, int n, double riser, double tread, double nosing, bool open_sides) {
    riser = Mm(riser);
    tread = Mm(tread);
    nosing = Mm(nosing);
    const double span = (n - 1) * tread + kJoin;
    El e("stairs");
    e.F("position", Vec(x, 0, z))
        .F("count", n)
        .F("riser", riser)
        .F("tread", tread)
        .F("width", W)
        .F("nosing", nosing)
        .F("direction", up ? "up" : "down")
        .F("landing", kJoin)
        .F("appearance", stair_appearance_);
    Add(e);
    const double rise = n * riser;
    if (!open_sides) Corridor(span, false, false, rise, up ? z : z - rise);
    char b[160];
    std::snprintf(b, sizeof b, "%d step%s %s, riser %.3f m, tread %.3f m, nosing %.3f m%s", n,
                  n == 1 ? "" : "s", up ? "up" : "down", riser, tread, nosing,
                  open_sides ? ", open sides" : "");
    Note(b);
    Waypoint(x - 0.4, 0);
    x = Mm(x + span);
    z = Mm(z + (up ? rise : -rise));
    Waypoint(x + 0.3, 0);
    y_walk = 0;
  }

  void Ramp(bool up, double ratio, double run) {
    run = Mm(run);
    const double rise = Mm(ratio * run);
    El e("ramp");
    e.F("position", Vec(x, 0, z))
        .F("width", W)
        .F("rise", rise)
        .F("run", run)
        .F("direction", up ? "up" : "down")
        .F("landing", kJoin)
        .F("appearance", appearance_);
    Add(e);
    Corridor(run + kJoin, false, false, rise, up ? z : z - rise);
    char b[120];
    std::snprintf(b, sizeof b, "ramp %s 1:%.1f over %.2f m", up ? "up" : "down", 1 / ratio, run);
    Note(b);
    Waypoint(x - 0.3, 0);
    x = Mm(x + run + kJoin);
    z = Mm(z + (up ? rise : -rise));
    Waypoint(x + 0.3, 0);
    y_walk = 0;
  }

  // A wall across the corridor at the front with an opening `cw` wide, `off` left of the
  // axis; the walker goes through its middle.
  void Doorway(double cw, double off) {
    // The walker lines up with the opening from 1.2 m before it; that point lies 0.6 m or
    // more past the last waypoint (or the start), or a corridor makes the room.
    const double last = waypoints_.empty() ? kStartX : waypoints_.back().x;
    if (x - 1.2 < last + 0.6) {
      const double extra = Mm(last + 0.6 - (x - 1.2) + 0.0005);  // rounded up: 0.6 m or more
      Corridor(extra, true, false);
      x = Mm(x + extra);
    }
    Add(El("doorway")
            .F("position", Vec(x, 0, z))
            .F("span", W)
            .F("clear_width", cw)
            .F("offset", off)
            .F("height", H));
    Waypoint(x - 1.2, off);
    Waypoint(x + 0.8, off);
    y_walk = off;
  }

  // A flat stretch with obstacles: each leaves a lane of at least `lane` m on one side, and
  // the walker passes through that lane.
  void Clutter(double length, double lane) {
    length = Mm(length);
    Corridor(length, true, false);
    MaybeLight(x + length / 2);
    int placed = 0;
    double free_x = x + 0.5;  // the walker is back on a straight line from here
    for (double ox = x + r_.U(1.4, 2.0); ox < x + length - 1.2; ox += r_.U(1.6, 2.6)) {
      const double exit = Obstacle(ox, free_x, x + length - 0.8, lane);
      if (exit > 0) {
        ++placed;
        free_x = exit;
        ox = std::max(ox, exit);
      }
    }
    char b[64];
    std::snprintf(b, sizeof b, "%d objects in %.1f m", placed, length);
    Note(b);
    x = Mm(x + length);
  }

  // An object at about x = ox, not before the walker is free at `free_x` and clear of the
  // stretch's end `end_x`. Returns the x where the walker has passed it, or 0 if none fits.
  double Obstacle(double ox, double free_x, double end_x, double lane) {
    static const std::vector<std::string> kKinds = {"box",   "box",   "pole", "person",
                                                    "chair", "table", "bag",  "cable"};
    const std::string kind = r_.Pick(kKinds);
    if (kind == "cable") {
      const double h = r_.U(0.01, 0.04);
      Add(El("bump")
              .F("shape", "cable")
              .F("position", Vec(ox, 0, z))
              .F("yaw_deg", r_.U(-20, 20))
              .F("length", W / std::cos(20 * M_PI / 180) + 0.1)
              .F("height", h));
      Note("cable " + Num(std::round(h * 100)) + " cm");
      return ox;
    }
    double hx = 0, hy = 0;  // half extents in x and y (bounding circle when turned)
    El e(kind == "pole" || kind == "person" ? "cylinder" : kind == "bag" ? "box" : kind);
    std::string what;
    if (kind == "box" || kind == "bag") {
      const bool bag = kind == "bag";
      const double sx = bag ? r_.U(0.15, 0.3) : r_.U(0.2, 0.8);
      const double sy = bag ? r_.U(0.25, 0.45) : r_.U(0.2, 0.8);
      double sz =
          bag ? r_.U(0.3, 0.6) : r_.Pick(std::vector<double>{0.05, 0.1, 0.2, 0.5, 0.8, 1.2});
      if (!bag) sz *= r_.U(0.9, 1.1);
      const double yaw = r_.U(-30, 30);
      hx = hy = std::hypot(sx, sy) / 2;
      e.F("size", Vec(sx, sy, sz)).F("yaw_deg", yaw);
      what = std::string(bag ? "bag " : "box ") + Num(std::round(sz * 100)) + " cm";
    } else if (kind == "pole" || kind == "person") {
      const bool person = kind == "person";
      const double rad = person ? r_.U(0.18, 0.28) : r_.U(0.03, 0.08);
      const double h = person ? r_.U(1.5, 1.9) : r_.U(1.0, 2.4);
      hx = hy = rad;
      e.F("radius", rad).F("height", h);
      if (person) e.F("appearance", "{obstacle: " + Surface(r_, 0.15, 0.7, true) + "}");
      what = kind;
    } else {  // chair, table
      const bool chair = kind == "chair";
      const double sx = chair ? r_.U(0.42, 0.5) : r_.U(0.6, 1.4);
      const double sy = chair ? r_.U(0.42, 0.5) : r_.U(0.6, 0.9);
      const double sz = chair ? r_.U(0.43, 0.48) : r_.U(0.7, 0.76);
      const double yaw = chair ? r_.U(-180, 180) : r_.Pick(std::vector<double>{0, 90});
      if (chair) {
        hx = hy = std::hypot(sx, sy) / 2;
        e.F("back_height", r_.U(0.35, 0.5));
      } else {
        hx = (yaw == 0 ? sx : sy) / 2;
        hy = (yaw == 0 ? sy : sx) / 2;
      }
      e.F("size", Vec(sx, sy, sz)).F("yaw_deg", yaw);
      what = kind;
    }
    if (2 * hy + lane + 0.1 > W) return 0;  // no room for a lane beside it
    // Centre across the corridor, then the lane on the wider side.
    double oy = r_.U(-W / 2 + hy + 0.02, W / 2 - hy - 0.02);
    const double left_gap = W / 2 - (oy + hy), right_gap = (oy - hy) + W / 2;
    const bool pass_left = left_gap >= right_gap;
    if (std::max(left_gap, right_gap) < lane) {
      oy = pass_left ? -W / 2 + hy + 0.02 : W / 2 - hy - 0.02;
    }
    const double gap_lo = pass_left ? oy + hy : -W / 2, gap_hi = pass_left ? W / 2 : oy - hy;
    const double py = (gap_lo + gap_hi) / 2;
    // Shift into the lane before the object, at most about 35 deg off the corridor, and only
    // once past the previous one.
    const double shift = std::max(0.6, std::abs(py - y_walk) / std::tan(35 * M_PI / 180));
    ox = std::max(ox, free_x + shift + hx + 0.45);
    if (ox + hx + 0.45 > end_x) return 0;
    e.F("position", Vec(ox, oy, z));
    Add(e);
    Waypoint(ox - hx - 0.45 - shift, y_walk);
    Waypoint(ox - hx - 0.45, py);
    Waypoint(ox + hx + 0.45, py);
    y_walk = py;
    Note(what);
    return ox + hx + 0.45;
  }

  void Light(double lx, double ly) {
    if (lights_.size() >= 2) return;
    lights_.push_back({lx, ly, z + H - 0.05});
  }
  void MaybeLight(double lx) {
    if (ceiling && r_.Chance(0.5)) Light(lx, r_.U(-W / 4, W / 4));
  }

  std::string SceneYaml(const std::string& name, const std::string& description, const Point& start,
                        double start_yaw_deg, const Point& goal, double goal_yaw_deg,
                        uint64_t seed) const {
    std::ostringstream s;
    s << "# Generated by wayfind scenes generate; edit the generator, not this file.\n"
      << "name: " << name << "\n"
      << "description: \"" << description << "\"\n"
      << "seed: " << seed << "\n"
      << "elements:\n"
      << elements_;
    if (!lights_.empty()) {
      s << "lights:\n";
      for (const auto& l : lights_) s << "  - position: " << Vec(l.x, l.y, l.z) << "\n";
    }
    s << "poses:\n"
      << "  start: {position: " << Vec(start.x, start.y, start.z)
      << ", yaw_deg: " << Num(start_yaw_deg) << "}\n"
      << "  goal: {position: " << Vec(goal.x, goal.y, goal.z) << ", yaw_deg: " << Num(goal_yaw_deg)
      << "}\n";
    return s.str();
  }

  const std::vector<Point>& waypoints() const { return waypoints_; }
  const std::string& notes() const { return notes_; }

 private:
  static constexpr double kJoin = 0.05;  // overlap where a segment hands over to the next
  Rng& r_;
  std::string elements_, notes_, appearance_, stair_appearance_;
  std::vector<Point> waypoints_, lights_;
};

constexpr double kBeyond = 6.0;  // ground past the goal, beyond a depth camera's range

struct Walker {
  bool wheelchair = false;
  double speed = 1.2, height = 1.3, pitch = 20;
};

Walker DrawWalker(Rng& r, bool wheelchair) {
  Walker w;
  w.wheelchair = wheelchair;
  if (wheelchair) {
    w.speed = r.U(0.3, 0.7);
    w.height = r.U(0.9, 1.3);
    w.pitch = r.U(35, 60);
  } else {
    w.speed = r.U(0.7, 1.4);
    w.height = r.U(0.8, 1.8);
    w.pitch = r.U(0, 60);
  }
  return w;
}

struct Built {
  Walker walker;
  Point start{kStartX, 0, 0}, goal{0, 0, 0};
  double start_yaw = 0, goal_yaw = 0;
  std::string description;
};

// Ends the chain: the goal `before` m short of its front, on the walker's lane.
void GoalAtFront(Chain& c, Built& b, double before) { b.goal = {c.x - before, c.y_walk, c.z}; }

// How far short of a wall the goal lies: 0.7 m for a pedestrian; 1.2 m for a wheelchair,
// whose advisor stops its camera 0.8 m short of a wall (the chair's front, 0.45 m ahead of
// the camera, and a 0.35 m margin) with the camera 0.3 m ahead of the chair's origin.
double BeforeWall(const Built& b) { return b.walker.wheelchair ? 1.2 : 0.7; }

void Approach(Chain& c, Rng& r, Built& b, double length) {
  c.Flat(length);
  // Half the time, the walker starts off the axis and heads for the corridor's centre line.
  if (c.W > 1.3 && r.Chance(0.5)) {
    const double side = r.Chance(0.5) ? 1 : -1;
    const double y0 = side * r.U(0.2, c.W / 2 - 0.45);
    b.start = {kStartX, y0, 0};
    const double tx = std::max(1.5, c.x - 0.6);
    b.start_yaw = std::atan2(-y0, tx - kStartX) * 180 / M_PI;
    c.Waypoint(tx, 0);
  }
}

// The last stretch, the goal short of its end (BeforeWall): closed by a wall half the time, else
// the corridor goes on past the camera's range (no floor ending in a void, which no real
// place has and which a depth camera sees as a drop).
void FlatEnd(Chain& c, Rng& r, Built& b, double lo, double hi) {
  const double length = r.U(lo, hi);
  const bool closed = r.Chance(0.5);
  c.Flat(length, closed);
  GoalAtFront(c, b, BeforeWall(b));
  if (!closed) c.Flat(kBeyond, true);
}

void StairsFamily(Chain& c, Rng& r, Built& b) {
  Approach(c, r, b, r.U(1.5, 4.0));
  const bool up = r.Chance(0.5);
  const int n = r.Chance(0.3) ? r.I(1, 4) : r.I(2, 16);
  const double riser = r.U(0.10, 0.20), tread = r.U(0.25, 0.38);
  const double nosing = r.Chance(0.4) ? r.U(0.01, 0.03) : 0.0;
  const bool open = r.Chance(0.3);
  c.Stairs(up, n, riser, tread, nosing, open);
  FlatEnd(c, r, b, 1.2, 3.0);  // a landing, or a wall after
  b.description = std::string("stairs ") + (up ? "up" : "down");
}

void RampsFamily(Chain& c, Rng& r, Built& b) {
  b.walker = DrawWalker(r, r.Chance(0.25));
  const bool chair = b.walker.wheelchair;
  Approach(c, r, b, r.U(1.5, 3.5));
  auto ratio = [&] { return 1.0 / (chair ? r.U(12, 20) : r.U(6, 20)); };
  const bool up = r.Chance(0.5);
  const int kind = r.I(0, chair ? 2 : 3);  // single, crest, two with a landing, then stairs
  const double rmax = 0.75;                // rise at most this per ramp
  auto Run = [&](double k) { return std::min(r.U(1.0, 4.5), rmax / k); };
  double k = ratio();
  c.Ramp(up, k, Run(k));
  if (kind == 1) {
    if (r.Chance(0.5)) c.Flat(r.U(0.8, 2.0));
    k = ratio();
    c.Ramp(!up, k, Run(k));
  } else if (kind == 2) {
    c.Flat(r.U(1.2, 2.0));
    k = ratio();
    c.Ramp(up, k, Run(k));
  } else if (kind == 3) {
    c.Flat(r.U(1.0, 2.0));
    const int n = r.I(2, 6);
    const double riser = r.U(0.12, 0.18), tread = r.U(0.27, 0.35);
    c.Stairs(up, n, riser, tread, 0.0, false);
  }
  FlatEnd(c, r, b, 1.5, 3.0);
  b.description = "ramps";
}

void DropoffsFamily(Chain& c, Rng& r, Built& b) {
  const int kind = r.I(0, 2);  // platform edge, kerb, hole
  if (kind == 0) {
    b.walker = DrawWalker(r, r.Chance(0.3));
    c.Flat(r.U(5.5, 8.0));
    const double drop = r.U(0.3, 1.5);
    c.Add(El("dropoff")
              .F("kind", "edge")
              .F("position", Vec(c.x, 0, c.z))
              .F("width", c.W)
              .F("drop", drop)
              .F("lower_length", kBeyond));
    c.Note("platform edge " + Num(drop) + " m");
    // The goal short of where a walker told of the edge halts (1.2 m: a cane's reach and a
    // step) and a wheelchair stops.
    GoalAtFront(c, b, r.U(1.5, 2.0));
  } else if (kind == 1) {
    c.Flat(r.U(2.5, 5.0));
    const double drop = Mm(r.U(0.08, 0.18)), lower = Mm(r.U(2.0, 4.0) + kBeyond);
    c.Add(El("dropoff")
              .F("kind", "edge")
              .F("position", Vec(c.x, 0, c.z))
              .F("width", c.W)
              .F("drop", drop)
              .F("lower_length", lower));
    c.Note("kerb " + Num(drop * 100) + " cm");
    c.Waypoint(c.x - 0.3, 0);
    c.x = Mm(c.x + lower);
    c.z = Mm(c.z - drop);
    GoalAtFront(c, b, kBeyond);
  } else {
    // A hole beside the lane: a floor patch holding it against one wall, a strip of floor
    // along the other, the lane through the strip.
    b.walker = DrawWalker(r, r.Chance(0.3));
    c.W = std::max(c.W, b.walker.wheelchair ? 2.6 : 2.0);
    c.Flat(r.U(2.0, 4.0));
    const double s = r.Chance(0.5) ? 1 : -1;
    // Even millimetres: the patch's centre and ends print exact.
    const double m = r.U(0.35, 0.55), patch_x = 2 * Mm(r.U(0.7, 1.1));
    const double hole_y = 2 * (m - r.U(0.08, 0.15)), hole_x = patch_x - r.U(0.4, 0.8);
    const double yc = s * (c.W / 2 - m), xc = c.x + patch_x / 2;
    const double drop = r.U(0.2, 1.0);
    c.Corridor(patch_x, false, false);
    c.Add(El("dropoff")
              .F("kind", "hole")
              .F("position", Vec(xc, yc, c.z))
              .F("size", Vec(patch_x, 2 * m, 0))
              .F("hole", Vec(hole_x, hole_y, 0))
              .F("drop", drop));
    const double strip = c.W - 2 * m, strip_c = -s * (c.W / 2 - strip / 2);
    c.Add(El("floor").F("position", Vec(xc, strip_c, c.z)).F("size", Vec(patch_x, strip, 0)));
    c.Waypoint(c.x - 1.2, strip_c);
    c.Waypoint(c.x + patch_x + 0.4, strip_c);
    c.y_walk = strip_c;
    c.x = Mm(c.x + patch_x);
    c.Note("hole " + Num(hole_x) + " x " + Num(hole_y) + " m, " + Num(drop) + " m deep");
    FlatEnd(c, r, b, 1.5, 3.0);
  }
  b.description = "drop-off";
}

void ClutterFamily(Chain& c, Rng& r, Built& b) {
  c.W = r.U(1.6, 4.0);
  c.Flat(r.U(0.5, 1.0));
  c.Clutter(r.U(6.0, 10.0), 0.9);
  FlatEnd(c, r, b, 1.0, 2.0);
  b.description = "clutter";
}

// A cross corridor of width w2 and length lc centred on the main one at its front, left
// and right ends closed; `through` leaves the far wall open for a corridor straight on.
void Cross(Chain& c, double w2, double lc, bool through) {
  const double x0 = c.x, hw = c.W / 2;
  c.Add(El("floor").F("position", Vec(x0 + w2 / 2, 0, c.z)).F("size", Vec(w2, lc, 0)));
  auto wall = [&](double wx, double wy, double yaw, double len) {
    if (len > 0.01) {
      c.Add(El("wall")
                .F("position", Vec(wx, wy, c.z))
                .F("yaw_deg", yaw)
                .F("length", len)
                .F("height", c.H));
    }
  };
  wall(x0, hw, 90, lc / 2 - hw);  // near side, beside the main corridor
  wall(x0, -lc / 2, 90, lc / 2 - hw);
  if (through) {
    wall(x0 + w2, hw, 90, lc / 2 - hw);
    wall(x0 + w2, -lc / 2, 90, lc / 2 - hw);
  } else {
    wall(x0 + w2, -lc / 2, 90, lc);
  }
  wall(x0, lc / 2, 0, w2);  // branch ends
  wall(x0, -lc / 2, 0, w2);
}

void JunctionsFamily(Chain& c, Rng& r, Built& b) {
  const int kind = r.I(0, 3);  // T, X, doorway, hall
  if (kind <= 1) {
    c.W = r.U(1.2, 2.4);
    c.ceiling = false;
    c.Flat(r.U(3.0, 7.0));
    const double w2 = 2 * Mm(r.U(0.6, 1.2)), lc = r.U(6.0, 10.0);  // even mm, as the patch
    const bool through = kind == 1;
    Cross(c, w2, lc, through);
    const int way = r.I(through ? -1 : 0, 1);  // -1 straight on, 0 right, 1 left
    const double xm = c.x + w2 / 2;
    c.Waypoint(xm - 0.2, 0);
    if (way < 0) {
      c.x = Mm(c.x + w2);
      c.Flat(r.U(2.0, 4.0), true);
      GoalAtFront(c, b, BeforeWall(b));
    } else {
      const double side = way == 1 ? 1 : -1;
      b.goal = {xm, side * (lc / 2 - 0.1 - BeforeWall(b)), c.z};
      b.goal_yaw = side * 90;
      if (through) {
        // The way straight on goes on, though the walker turns: its floor never ends in a
        // void (which a depth camera sees as a drop).
        c.x = Mm(c.x + w2);
        c.Flat(kBeyond, true);
      }
    }
    c.Note(std::string(through ? "X" : "T") + "-junction, going " +
           (way < 0    ? "straight on"
            : way == 1 ? "left"
                       : "right"));
  } else if (kind == 2) {
    c.W = r.U(1.4, 3.0);
    c.Flat(r.U(2.5, 5.0));
    const double cw = r.U(0.8, 1.0);
    const double room = c.W / 2 - cw / 2 - 0.06;
    const double off = r.U(-room, room);
    c.Doorway(cw, off);
    c.Note("doorway " + Num(cw) + " m wide");
    c.Flat(r.U(2.0, 4.0), true);
    GoalAtFront(c, b, BeforeWall(b));
  } else {
    c.W = r.U(4.0, 8.0);
    c.ceiling = true;
    c.Light(c.x + 2.5, r.U(-1, 1));
    c.Light(c.x + 5.5, r.U(-1, 1));
    FlatEnd(c, r, b, 6.0, 10.0);
    c.Note("hall " + Num(c.W) + " m wide");
  }
  b.description = "junction";
}

void MixedFamily(Chain& c, Rng& r, Built& b) {
  c.W = r.U(1.4, 2.6);
  c.Flat(r.U(1.5, 2.5));
  const int n = r.I(2, 4);
  for (int i = 0; i < n; ++i) {
    switch (r.I(0, 3)) {
      case 0:
        c.Clutter(r.U(3.5, 6.0), 0.9);
        break;
      case 1: {
        const double k = 1.0 / r.U(10, 20);
        const bool up = r.Chance(0.5);
        c.Ramp(up, k, std::min(r.U(1.0, 3.5), 0.6 / k));
        c.Flat(r.U(1.0, 2.0));
        break;
      }
      case 2: {
        const bool up = r.Chance(0.5);
        const int steps = r.I(2, 8);
        const double riser = r.U(0.12, 0.19), tread = r.U(0.26, 0.35);
        const double nosing = r.Chance(0.3) ? 0.02 : 0.0;
        c.Stairs(up, steps, riser, tread, nosing, false);
        c.Flat(r.U(1.2, 2.0));
        break;
      }
      default: {
        const double cw = r.U(0.85, 1.0), room = c.W / 2 - cw / 2 - 0.06;
        const double off = r.U(-room, room);
        c.Doorway(cw, off);
        c.Note("doorway");
        c.Flat(r.U(1.5, 2.5));
        break;
      }
    }
  }
  c.Flat(r.U(1.0, 2.0), true);
  GoalAtFront(c, b, BeforeWall(b));
  b.description = "mixed";
}

}  // namespace

const std::vector<std::string>& FamilyNames() {
  static const std::vector<std::string> k = {"stairs",  "ramps",     "dropoffs",
                                             "clutter", "junctions", "mixed"};
  return k;
}

GeneratedSequence GenerateSequence(std::string_view family, uint64_t seed, int index) {
  const auto& names = FamilyNames();
  if (std::find(names.begin(), names.end(), family) == names.end()) {
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scene family '" + std::string(family) +
                                "' (families: " + all + ")");
  }
  Rng r(SplitMix(SplitMix(Fnv1a(family) ^ seed) + static_cast<uint64_t>(index)));
  const double width = r.U(0.8, 3.0), height = r.U(2.4, 3.2);
  Chain c(r, width, height);
  Built b;
  b.walker = DrawWalker(r, false);
  if (family == "stairs") {
    StairsFamily(c, r, b);
  } else if (family == "ramps") {
    RampsFamily(c, r, b);
  } else if (family == "dropoffs") {
    DropoffsFamily(c, r, b);
  } else if (family == "clutter") {
    ClutterFamily(c, r, b);
  } else if (family == "junctions") {
    JunctionsFamily(c, r, b);
  } else {
    MixedFamily(c, r, b);
  }

  GeneratedSequence g;
  char nb[96];
  std::snprintf(nb, sizeof nb, "%s_s%llu_%03d", std::string(family).c_str(),
                static_cast<unsigned long long>(seed), index);
  g.name = nb;
  g.family = std::string(family);

  static const std::vector<std::string> kCameras = {"kinect1", "kinect1", "kinect2", "realsense"};
  const std::string camera = r.Pick(kCameras);
  const double roll_off = r.U(-4, 4), pitch_off = r.U(-4, 4);
  const Walker& w = b.walker;
  double path = 0;
  Point prev = b.start;
  std::vector<Point> wps = c.waypoints();
  // Drop waypoints behind the start (an off-axis approach) and keep them in walking order.
  std::vector<Point> kept;
  for (const auto& p : wps) {
    if (p.x <= (kept.empty() ? b.start.x + 0.2 : kept.back().x)) continue;
    kept.push_back(p);
  }
  for (const auto& p : kept) {
    path += std::hypot(p.x - prev.x, p.y - prev.y);
    prev = p;
  }
  path += std::hypot(b.goal.x - prev.x, b.goal.y - prev.y);
  // Time to stop, listen and go on: twice the walking time and 8 s more.
  const double duration = std::min(120.0, std::ceil(path / w.speed * 2 + 8));
  g.summary = g.name + ": " + b.description + " (" + c.notes() + "); " +
              (w.wheelchair ? "wheelchair" : "pedestrian") + ", camera " + camera + " at " +
              Num(w.height) + " m, pitch " + Num(w.pitch) + " deg, width " + Num(c.W) + " m";
  g.scene_yaml = c.SceneYaml(g.name, g.summary, b.start, b.start_yaw, b.goal, b.goal_yaw,
                             SplitMix(seed ^ (static_cast<uint64_t>(index) << 20)) % 1000000 + 1);

  std::ostringstream s;
  s << "# Generated by wayfind scenes generate " << g.family << " --seed " << seed << " (sequence "
    << index << ").\n"
    << "name: " << g.name << "\n"
    << "scene: scenes/" << g.name << ".yaml\n"
    << "walker:\n"
    << "  type: " << (w.wheelchair ? "wheelchair" : "pedestrian") << "\n"
    << "  start: start\n";
  if (!kept.empty()) {
    s << "  waypoints: [";
    for (size_t i = 0; i < kept.size(); ++i) {
      s << (i ? ", " : "") << Vec(kept[i].x, kept[i].y, kept[i].z);
    }
    s << "]\n";
  }
  s << "  goal: goal\n"
    << "  speed: " << Num(w.speed) << "\n"
    << "  camera_height: " << Num(w.height) << "\n"
    << "  camera_pitch_deg: " << Num(w.pitch) << "\n";
  if (!w.wheelchair) s << "  step_height: 0.25\n";
  s << "sensors:\n"
    << "  camera: " << camera << "\n"
    << "  imu_mount_offset_deg: " << Vec(roll_off, pitch_off, 0) << "\n"
    << "duration: " << Num(duration) << "\n"
    << "seed: " << (SplitMix(seed + static_cast<uint64_t>(index)) % 1000000 + 1) << "\n";
  g.scenario_yaml = s.str();
  return g;
}

}  // namespace wayfind::scenes
