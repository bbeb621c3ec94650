// Scene file loader: YAML -> validated elements -> triangles + truth.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "mesh_import.h"
#include "wayfind/scenes/geometry.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/scenes/yaml_fields.h"
#include "wayfind/sensors/safe_io.h"

namespace wayfind::scenes {
namespace {

constexpr size_t kMaxErrors = 50;  // errors named from one scene file

using Eigen::Vector3d;
using Eigen::Vector3f;
using internal::Fields;
constexpr double kDeg = M_PI / 180.0;

Material DefaultMaterial(SurfaceClass c) {
  Material m;
  switch (c) {
    case SurfaceClass::kFloor:
      m.color = {0.62f, 0.58f, 0.52f};
      break;
    case SurfaceClass::kWall:
      m.color = {0.85f, 0.84f, 0.78f};
      break;
    case SurfaceClass::kCeiling:
      m.color = {0.95f, 0.95f, 0.95f};
      break;
    case SurfaceClass::kRamp:
      m.color = {0.55f, 0.6f, 0.65f};
      break;
    case SurfaceClass::kStairTread:
      m.color = {0.6f, 0.45f, 0.35f};
      break;
    case SurfaceClass::kStairRiser:
      m.color = {0.75f, 0.7f, 0.6f};
      break;
    case SurfaceClass::kObstacle:
      m.color = {0.7f, 0.25f, 0.2f};
      break;
    case SurfaceClass::kBump:
      m.color = {0.9f, 0.8f, 0.1f};
      break;
    case SurfaceClass::kDoor:
      m.color = {0.45f, 0.3f, 0.2f};
      break;
    case SurfaceClass::kRough:
      m.color = {0.25f, 0.5f, 0.2f};
      m.texture = Texture::kCarpet;
      break;
    default:
      break;
  }
  return m;
}

constexpr size_t kMaxTriangles = 60000;

class Builder {
 public:
  Builder(std::string origin, std::string base_dir)
      : origin_(std::move(origin)), base_dir_(std::move(base_dir)) {}

  Scene Build(const YAML::Node& root) {
    Fields top(root, origin_, "scene");
    scene_.name = top.String("name", std::filesystem::path(origin_).stem().string());
    scene_.description = top.String("description", "");
    seed_ = static_cast<uint64_t>(top.Integer("seed", 1, 0, 1 << 30));
    if (!top.Has("elements")) top.Fail("elements", "missing required field");
    const YAML::Node elements = top.Take("elements");
    if (!elements.IsSequence() || elements.size() == 0) {
      top.Fail("elements", "expected a non-empty list of elements");
    }
    // Instance ids are 16-bit (0 is the background) and the renderer's budget is 60000
    // triangles: checked as the scene grows, so a huge scene fails before it is built.
    if (elements.size() > kMaxTriangles) {
      top.Fail("elements", std::to_string(elements.size()) + " elements: at most " +
                               std::to_string(kMaxTriangles));
    }
    // Every element, the poses and the lights are checked even after an error in one, so
    // that one run names every error found (one a line, at most kMaxErrors).
    std::vector<std::string> errors;
    auto checked = [&](auto&& part) {
      try {
        part();
      } catch (const SceneError& e) {
        if (errors.size() < kMaxErrors) errors.push_back(e.what());
      }
    };
    for (size_t i = 0; i < elements.size(); ++i) {
      const std::string where = "elements[" + std::to_string(i) + "]";
      checked([&] { Element(elements[i], where); });
      if (scene_.triangles.size() > kMaxTriangles) {
        checked([&] {
          top.Fail("elements",
                   "more than " + std::to_string(kMaxTriangles) + " triangles by " + where);
        });
        break;
      }
    }
    if (top.Has("poses")) checked([&] { Poses(top.Take("poses")); });
    if (top.Has("lights")) checked([&] { Lights(top, top.Take("lights")); });
    checked([&] { top.Finish(); });
    if (!errors.empty()) {
      std::string all = errors.front();
      for (size_t i = 1; i < errors.size(); ++i) all += "\n" + errors[i];
      throw SceneError(all);
    }
    if (scene_.triangles.empty()) top.Fail("elements", "the scene has no triangles");
    return std::move(scene_);
  }

