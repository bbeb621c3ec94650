#include "wayfind/scenes/yaml_fields.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace wayfind::scenes::internal {

YAML::Node ParseYamlMap(const std::string& text, const std::string& origin, const char* what) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream m;
    m << origin << ":" << e.mark.line + 1 << ": not valid YAML: " << e.msg;
    throw SceneError(m.str());
  }
  if (!root.IsMap()) {
    throw SceneError(origin + ":1: not a " + what + ": expected a YAML map at the top");
  }
  return root;
}

std::string ReadTextFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open " + what + " file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Fields::Fields(const YAML::Node& node, std::string origin, std::string where)
    : node_(node), origin_(std::move(origin)), where_(std::move(where)) {
  if (!node_.IsMap()) {
    std::ostringstream m;
    m << origin_ << ":" << node_.Mark().line + 1 << ": " << where_ << ": expected a map";
    throw SceneError(m.str());
  }
}

void Fields::Fail(const std::string& key, const std::string& what) const {
  std::ostringstream m;
  m << origin_ << ":" << Line(key) << ": field '" << where_ << (key.empty() ? "" : ".") << key
    << "': " << what;
  throw SceneError(m.str());
}

int Fields::Line(const std::string& key) const {
  if (!key.empty()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.Scalar() == key) {
        const auto mark = it->second.Mark();
        return (mark.line >= 0 ? mark.line : it->first.Mark().line) + 1;
      }
    }
  }
  return node_.Mark().line + 1;
}

bool Fields::Has(const std::string& key) const { return static_cast<bool>(node_[key]); }

YAML::Node Fields::Take(const std::string& key) { return Get(key, false); }

YAML::Node Fields::Get(const std::string& key, bool required) {
  used_.insert(key);
  const YAML::Node& map = node_;  // const access never inserts the key
  YAML::Node n = map[key];
  if (!n && required) Fail(key, "missing required field");
  return n;
}

double Fields::ToNumber(const std::string& key, const YAML::Node& n) const {
  if (!n.IsScalar()) Fail(key, "expected a number");
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) Fail(key, "must be finite");
  return v;
}

double Fields::Number(const std::string& key, double def) {
  const YAML::Node n = Get(key, false);
  return n ? ToNumber(key, n) : def;
}
double Fields::Number(const std::string& key) { return ToNumber(key, Get(key, true)); }

double Fields::Positive(const std::string& key, double def) {
  const double v = Number(key, def);
  if (!(v > 0)) Fail(key, "must be positive, got " + std::to_string(v));
  return v;
}
double Fields::Positive(const std::string& key) {
  const double v = Number(key);
  if (!(v > 0)) Fail(key, "must be positive, got " + std::to_string(v));
  return v;
}
double Fields::NonNegative(const std::string& key, double def) {
  const double v = Number(key, def);
  if (v < 0) Fail(key, "must not be negative, got " + std::to_string(v));
  return v;
}

int Fields::Integer(const std::string& key, int def, int lo, int hi) {
  const YAML::Node n = Get(key, false);
  if (!n) return def;
  if (!n.IsScalar()) Fail(key, "expected an integer");
  int v = 0;
  try {
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected an integer, got '" + n.Scalar() + "'");
  }
  if (v < lo || v > hi) {
    Fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  }
  return v;
}

bool Fields::Bool(const std::string& key, bool def) {
  const YAML::Node n = Get(key, false);
  if (!n) return def;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    Fail(key, "expected true or false");
  }
}

std::string Fields::String(const std::string& key, const std::string& def) {
  const YAML::Node n = Get(key, false);
  if (!n) return def;
  if (!n.IsScalar()) Fail(key, "expected a string");
  return n.Scalar();
}
std::string Fields::String(const std::string& key) {
  const YAML::Node n = Get(key, true);
  if (!n.IsScalar()) Fail(key, "expected a string");
  return n.Scalar();
}

std::string Fields::Choice(const std::string& key, const std::vector<std::string>& choices,
                           const std::string& def) {
  const std::string v = String(key, def);
  for (const auto& c : choices) {
    if (c == v) return v;
  }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  Fail(key, "'" + v + "' is not one of: " + list);
}

Eigen::Vector3d Fields::Vec3(const std::string& key, const Eigen::Vector3d& def) {
  const YAML::Node n = Get(key, false);
  if (!n) return def;
  if (!n.IsSequence() || n.size() != 3) Fail(key, "expected a list of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = ToNumber(key, n[i]);
  return v;
}
Eigen::Vector3d Fields::Vec3(const std::string& key) {
  Get(key, true);
  return Vec3(key, Eigen::Vector3d::Zero());
}

void Fields::Finish() const {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (!used_.count(k)) {
      std::ostringstream m;
      m << origin_ << ":" << it->first.Mark().line + 1 << ": field '" << where_ << "." << k
        << "': unknown key";
      throw SceneError(m.str());
    }
  }
}

}  // namespace wayfind::scenes::internal
