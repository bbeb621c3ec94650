#include "wayfind/scenes/truth_io.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>

namespace wayfind::scenes {
namespace {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Reading: every field named in its error.
struct Reader {
  std::string path;
  [[noreturn]] void Fail(const std::string& field, const std::string& why) const {
    throw std::runtime_error(path + ": field '" + field + "': " + why);
  }
  const json& At(const json& j, const std::string& key, const std::string& field) const {
    if (!j.is_object() || !j.contains(key)) Fail(field + key, "missing");
    return j.at(key);
  }
  double Num(const json& j, const std::string& key, const std::string& f) const {
    const json& v = At(j, key, f);
    if (!v.is_number()) Fail(f + key, "expected a number");
    return v.get<double>();
  }
  Eigen::Vector3d Vec3(const json& j, const std::string& key, const std::string& f) const {
    const json& v = At(j, key, f);
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      Fail(f + key, "expected [x, y, z]");
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  Eigen::Vector3d Vec3(const json& list, size_t k, const std::string& f) const {
    const json& v = list[k];
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      Fail(f + "[" + std::to_string(k) + "]", "expected [x, y, z]");
    return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  }
  std::string Str(const json& j, const std::string& key, const std::string& f) const {
    const json& v = At(j, key, f);
    if (!v.is_string()) Fail(f + key, "expected a string");
    return v.get<std::string>();
  }
  bool Up(const json& j, const std::string& f) const {
    const std::string d = Str(j, "direction", f);
    if (d != "up" && d != "down") Fail(f + "direction", "expected up or down");
    return d == "up";
  }
  const json& List(const json& root, const std::string& key) const {
    static const json empty = json::array();
    if (!root.contains(key)) return empty;
    if (!root[key].is_array()) Fail(key, "expected a list");
    return root[key];
  }
};

}  // namespace

std::string TruthJsonText(const std::string& scene_name, const SceneTruth& truth,
                          const std::vector<Mover>& people) {
  json j;
  j["frame"] = "world W of the scene: x forward, y left, z up; metres";
  j["scene"] = scene_name;
  j["stairs"] = json::array();
  for (const auto& t : truth.stairs) {
    j["stairs"].push_back({{"instance", t.instance},
                           {"steps", t.steps},
                           {"riser_m", t.riser_m},
                           {"tread_m", t.tread_m},
                           {"width_m", t.width_m},
                           {"nosing_m", t.nosing_m},
                           {"direction", t.up ? "up" : "down"},
                           {"first_edge_W", Vec(t.first_edge_W)},
                           {"direction_W", Vec(t.direction_W)}});
  }
  j["ramps"] = json::array();
  for (const auto& r : truth.ramps) {
    j["ramps"].push_back({{"instance", r.instance},
                          {"slope_deg", r.slope_deg},
                          {"rise_m", r.rise_m},
                          {"run_m", r.run_m},
                          {"width_m", r.width_m},
                          {"direction", r.up ? "up" : "down"},
                          {"start_W", Vec(r.start_W)},
                          {"end_W", Vec(r.end_W)}});
  }
  j["obstacles"] = json::array();
  for (const auto& o : truth.obstacles) {
    j["obstacles"].push_back({{"instance", o.instance},
                              {"kind", o.kind},
                              {"center_W", Vec(o.center_W)},
                              {"size_m", Vec(o.size_m)},
                              {"yaw_rad", o.yaw_rad},
                              {"height_m", o.height_m},
                              {"traversable", o.traversable}});
  }
  j["dropoffs"] = json::array();
  for (const auto& d : truth.dropoffs) {
    j["dropoffs"].push_back({{"instance", d.instance},
                             {"kind", d.kind},
                             {"edge_a_W", Vec(d.edge_a_W)},
                             {"edge_b_W", Vec(d.edge_b_W)},
                             {"drop_m", d.drop_m}});
  }
  if (!people.empty()) {
    static const char* kModes[] = {"back_and_forth", "loop", "once"};
    j["people"] = json::array();
    for (const auto& m : people) {
      json path = json::array();
      for (const auto& p : m.path_W) path.push_back(Vec(p));
      j["people"].push_back({{"instance", m.instance},
                             {"path_W", path},
                             {"speed_mps", m.speed_mps},
                             {"start_s", m.start_s},
                             {"mode", kModes[static_cast<int>(m.mode)]},
                             {"radius_m", m.radius_m},
                             {"height_m", m.height_m}});
    }
  }
  return j.dump(2) + "\n";
}

SceneTruth ReadTruthJson(const std::string& path, std::vector<Mover>* people) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  json root;
  try {
    in >> root;
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
  const Reader R{path};
  if (!root.is_object()) R.Fail("(top)", "expected an object");
  SceneTruth t;
  for (size_t i = 0; i < R.List(root, "stairs").size(); ++i) {
    const json& j = root["stairs"][i];
    const std::string f = "stairs[" + std::to_string(i) + "].";
    StairTruth s;
    s.steps = static_cast<int>(R.Num(j, "steps", f));
    s.riser_m = R.Num(j, "riser_m", f);
    s.tread_m = R.Num(j, "tread_m", f);
    s.width_m = R.Num(j, "width_m", f);
    s.up = R.Up(j, f);
    s.first_edge_W = R.Vec3(j, "first_edge_W", f);
    s.direction_W = R.Vec3(j, "direction_W", f);
    if (j.contains("nosing_m")) s.nosing_m = R.Num(j, "nosing_m", f);
    t.stairs.push_back(s);
  }
  for (size_t i = 0; i < R.List(root, "ramps").size(); ++i) {
    const json& j = root["ramps"][i];
    const std::string f = "ramps[" + std::to_string(i) + "].";
    RampTruth r;
    r.slope_deg = R.Num(j, "slope_deg", f);
    r.rise_m = R.Num(j, "rise_m", f);
    r.run_m = R.Num(j, "run_m", f);
    r.width_m = R.Num(j, "width_m", f);
    r.up = R.Up(j, f);
    r.start_W = R.Vec3(j, "start_W", f);
    r.end_W = R.Vec3(j, "end_W", f);
    t.ramps.push_back(r);
  }
  for (size_t i = 0; i < R.List(root, "obstacles").size(); ++i) {
    const json& j = root["obstacles"][i];
    const std::string f = "obstacles[" + std::to_string(i) + "].";
    ObstacleTruth o;
    o.kind = R.Str(j, "kind", f);
    o.center_W = R.Vec3(j, "center_W", f);
    o.size_m = R.Vec3(j, "size_m", f);
    if (j.contains("yaw_rad")) o.yaw_rad = R.Num(j, "yaw_rad", f);
    o.height_m = R.Num(j, "height_m", f);
    const json& tr = R.At(j, "traversable", f);
    if (!tr.is_boolean()) R.Fail(f + "traversable", "expected true or false");
    o.traversable = tr.get<bool>();
    t.obstacles.push_back(o);
  }
  for (size_t i = 0; i < R.List(root, "dropoffs").size(); ++i) {
    const json& j = root["dropoffs"][i];
    const std::string f = "dropoffs[" + std::to_string(i) + "].";
    DropoffTruth d;
    d.kind = R.Str(j, "kind", f);
    d.edge_a_W = R.Vec3(j, "edge_a_W", f);
    d.edge_b_W = R.Vec3(j, "edge_b_W", f);
    d.drop_m = R.Num(j, "drop_m", f);
    t.dropoffs.push_back(d);
  }
  for (size_t i = 0; people && i < R.List(root, "people").size(); ++i) {
    const json& j = root["people"][i];
    const std::string f = "people[" + std::to_string(i) + "].";
    Mover m;
    m.instance = static_cast<uint16_t>(R.Num(j, "instance", f));
    const json& pts = R.At(j, "path_W", f);
    if (!pts.is_array() || pts.size() < 2) R.Fail(f + "path_W", "expected 2 or more points");
    for (size_t k = 0; k < pts.size(); ++k) m.path_W.push_back(R.Vec3(pts, k, f + "path_W"));
    m.speed_mps = R.Num(j, "speed_mps", f);
    m.start_s = R.Num(j, "start_s", f);
    const std::string mode = R.Str(j, "mode", f);
    if (mode != "back_and_forth" && mode != "loop" && mode != "once")
      R.Fail(f + "mode", "expected back_and_forth, loop or once");
    m.mode = mode == "loop"   ? Mover::Mode::kLoop
             : mode == "once" ? Mover::Mode::kOnce
                              : Mover::Mode::kBackAndForth;
    m.radius_m = R.Num(j, "radius_m", f);
    m.height_m = R.Num(j, "height_m", f);
    if (!(m.speed_mps > 0 && m.speed_mps <= 3 && m.radius_m > 0 && m.height_m > 0))
      R.Fail(f + "speed_mps", "speed, radius and height must be positive (speed at most 3)");
    people->push_back(m);
  }
  return t;
}

}  // namespace wayfind::scenes
