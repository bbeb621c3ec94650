// Scenes: worlds built from procedural elements and meshes, with ground truth.
//
// World frame W (REP-103): x forward, y left, z up, metres. An element's `position` is its
// origin in W and `yaw_deg` its rotation about +z (degrees, counter-clockwise seen from above).
// Every triangle carries a SurfaceClass and an instance id; the class ids below are the label
// format of rendered label images and of datasets (docs/labels.md).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "wayfind/sensors/labels.h"

namespace wayfind::scenes {

/// Ground-truth class ids. Stable: they are written into label images.
using SurfaceClass = sensors::LabelId;  // sensors/labels.h: ids 0 (background) to 10
inline constexpr int kNumClasses = 11;

std::string_view ClassName(SurfaceClass c);
/// Parses a class name ("floor", "stair_tread", ...); nullopt when unknown.
std::optional<SurfaceClass> ClassFromName(std::string_view name);

/// Procedural texture of a surface for the colour camera.
enum class Texture : uint8_t { kNone = 0, kChecker = 1, kSpeckle = 2, kCarpet = 3, kStripes = 4 };
std::optional<Texture> TextureFromName(std::string_view name);

struct Material {
  Eigen::Vector3f color{0.7f, 0.7f, 0.7f};  // linear RGB in [0, 1]
  Texture texture = Texture::kNone;
  float texture_scale = 0.3f;  // metres per texture period
  float gloss = 0.0f;          // 0 matte .. 1 polished: strength of the lights' reflections
};

/// A ceiling light at `position_W` (world frame W), shining down: it lights what it sees and
/// casts shadows (the renderer's shadow map covers 70 deg around straight down). A scene
/// without lights gets the renderer's ambient-and-headlamp shading.
struct Light {
  Eigen::Vector3f position_W = Eigen::Vector3f(0, 0, 2.5f);
  float intensity = 1.0f;
};

/// One triangle in the world frame W, counter-clockwise seen from its front side.
struct Triangle {
  Eigen::Vector3f v[3];
  SurfaceClass cls = SurfaceClass::kBackground;
  uint16_t instance = 0;  // 0 = none; one id per element (and per mesh part)
  uint16_t material = 0;  // index into Scene::materials
};

struct Pose2 {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

// ---- Analytic truth, all in the world frame W. ----

struct StairTruth {
  uint16_t instance = 0;
  int steps = 0;         // number of risers
  double riser_m = 0.0;  // height of one step
  double tread_m = 0.0;  // depth of one tread
  double width_m = 0.0;
  double nosing_m = 0.0;
  bool up = true;                // seen when walking along `direction_W`
  Eigen::Vector3d first_edge_W;  // centre of the first edge met walking along direction_W:
                                 // bottom of the first riser (up) or the top nosing (down)
  Eigen::Vector3d direction_W;   // horizontal unit vector of travel onto the stair