 private:
  void Lights(Fields& top, const YAML::Node& lights) {
    if (!lights.IsSequence()) top.Fail("lights", "expected a list of lights");
    if (lights.size() > static_cast<size_t>(kMaxLights)) {
      top.Fail("lights", "at most " + std::to_string(kMaxLights) + " lights");
    }
    for (size_t i = 0; i < lights.size(); ++i) {
      Fields f(lights[i], origin_, "lights[" + std::to_string(i) + "]");
      Light l;
      l.position_W = f.Vec3("position").cast<float>();
      l.intensity = static_cast<float>(f.Positive("intensity", 1.0));
      f.Finish();
      scene_.lights.push_back(l);
    }
  }

  void Poses(const YAML::Node& poses) {
    Fields pf(poses, origin_, "poses");
    for (auto it = poses.begin(); it != poses.end(); ++it) {
      const std::string name = it->first.Scalar();
      Fields f(it->second, origin_, "poses." + name);
      Pose2 p;
      p.position_W = f.Vec3("position");
      p.yaw_rad = f.Number("yaw_deg", 0.0) * kDeg;
      f.Finish();
      scene_.poses[name] = p;
      pf.Take(name);
    }
  }

  // Appearance: `color`, `texture`, `texture_scale` for every class of the element, and
  // `appearance: {class: {color, texture, texture_scale}}` per class.
  void Appearance(Fields& f, MeshBuilder& mb) {
    Material base_override;
    const bool has_color = f.Has("color");
    const Vector3d color = f.Vec3("color", Vector3d(0.7, 0.7, 0.7));
    if (has_color && (color.minCoeff() < 0 || color.maxCoeff() > 1)) {
      f.Fail("color", "components must be in [0, 1]");
    }
    const bool has_tex = f.Has("texture");
    const std::string tex =
        f.Choice("texture", {"none", "checker", "speckle", "carpet", "stripes"}, "none");
    const bool has_scale = f.Has("texture_scale");
    const double scale = f.Positive("texture_scale", 0.3);
    const bool has_gloss = f.Has("gloss");
    const double gloss = f.Number("gloss", 0.0);
    if (gloss < 0 || gloss > 1) f.Fail("gloss", "must be in [0, 1]");
    for (int c = 0; c < kNumClasses; ++c) {
      Material m = DefaultMaterial(static_cast<SurfaceClass>(c));
      if (has_color) m.color = color.cast<float>();
      if (has_tex) m.texture = *TextureFromName(tex);
      if (has_scale) m.texture_scale = static_cast<float>(scale);
      if (has_gloss) m.gloss = static_cast<float>(gloss);
      mb.material_for[c] = Intern(m);
    }
    if (!f.Has("appearance")) return;
    const YAML::Node app = f.Take("appearance");
    Fields af(app, origin_, f.where() + ".appearance");
    for (auto it = app.begin(); it != app.end(); ++it) {
      const std::string cname = it->first.Scalar();
      const auto cls = ClassFromName(cname);
      if (!cls) af.Fail(cname, "unknown surface class");
      Fields cf(it->second, origin_, af.where() + "." + cname);
      Material m = scene_.materials[mb.material_for[static_cast<int>(*cls)]];
      if (cf.Has("color")) {
        const Vector3d c = cf.Vec3("color");
        if (c.minCoeff() < 0 || c.maxCoeff() > 1) cf.Fail("color", "components must be in [0, 1]");
        m.color = c.cast<float>();
      }
      if (cf.Has("texture")) {
        m.texture = *TextureFromName(
            cf.Choice("texture", {"none", "checker", "speckle", "carpet", "stripes"}, "none"));
      }
      if (cf.Has("texture_scale"))
        m.texture_scale = static_cast<float>(cf.Positive("texture_scale"));
      if (cf.Has("gloss")) {
        const double g = cf.Number("gloss");
        if (g < 0 || g > 1) cf.Fail("gloss", "must be in [0, 1]");
        m.gloss = static_cast<float>(g);
      }
      cf.Finish();
      mb.material_for[static_cast<int>(*cls)] = Intern(m);
      af.Take(cname);
    }
  }

