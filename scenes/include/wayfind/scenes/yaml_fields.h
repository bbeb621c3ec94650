// Validated access to a YAML map (scene and scenario files): every error names the origin,
// the line and the field;
// keys not asked for are rejected by Finish(). Throws SceneError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wayfind/scenes/scene.h"

namespace wayfind::scenes::internal {

/// Parses YAML text whose top must be a map; `what` names the document kind in messages
/// ("scene", "scenario"). Throws SceneError with the origin and line.
YAML::Node ParseYamlMap(const std::string& text, const std::string& origin, const char* what);
/// The whole file as text; throws SceneError naming the path.
std::string ReadTextFile(const std::string& path, const char* what);

/// Largest magnitude a number may have (metres, degrees, seconds, hertz).
constexpr double kMaxMagnitude = 1e6;
/// Valid UTF-8 without control characters.
bool IsCleanUtf8(const std::string& s);

/// A YAML map's fields, each asked for by name; keys given twice are refused, numbers must be
/// finite and below kMaxMagnitude, strings clean UTF-8.
class Fields {
 public:
  /// `where` is a path such as "elements[2]" used in messages.
  Fields(const YAML::Node& node, std::string origin, std::string where);

  bool Has(const std::string& key) const;
  double Number(const std::string& key, double def);
  double Number(const std::string& key);  // required
  double Positive(const std::string& key, double def);
  double Positive(const std::string& key);
  double NonNegative(const std::string& key, double def);
  int Integer(const std::string& key, int def, int lo, int hi);
  bool Bool(const std::string& key, bool def);
  std::string String(const std::string& key, const std::string& def);
  std::string String(const std::string& key);
  /// One of `choices`.
  std::string Choice(const std::string& key, const std::vector<std::string>& choices,
                     const std::string& def);
  Eigen::Vector3d Vec3(const std::string& key, const Eigen::Vector3d& def);
  Eigen::Vector3d Vec3(const std::string& key);
  /// The node under `key` (maybe null), marked as used.
  YAML::Node Take(const std::string& key);
  /// Line (1-based) of `key`'s value, or of the map when absent.
  int Line(const std::string& key) const;
  int line() const { return node_.Mark().line + 1; }
  const std::string& where() const { return where_; }

  /// Throws for any key that was never asked for.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

 private:
  YAML::Node Get(const std::string& key, bool required);
  double ToNumber(const std::string& key, const YAML::Node& n) const;
  std::string ToText(const std::string& key, const YAML::Node& n) const;

  YAML::Node node_;
  std::string origin_;
  std::string where_;
  std::set<std::string> used_;
};

}  // namespace wayfind::scenes::internal