  /// Centre of the top edge in W, where the stair goes down from: the top nosing of a stair
  /// going down, the last riser's top of one going up.
  Eigen::Vector3d TopEdgeW() const {
    return up ? first_edge_W + direction_W * (steps - 1) * tread_m +
                    Eigen::Vector3d(0, 0, steps * riser_m)
              : first_edge_W;
  }
};

struct RampTruth {
  uint16_t instance = 0;
  double slope_deg = 0.0;
  double rise_m = 0.0;
  double run_m = 0.0;
  double width_m = 0.0;
  bool up = true;
  Eigen::Vector3d start_W;  // centre of the lower (up) or upper (down) edge where it begins
  Eigen::Vector3d end_W;    // centre of the far edge
};

struct ObstacleTruth {
  uint16_t instance = 0;
  std::string kind;          // "box", "cylinder", "bump", "mesh"
  Eigen::Vector3d center_W;  // centre of the bounding box
  Eigen::Vector3d size_m;    // extent along the element's own x, y, z
  double yaw_rad = 0.0;
  double height_m = 0.0;     // top above the floor it stands on
  bool traversable = false;  // bumps: true
};

struct DropoffTruth {
  uint16_t instance = 0;
  std::string kind;          // "edge" or "hole"
  Eigen::Vector3d edge_a_W;  // the edge (for a hole: its nearest side) as a segment
  Eigen::Vector3d edge_b_W;
  double drop_m = 0.0;
};

struct SceneTruth {
  std::vector<StairTruth> stairs;
  std::vector<RampTruth> ramps;
  std::vector<ObstacleTruth> obstacles;  // bumps included, with traversable = true
  std::vector<DropoffTruth> dropoffs;
};

struct ElementInfo {
  std::string type;
  uint16_t instance = 0;
  int line = 0;  // 1-based line in the scene file
  size_t triangles = 0;
};

/// A person walking a path (scene element `person`): the only thing in a scene that moves.
/// Its body is drawn at time t (seconds since the start of the run) with swinging legs; it is
/// class kObstacle with its own instance id. Frame: the path is in W, z the floor under it.
struct Mover {
  enum class Mode { kBackAndForth, kLoop, kOnce };
  uint16_t instance = 0;
  uint16_t material = 0;
  std::vector<Eigen::Vector3d> path_W;  // two or more waypoints
  double speed_mps = 1.2;
  double start_s = 0.0;  // stands at the first waypoint until then
  Mode mode = Mode::kBackAndForth;
  double radius_m = 0.22;  // half the shoulder width
  double height_m = 1.7;
  int line = 0;

  /// Position on the floor and heading at time t.
  Pose2 PoseAt(double t) const;
  /// The body at time t, in W, appended to `out`.
  void AppendTriangles(double t, std::vector<Triangle>& out) const;
  /// Its bounding box at time t as obstacle truth (kind "person").
  ObstacleTruth TruthAt(double t) const;
};

/// A built scene: immutable triangles, materials, truth and named poses.
constexpr int kMaxLights = 2;

struct Scene {
  std::string name;
  std::string description;
  std::string source_path;  // file it was loaded from, if any
  std::vector<Triangle> triangles;
  std::vector<Material> materials;
  std::vector<Light> lights;  // at most kMaxLights
  SceneTruth truth;
  std::map<std::string, Pose2> poses;  // "start", "goal", ...
  std::vector<ElementInfo> elements;
  std::vector<Mover> movers;  // people walking; not in `triangles` or `truth`

  /// Obstacle truth at time t: the static obstacles, then every mover where it is then.
  std::vector<ObstacleTruth> ObstaclesAt(double t) const;

  /// Axis-aligned bounds of all triangles in W.
  void Bounds(Eigen::Vector3f& lo, Eigen::Vector3f& hi) const;
  /// Triangle count per class.
  std::vector<size_t> ClassHistogram() const;
};

/// Thrown for bad scene input: the message names the file, the line and the field.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Loads and builds a scene file. Mesh paths are relative to the file. Throws SceneError.
Scene LoadScene(const std::string& path);
/// Builds a scene from YAML text; `origin` names the text in messages, `base_dir` resolves meshes.
Scene LoadSceneFromString(const std::string& yaml, const std::string& origin,
                          const std::string& base_dir);

/// Writes the triangles as Wavefront OBJ with one `usemtl <class name>` per class and an
/// `o inst<id>` object per instance, plus a sibling .mtl file with the material colours.
void ExportObj(const Scene& scene, const std::string& obj_path);

/// Human-readable summary (elements, triangle counts by class, truth, poses).
std::string Summarize(const Scene& scene);

/// Directory holding the bundled scenes: $WAYFIND_SCENE_DIR, else next to the executable
/// (../share/wayfind/scenes), else the source tree's scenes/data. Empty when none exists.
std::string BundledSceneDir();
/// Names (file stems) of bundled scenes, sorted.
std::vector<std::string> ListBundledScenes();
/// A path, or the name of a bundled scene, to a loadable path. Throws SceneError if neither.
std::string ResolveScene(const std::string& path_or_name);

}  // namespace wayfind::scenes
