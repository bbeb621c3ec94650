#include "wayfind/scenes/yaml_fields.h"

#include "wayfind/sensors/safe_io.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace wayfind::scenes::internal {
using sensors::Printable;

namespace {
// Nodes a file may expand to, aliases counted each time they are used (a 35 KB file of nested
// aliases can stand for billions of nodes): far above any real scene.
constexpr long kMaxNodes = 2'000'000;

void CountNodes(const YAML::Node& n, long& budget, const std::string& origin) {
  if (--budget < 0) {
    std::ostringstream m;
    m << Printable(origin) << ":" << n.Mark().line + 1 << ": the file expands to more than "
      << kMaxNodes << " YAML nodes (aliases counted "
      << "where used)";
    throw SceneError(m.str());
  }
  if (n.IsSequence()) {
    for (const auto& c : n) CountNodes(c, budget, origin);
  } else if (n.IsMap()) {
    for (const auto& kv : n) {
      CountNodes(kv.first, budget, origin);
      CountNodes(kv.second, budget, origin);
    }
  }
}
}  // namespace

YAML::Node ParseYamlMap(const std::string& text, const std::string& origin, const char* what) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream m;
    m << Printable(origin) << ":" << e.mark.line + 1 << ": not valid YAML: " << e.msg;
    throw SceneError(m.str());
  }
  if (!root.IsMap()) {
    throw SceneError(Printable(origin) + ":1: not a " + what + ": expected a YAML map at the top");
  }
  long budget = kMaxNodes;
  CountNodes(root, budget, origin);
  return root;
}

std::string ReadTextFile(const std::string& path, const char* what) {
  try {
    sensors::RequireRegularFile(path, uintmax_t{16} << 20);
  } catch (const std::exception& e) {
    throw SceneError(std::string(e.what()) + " (" + what + " file)");
  }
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
    m << Printable(origin_) << ":" << node_.Mark().line + 1 << ": " << Printable(where_)
      << ": expected a map";
    throw SceneError(m.str());
  }
  // YAML forbids a key twice in one map; the parser keeps both and lookups see the first.
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) {
      std::ostringstream m;
      m << Printable(origin_) << ":" << it->first.Mark().line + 1 << ": " << Printable(where_)
        << ": keys must be plain names";
      throw SceneError(m.str());
    }
    if (!seen.insert(it->first.Scalar()).second) {
      std::ostringstream m;
      m << Printable(origin_) << ":" << it->first.Mark().line + 1 << ": field '"
        << Printable(where_) << "." << Printable(it->first.Scalar())
        << "': given twice (YAML keys must be unique)";
      throw SceneError(m.str());
    }
  }
}

void Fields::Fail(const std::string& key, const std::string& what) const {
  std::ostringstream m;
  m << origin_ << ":" << Line(key) << ": field '" << where_ << (key.empty() ? "" : ".") << key
    << "': " << what;
  throw SceneError(Printable(m.str(), 2000));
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
  // Scenes are metres, degrees, seconds and hertz: nothing real is a million of them, and
  // beyond float's range a value would turn into inf when stored.
  if (std::abs(v) > kMaxMagnitude) {
    Fail(key,
         "magnitude above " + std::to_string(static_cast<long>(kMaxMagnitude)) + ": " + n.Scalar());
  }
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
  return ToText(key, n);
}
std::string Fields::String(const std::string& key) { return ToText(key, Get(key, true)); }

std::string Fields::ToText(const std::string& key, const YAML::Node& n) const {
  if (!n.IsScalar()) Fail(key, "expected a string");
  const std::string& s = n.Scalar();
  if (s.size() > 4096) Fail(key, "longer than 4096 bytes");
  if (!IsCleanUtf8(s)) Fail(key, "not UTF-8 text, or has control characters");
  return s;
}

bool IsCleanUtf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return false;
      ++i;
      continue;
    }
    size_t n = 0;
    uint32_t cp = 0;
    if (c >= 0xc2 && c <= 0xdf) {
      n = 1;
      cp = c & 0x1fU;
    } else if (c >= 0xe0 && c <= 0xef) {
      n = 2;
      cp = c & 0x0fU;
    } else if (c >= 0xf0 && c <= 0xf4) {
      n = 3;
      cp = c & 0x07U;
    } else {
      return false;
    }
    if (s.size() - i <= n) return false;
    for (size_t k = 1; k <= n; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3fU);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
        (cp >= 0xd800 && cp <= 0xdfff)) {
      return false;
    }
    i += n + 1;
  }
  return true;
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
      throw SceneError(Printable(m.str(), 2000));
    }
  }
}

}  // namespace wayfind::scenes::internal