  uint16_t Intern(const Material& m) {
    for (size_t i = 0; i < scene_.materials.size(); ++i) {
      const Material& o = scene_.materials[i];
      if (o.color == m.color && o.texture == m.texture && o.texture_scale == m.texture_scale &&
          o.gloss == m.gloss) {
        return static_cast<uint16_t>(i);
      }
    }
    scene_.materials.push_back(m);
    return static_cast<uint16_t>(scene_.materials.size() - 1);
  }

  Vector3d ToWorld(const Vector3d& p) const {
    const double c = std::cos(yaw_), s = std::sin(yaw_);
    return {c * p.x() - s * p.y() + pos_.x(), s * p.x() + c * p.y() + pos_.y(), p.z() + pos_.z()};
  }
  Vector3d DirWorld(const Vector3d& d) const { return ToWorld(d) - pos_; }

  void Element(const YAML::Node& node, const std::string& where) {
    Fields f(node, origin_, where);
    const std::string type =
        f.Choice("type",
                 {"corridor", "doorway", "ramp", "stairs", "box", "cylinder", "bump", "dropoff",
                  "rough", "mesh", "floor", "wall", "table", "chair", "person"},
                 "");
    pos_ = f.Vec3("position", Vector3d::Zero());
    yaw_ = f.Number("yaw_deg", 0.0) * kDeg;
    const size_t first = scene_.triangles.size();
    MeshBuilder mb;
    mb.out = &scene_.triangles;
    mb.instance = ++next_instance_;
    Appearance(f, mb);
    using C = SurfaceClass;
    const uint16_t inst = mb.instance;
    if (type == "corridor") {
      const float L = static_cast<float>(f.Positive("length"));
      const float hw = static_cast<float>(f.Positive("width") / 2);
      const float H = static_cast<float>(f.Positive("height", 2.5));
      const bool ceiling = f.Bool("ceiling", true);
      const bool floor = f.Bool("floor", true);
      const bool walls = f.Bool("walls", true);
      const bool closed_start = f.Bool("closed_start", false);
      const bool closed_end = f.Bool("closed_end", false);
      if (floor) mb.Quad({0, -hw, 0}, {L, -hw, 0}, {L, hw, 0}, {0, hw, 0}, C::kFloor);
      if (walls) {
        mb.Quad({0, hw, 0}, {L, hw, 0}, {L, hw, H}, {0, hw, H}, C::kWall);      // left, faces -y
        mb.Quad({L, -hw, 0}, {0, -hw, 0}, {0, -hw, H}, {L, -hw, H}, C::kWall);  // right, faces +y
      }
      if (ceiling) mb.Quad({0, hw, H}, {L, hw, H}, {L, -hw, H}, {0, -hw, H}, C::kCeiling);
      if (closed_start) mb.Quad({0, -hw, 0}, {0, hw, 0}, {0, hw, H}, {0, -hw, H}, C::kWall);
      if (closed_end) mb.Quad({L, hw, 0}, {L, -hw, 0}, {L, -hw, H}, {L, hw, H}, C::kWall);
    } else if (type == "floor") {
      const Vector3d size = f.Vec3("size");
      if (size.x() <= 0 || size.y() <= 0) f.Fail("size", "x and y must be positive");
      const float x = static_cast<float>(size.x() / 2), y = static_cast<float>(size.y() / 2);
      mb.Quad({-x, -y, 0}, {x, -y, 0}, {x, y, 0}, {-x, y, 0}, C::kFloor);
    } else if (type == "wall") {
      const float L = static_cast<float>(f.Positive("length"));
      const float H = static_cast<float>(f.Positive("height", 2.5));
      const float T = static_cast<float>(f.Positive("thickness", 0.1));
      mb.Box({0, -T / 2, 0}, {L, T / 2, H}, C::kWall);
    } else if (type == "doorway") {
      const float span = static_cast<float>(f.Positive("span", 3.0));
      const float cw = static_cast<float>(f.Positive("clear_width", 0.815));
      const float dh = static_cast<float>(f.Positive("door_height", 2.03));
      const float H = static_cast<float>(f.Positive("height", 2.5));
      const float T = static_cast<float>(f.Positive("thickness", 0.12));
      const float off = static_cast<float>(f.Number("offset", 0.0));
      constexpr float kFrame = 0.05f;
      if (dh >= H) f.Fail("door_height", "must be below the wall height");
      const float o0 = off - cw / 2, o1 = off + cw / 2;
      if (o0 - kFrame <= -span / 2 || o1 + kFrame >= span / 2) {
        f.Fail("clear_width", "the opening and its frame do not fit in the span");
      }
      const float t = T / 2;
      mb.Box({-t, -span / 2, 0}, {t, o0 - kFrame, H}, C::kWall, false);
      mb.Box({-t, o1 + kFrame, 0}, {t, span / 2, H}, C::kWall, false);
      mb.Box({-t, o0 - kFrame, dh + kFrame}, {t, o1 + kFrame, H}, C::kWall, false);
      mb.Box({-t, o0 - kFrame, 0}, {t, o0, dh + kFrame}, C::kDoor, false);
      mb.Box({-t, o1, 0}, {t, o1 + kFrame, dh + kFrame}, C::kDoor, false);
      mb.Box({-t, o0, dh}, {t, o1, dh + kFrame}, C::kDoor, true);
    } else if (type == "ramp") {
      const double width = f.Positive("width");
      const bool up = f.Choice("direction", {"up", "down"}, "up") == "up";
      double rise = 0, run = 0;
      if (f.Has("slope")) {
        // slope as a ratio (0.0833 for 1:12) with run given, or slope_deg.
        const double slope = f.Positive("slope");
        if (slope >= 1.0) f.Fail("slope", "must be a ratio rise/run below 1");
        run = f.Positive("run");
        rise = slope * run;
      } else if (f.Has("slope_deg")) {
        const double deg = f.Positive("slope_deg");
        if (deg >= 45) f.Fail("slope_deg", "must be below 45 degrees");
        run = f.Positive("run");
        rise = std::tan(deg * kDeg) * run;
      } else {
        rise = f.Positive("rise");
        run = f.Positive("run");
      }
      const double landing = f.NonNegative("landing", 1.0);
      const bool end_wall = f.Bool("end_wall", false);
      BuildRamp(rise, run, width, up, landing, end_wall, mb);
      RampTruth t;
      t.instance = inst;
      t.rise_m = rise;
      t.run_m = run;
      t.width_m = width;
      t.up = up;
      t.slope_deg = std::atan2(rise, run) / kDeg;
      t.start_W = ToWorld(Vector3d::Zero());
      t.end_W = ToWorld(Vector3d(run, 0, up ? rise : -rise));
      scene_.truth.ramps.push_back(t);
    } else if (type == "stairs") {
      StairParams p;
      p.steps = f.Integer("count", 5, 1, 50);
      p.riser = f.Positive("riser", 0.17);
      p.tread = f.Positive("tread", 0.29);
      p.width = f.Positive("width", 1.2);
      p.nosing = f.NonNegative("nosing", 0.0);
      p.up = f.Choice("direction", {"up", "down"}, "up") == "up";
      p.landing = f.Positive("landing", 1.0);
      p.end_wall = f.Bool("end_wall", false);
      if (p.riser > 0.4) f.Fail("riser", "must be at most 0.4 m");
      if (p.nosing >= p.tread / 2) f.Fail("nosing", "must be less than half the tread");
      BuildStairs(p, mb);
      StairTruth t;
      t.instance = inst;
      t.steps = p.steps;
      t.riser_m = p.riser;
      t.tread_m = p.tread;
      t.width_m = p.width;
      t.nosing_m = p.nosing;
      t.up = p.up;
      t.first_edge_W = ToWorld(Vector3d::Zero());
      t.direction_W = DirWorld(Vector3d::UnitX());
      scene_.truth.stairs.push_back(t);
    } else if (type == "box" || type == "bump") {
      const bool bump = type == "bump";
      Vector3d size;
      std::string shape = "box";
      if (bump) {
        shape = f.Choice("shape", {"box", "cable"}, "box");
        const double h = f.Positive("height");
        const double length = f.Positive("length");  // across the path (local y)
        const double depth = shape == "cable" ? 2 * h : f.Positive("depth", 0.05);
        if (h > 0.1) f.Fail("height", "a bump is at most 0.1 m high; use a box obstacle");
        size = {depth, length, h};
      } else {
        size = f.Vec3("size");
        if (size.minCoeff() <= 0) f.Fail("size", "all components must be positive");
      }
      const C cls = bump ? C::kBump : C::kObstacle;
      if (shape == "cable") {
        const int seg = 8;
        const float r = static_cast<float>(size.z()), hl = static_cast<float>(size.y() / 2);
        for (int i = 0; i < seg; ++i) {
          const float a0 = static_cast<float>(M_PI * i / seg),
                      a1 = static_cast<float>(M_PI * (i + 1) / seg);
          const Vector3f p0(r * std::cos(a0), 0, r * std::sin(a0));
          const Vector3f p1(r * std::cos(a1), 0, r * std::sin(a1));
          mb.Quad({p0.x(), -hl, p0.z()}, {p1.x(), -hl, p1.z()}, {p1.x(), hl, p1.z()},
                  {p0.x(), hl, p0.z()}, cls);
        }
      } else {
        const Vector3f h = (size / 2).cast<float>();
        mb.Box({-h.x(), -h.y(), 0}, {h.x(), h.y(), 2 * h.z()}, cls);
      }
      ObstacleTruth t;
      t.instance = inst;
      t.kind = bump ? "bump" : "box";
      t.center_W = ToWorld(Vector3d(0, 0, size.z() / 2));
      t.size_m = size;
      t.yaw_rad = yaw_;
      t.height_m = size.z();
      t.traversable = bump;
      scene_.truth.obstacles.push_back(t);
    } else if (type == "table" || type == "chair") {
      // Furniture on legs, one obstacle: the floor under it is seen between the legs.
      const bool chair = type == "chair";
      const Vector3d size = f.Vec3("size");  // x, y and the seat or top height
      if (size.minCoeff() <= 0) f.Fail("size", "all components must be positive");
      const double leg = f.Positive("leg", chair ? 0.03 : 0.05);
      const double top = f.Positive("top", chair ? 0.04 : 0.03);
      const double back = chair ? f.NonNegative("back_height", 0.45) : 0.0;
      if (2 * leg >= std::min(size.x(), size.y()) || top >= size.z()) {
        f.Fail("size", "too small for its legs and top");
      }
      if (back > 2) f.Fail("back_height", "at most 2 m");
      const Vector3f h = (size / 2).cast<float>();
      const float H = static_cast<float>(size.z()), T = static_cast<float>(top);
      const float l = static_cast<float>(leg);
      mb.Box({-h.x(), -h.y(), H - T}, {h.x(), h.y(), H}, C::kObstacle, true);
      for (const float sx : {-1.0f, 1.0f}) {
        for (const float sy : {-1.0f, 1.0f}) {
          const float x0 = sx < 0 ? -h.x() : h.x() - l, y0 = sy < 0 ? -h.y() : h.y() - l;
          mb.Box({x0, y0, 0}, {x0 + l, y0 + l, H - T}, C::kObstacle);
        }
      }
      if (back > 0) {  // the back rest along the chair's -x side
        mb.Box({-h.x(), -h.y(), H}, {-h.x() + l, h.y(), H + static_cast<float>(back)},
               C::kObstacle);
      }
      ObstacleTruth t;
      t.instance = inst;
      t.kind = type;
      const double zt = size.z() + back;
      t.center_W = ToWorld(Vector3d(0, 0, zt / 2));
      t.size_m = {size.x(), size.y(), zt};
      t.yaw_rad = yaw_;
      t.height_m = zt;
      scene_.truth.obstacles.push_back(t);
    } else if (type == "cylinder") {
      const double r = f.Positive("radius");
      const double h = f.Positive("height");
      const int seg = f.Integer("segments", 24, 6, 256);
      const float fr = static_cast<float>(r), fh = static_cast<float>(h);
      for (int i = 0; i < seg; ++i) {
        const float a0 = static_cast<float>(2 * M_PI * i / seg);
        const float a1 = static_cast<float>(2 * M_PI * (i + 1) / seg);
        const Vector3f p0(fr * std::cos(a0), fr * std::sin(a0), 0);
        const Vector3f p1(fr * std::cos(a1), fr * std::sin(a1), 0);
        const Vector3f up(0, 0, fh);
        mb.Quad(p0, p1, p1 + up, p0 + up, C::kObstacle);
        mb.Tri(up, p0 + up, p1 + up, C::kObstacle);
      }
      ObstacleTruth t;
      t.instance = inst;
      t.kind = "cylinder";
      t.center_W = ToWorld(Vector3d(0, 0, h / 2));
      t.size_m = {2 * r, 2 * r, h};
      t.yaw_rad = yaw_;
      t.height_m = h;
      scene_.truth.obstacles.push_back(t);
    } else if (type == "person") {
      // A person walking `path` (points in the element's frame), drawn per frame.
      Mover m;
      m.instance = inst;
      m.material = mb.material_for[static_cast<int>(C::kObstacle)];
      m.line = f.line();
      if (!f.Has("path")) f.Fail("path", "missing required field");
      const int path_line = f.Line("path");
      const YAML::Node path = f.Take("path");
      if (!path.IsSequence() || path.size() < 2 || path.size() > 64)
        f.Fail("path", "expected a list of 2 to 64 points [x, y, z]");
      for (size_t i = 0; i < path.size(); ++i) {
        const YAML::Node& q = path[i];
        Vector3d v;
        bool ok = q.IsSequence() && q.size() == 3;
        for (size_t k = 0; ok && k < 3; ++k) {
          try {
            v[static_cast<int>(k)] = q[k].as<double>();
            ok = std::isfinite(v[static_cast<int>(k)]) &&
                 std::abs(v[static_cast<int>(k)]) < internal::kMaxMagnitude;
          } catch (const YAML::Exception&) {
            ok = false;
          }
        }
        if (!ok)
          f.Fail("path", "point " + std::to_string(i) + " (line " + std::to_string(path_line) +
                             "): expected [x, y, z] in metres");
        m.path_W.push_back(ToWorld(v));
      }
      double length = 0;
      for (size_t i = 1; i < m.path_W.size(); ++i) length += (m.path_W[i] - m.path_W[i - 1]).norm();
      if (length < 0.1) f.Fail("path", "the path is shorter than 0.1 m");
      m.speed_mps = f.Positive("speed", 1.2);
      if (m.speed_mps > 3.0) f.Fail("speed", "at most 3 m/s");
      m.start_s = f.NonNegative("start_s", 0.0);
      const std::string mode =
          f.Choice("mode", {"back_and_forth", "loop", "once"}, "back_and_forth");
      m.mode = mode == "loop"   ? Mover::Mode::kLoop
               : mode == "once" ? Mover::Mode::kOnce
                                : Mover::Mode::kBackAndForth;
      m.radius_m = f.Positive("radius", 0.22);
      if (m.radius_m < 0.1 || m.radius_m > 0.5) f.Fail("radius", "must be within 0.1-0.5 m");
      m.height_m = f.Positive("height", 1.7);
      if (m.height_m < 0.5 || m.height_m > 2.3) f.Fail("height", "must be within 0.5-2.3 m");
      scene_.movers.push_back(m);
    } else if (type == "dropoff") {
      const std::string kind = f.Choice("kind", {"edge", "hole"}, "edge");
      const double drop = f.Positive("drop");
      DropoffTruth t;
      t.instance = inst;
      t.kind = kind;
      t.drop_m = drop;
      const float d = static_cast<float>(drop);
      if (kind == "edge") {
        const float hw = static_cast<float>(f.Positive("width") / 2);
        const float before = static_cast<float>(f.NonNegative("length", 0.0));
        const float after = static_cast<float>(f.Positive("lower_length", 2.0));
        if (before > 0)
          mb.Quad({-before, -hw, 0}, {0, -hw, 0}, {0, hw, 0}, {-before, hw, 0}, C::kFloor);
        mb.Quad({0, -hw, -d}, {0, hw, -d}, {0, hw, 0}, {0, -hw, 0}, C::kWall);  // faces +x
        mb.Quad({0, -hw, -d}, {after, -hw, -d}, {after, hw, -d}, {0, hw, -d}, C::kFloor);
        t.edge_a_W = ToWorld(Vector3d(0, -hw, 0));
        t.edge_b_W = ToWorld(Vector3d(0, hw, 0));
      } else {
        const Vector3d size = f.Vec3("size");  // floor patch around the hole
        const Vector3d hole = f.Vec3("hole");  // hole x, y extent (z ignored)
        if (size.x() <= 0 || size.y() <= 0) f.Fail("size", "x and y must be positive");
        if (hole.x() <= 0 || hole.y() <= 0 || hole.x() >= size.x() || hole.y() >= size.y()) {
          f.Fail("hole", "x and y must be positive and smaller than the floor patch");
        }
        const float X = static_cast<float>(size.x() / 2), Y = static_cast<float>(size.y() / 2);
        const float hx = static_cast<float>(hole.x() / 2), hy = static_cast<float>(hole.y() / 2);
        mb.Quad({-X, -Y, 0}, {-hx, -Y, 0}, {-hx, Y, 0}, {-X, Y, 0}, C::kFloor);
        mb.Quad({hx, -Y, 0}, {X, -Y, 0}, {X, Y, 0}, {hx, Y, 0}, C::kFloor);
        mb.Quad({-hx, -Y, 0}, {hx, -Y, 0}, {hx, -hy, 0}, {-hx, -hy, 0}, C::kFloor);
        mb.Quad({-hx, hy, 0}, {hx, hy, 0}, {hx, Y, 0}, {-hx, Y, 0}, C::kFloor);
        mb.Quad({-hx, -hy, -d}, {hx, -hy, -d}, {hx, hy, -d}, {-hx, hy, -d}, C::kFloor);
        // pit walls facing inward
        mb.Quad({-hx, hy, -d}, {-hx, -hy, -d}, {-hx, -hy, 0}, {-hx, hy, 0}, C::kWall);
        mb.Quad({hx, -hy, -d}, {hx, hy, -d}, {hx, hy, 0}, {hx, -hy, 0}, C::kWall);
        mb.Quad({-hx, -hy, -d}, {hx, -hy, -d}, {hx, -hy, 0}, {-hx, -hy, 0}, C::kWall);
        mb.Quad({hx, hy, -d}, {-hx, hy, -d}, {-hx, hy, 0}, {hx, hy, 0}, C::kWall);
        t.edge_a_W = ToWorld(Vector3d(-hx, -hy, 0));
        t.edge_b_W = ToWorld(Vector3d(-hx, hy, 0));
      }
      scene_.truth.dropoffs.push_back(t);
    } else if (type == "rough") {
      const Vector3d size = f.Vec3("size");
      if (size.x() <= 0 || size.y() <= 0) f.Fail("size", "x and y must be positive");
      const double rough = f.Positive("roughness");
      const double cell = f.Positive("cell", 0.05);
      if (rough > 0.2) f.Fail("roughness", "must be at most 0.2 m");
      // In double first: a cell of 1e-300 would make the count inf, and inf cast to int is UB.
      const double cx = std::ceil(size.x() / cell), cy = std::ceil(size.y() / cell);
      if (!(cx * cy <= 20000)) f.Fail("cell", "too fine for the patch size");
      const int nx = static_cast<int>(cx), ny = static_cast<int>(cy);
      std::mt19937_64 rng(seed_ * 1000003ULL + inst);
      std::normal_distribution<double> n01(0.0, 1.0);
      std::vector<float> z(static_cast<size_t>(nx + 1) * (ny + 1));
      for (auto& v : z) v = static_cast<float>(std::max(0.0, rough * (2.0 + n01(rng))));
      auto P = [&](int i, int j) {
        return Vector3f(static_cast<float>(-size.x() / 2 + size.x() * i / nx),
                        static_cast<float>(-size.y() / 2 + size.y() * j / ny),
                        z[static_cast<size_t>(j) * (nx + 1) + i]);
      };
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          mb.Quad(P(i, j), P(i + 1, j), P(i + 1, j + 1), P(i, j + 1), C::kRough);
        }
      }
    } else if (type == "mesh") {
      const std::string file = f.String("file");
      // A mesh lies in the scene file's folder or below it: assimp is handed nothing else.
      std::filesystem::path fp;
      try {
        fp = sensors::ContainedPath(base_dir_.empty() ? "." : base_dir_, file, "mesh file");
      } catch (const std::exception& e) {
        f.Fail("file", e.what());
      }
      internal::MeshImportOptions opt;
      opt.scale = f.Positive("scale", 1.0);
      const std::string def = f.String("class", "obstacle");
      const auto dc = ClassFromName(def);
      if (!dc) f.Fail("class", "unknown surface class '" + def + "'");
      opt.default_class = *dc;
      for (const char* key : {"materials", "meshes"}) {
        if (!f.Has(key)) continue;
        const YAML::Node m = f.Take(key);
        Fields mf(m, origin_, f.where() + "." + key);
        for (auto it = m.begin(); it != m.end(); ++it) {
          const std::string name = it->first.Scalar();
          const std::string cname = mf.String(name);
          const auto c = ClassFromName(cname);
          if (!c) mf.Fail(name, "unknown surface class '" + cname + "'");
          (std::string(key) == "materials" ? opt.by_material : opt.by_mesh)[name] = *c;
        }
      }
      std::string err;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(fp, ec)) {
        f.Fail("file", "mesh file not found or not a regular file: " + fp.string());
      }
      if (std::filesystem::file_size(fp, ec) > (256u << 20)) {
        f.Fail("file", "mesh file over 256 MB: " + fp.string());
      }
      if (!internal::ImportMesh(fp.string(), opt, mb, err)) f.Fail("file", err);
      if (scene_.triangles.size() == first) f.Fail("file", "mesh has no triangles: " + fp.string());
      // Obstacle truth for meshes of obstacle class: their bounding box.
      Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f), hi = -lo;
      bool any = false;
      for (size_t i = first; i < scene_.triangles.size(); ++i) {
        const auto& tr = scene_.triangles[i];
        if (tr.cls != C::kObstacle) continue;
        any = true;
        for (const auto& v : tr.v) {
          lo = lo.cwiseMin(v);
          hi = hi.cwiseMax(v);
        }
      }
      if (any) {
        ObstacleTruth t;
        t.instance = inst;
        t.kind = "mesh";
        const Vector3d c = ((lo + hi) / 2).cast<double>();
        t.center_W = ToWorld(c);
        t.size_m = (hi - lo).cast<double>();
        t.yaw_rad = yaw_;
        t.height_m = hi.z();
        scene_.truth.obstacles.push_back(t);
      }
    }
    f.Finish();
    TransformTriangles(scene_.triangles, first, yaw_, pos_);
    ElementInfo info;
    info.type = type;
    info.instance = inst;
    info.line = f.line();
    info.triangles = scene_.triangles.size() - first;
    scene_.elements.push_back(info);
  }

  std::string origin_;
  std::string base_dir_;
  Scene scene_;
  uint64_t seed_ = 1;
  uint16_t next_instance_ = 0;
  Vector3d pos_ = Vector3d::Zero();
  double yaw_ = 0;
};

}  // namespace

Scene LoadSceneFromString(const std::string& yaml, const std::string& origin,
                          const std::string& base_dir) {
  const YAML::Node root = internal::ParseYamlMap(yaml, origin, "scene");
  try {
    return Builder(origin, base_dir).Build(root);
  } catch (const YAML::Exception& e) {
    std::ostringstream m;
    m << origin << ":" << e.mark.line + 1 << ": " << e.msg;
    throw SceneError(m.str());
  }
}

Scene LoadScene(const std::string& path) {
  const std::filesystem::path p(path);
  Scene s =
      LoadSceneFromString(internal::ReadTextFile(path, "scene"), path, p.parent_path().string());
  s.source_path = path;
  return s;
}

}  // namespace wayfind::scenes
