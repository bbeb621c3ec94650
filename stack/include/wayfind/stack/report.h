// The stack's per-frame scene report.
//
// Frames: the gravity-aligned frame G has its origin at the camera's optical centre, z up
// (against gravity), x the horizontal direction the camera looks along, y left (REP-103).
// Distances are horizontal in G, metres; bearings are radians, positive to the left.
// Per-pixel labels use the ids of docs/labels.md (0 unknown, 1 floor, 2 wall, 3 ceiling,
// 4 ramp, 5 stair tread, 6 stair riser, 7 obstacle, 8 bump).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wayfind/sensors/frames.h"
#include "wayfind/sensors/labels.h"

namespace wayfind::stack {

using Label = sensors::LabelId;  // sensors/labels.h; the stack uses 0-8 and 11 (other)
const char* LabelName(Label l);

struct Plane {
  Label cls = Label::kOther;
  Eigen::Vector3d normal_G = Eigen::Vector3d::UnitZ();  // unit, facing the camera
  double d = 0.0;                                       // normal . p + d = 0 for p in G
  Eigen::Vector3d centroid_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_G = Eigen::Vector3d::Zero(), max_G = Eigen::Vector3d::Zero();
  int pixels = 0;
  double rms_m = 0.0;
  double height_m = 0.0;  // of the centroid above the floor (when a floor is known)
};

struct StairReport {
  bool found = false;
  bool up = true;
  int steps = 0;  // steps seen beyond the floor: levels, and risers whose treads are out of sight
  double riser_m = 0.0;
  double tread_m = 0.0;     // 0 when it could not be measured
  double distance_m = 0.0;  // to the first edge
  double bearing_rad = 0.0;
  // The flight's end is in view: its last level is a landing (0.6 m deep or more), so
  // `steps` is the whole count; otherwise it is the count so far (far steps hidden by the
  // nosings, out of range or above the view).
  bool complete = false;
};

struct RampReport {
  bool found = false;
  bool up = true;
  double slope_deg = 0.0;
  double distance_m = 0.0;  // to its near edge; 0 when one stands on it
  double bearing_rad = 0.0;
};

struct ObstacleReport {
  Eigen::Vector3d center_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d min_G = Eigen::Vector3d::Zero(), max_G = Eigen::Vector3d::Zero();
  double distance_m = 0.0;  // to its nearest point
  double bearing_rad = 0.0;
  double width_m = 0.0;
  double height_m = 0.0;  // top above the floor
  int points = 0;
  // How far beside it, left (+y) and right, the camera's view reaches at its nearest
  // distance: 0 where it runs out of the image, so the room on that side is unseen.
  double seen_left_m = 1e9, seen_right_m = 1e9;
};

struct DropoffReport {
  bool found = false;
  double distance_m = 0.0;  // to where the floor ends; 0 when the floor is out of view
  double drop_m = 0.0;      // how far the ground below lies under the floor (0 if unseen)
  double bearing_rad = 0.0;
  // The ground below is one level surface (a kerb's foot, a pit's floor; not a face seen in
  // part): drop_m is its depth, not a part of one.
  bool level_below = false;
};

/// The wheelchair paper's five classes.
enum class Drivability : uint8_t { kUnknown = 0, kFloor = 1, kRamp = 2, kBump = 3, kObstacle = 4 };

/// Cells over the floor in G: cell (i, j) spans x in [x0 + i c, x0 + (i+1) c), y likewise.
struct DrivabilityGrid {
  double cell_m = 0.05;
  double x0 = 0.0, y0 = 0.0;
  int nx = 0, ny = 0;
  std::vector<Drivability> cells;  // row-major: j * nx + i
  std::vector<float> height_m;     // mean height above the floor (NaN = no data)
  Drivability at(int i, int j) const { return cells[static_cast<size_t>(j) * nx + i]; }
};

struct FreeDirections {
  bool left = false, ahead = false, right = false;
  double left_m = 0.0, ahead_m = 0.0, right_m = 0.0;  // free distance, capped at the range
};

/// The guide paper's smoothness measures over the floor: UPD in [sqrt(2)/2, 1] (1 = smooth),
/// VAR of heights (m^2, 0 = smooth), DNV in [0, 1] (0 = smooth).
struct Smoothness {
  double upd = 0.0, var = 0.0, dnv = 0.0;
  int samples = 0;
};

/// The same measures as maps: one cell per cell_px x cell_px pixels of the label grid,
/// row-major, over the ground (points within a few centimetres of the floor's height and
/// facing up); NaN elsewhere. `rough` is 1 where the cell is rough ground: VAR or DNV beyond
/// what the sensor's noise at that range explains.
struct SmoothnessMap {
  int width = 0, height = 0, cell_px = 8;
  std::vector<float> upd, var, dnv;
  // Unevenness at the r2 scale: the spread (m) of the points within r2 about their plane,
  // and the spread the sensor's noise alone would give there.
  std::vector<float> spread_m, noise_m;
  std::vector<uint8_t> rough;
};

/// A patch of rough ground (grass, gravel, broken paving) in G: its nearest point, the
/// bearing of its centre and its extent. in_path: it covers the walker's lane (0.3 m either
/// side of straight ahead) within 3 m.
struct RoughReport {
  double distance_m = 0.0;
  double bearing_rad = 0.0;
  double area_m2 = 0.0;
  double min_y_m = 0.0, max_y_m = 0.0;
  bool in_path = false;
};

/// The CPU time of the calling thread spent in each stage of one frame, in milliseconds (0
/// when the stage did not run), so that other work on the machine does not inflate it.
/// normals_ms is the part of smoothness_ms spent on normals. total_ms is the range stack
/// (every stage but the colour floor expansion, which color_ms times apart).
struct StageTimes {
  double preprocess_ms = 0, planes_ms = 0, level_ms = 0, classify_ms = 0, stairs_ms = 0,
         ramps_ms = 0, levels_ms = 0, labels_ms = 0, obstacles_ms = 0, dropoffs_ms = 0,
         terrain_ms = 0, free_ms = 0, smoothness_ms = 0, normals_ms = 0, color_ms = 0, total_ms = 0;
  struct Entry {
    const char* name;
    double ms;
  };
  /// Every stage's time with its name, in the order the stages run, then "total".
  std::vector<Entry> Entries() const {
    return {{"preprocess", preprocess_ms}, {"planes", planes_ms},
            {"level", level_ms},           {"classify", classify_ms},
            {"stairs", stairs_ms},         {"ramps", ramps_ms},
            {"levels", levels_ms},         {"labels", labels_ms},
            {"obstacles", obstacles_ms},   {"dropoffs", dropoffs_ms},
            {"terrain", terrain_ms},       {"free", free_ms},
            {"smoothness", smoothness_ms}, {"normals", normals_ms},
            {"color_floor", color_ms},     {"total", total_ms}};
  }
};

struct SceneReport {
  sensors::TimestampNs stamp_ns = 0;
  bool valid = false;          // false: the stack cannot see; `status` says why
  std::string status;          // "ok", "no depth readings", "frame empty", "no floor found", ...
  bool tilt_from_imu = false;  // else from the dominant floor plane
  Eigen::Matrix3d R_GC = Eigen::Matrix3d::Identity();
  double camera_height_m = 0.0;  // above the floor, when found
  bool floor_found = false;
  bool floor_assumed = false;  // not in view: taken at the expected camera height

  int label_width = 0, label_height = 0;
  std::vector<uint8_t> labels;  // per processed pixel, Label ids
  std::vector<Plane> planes;

  StairReport stairs;
  RampReport ramp;
  std::vector<ObstacleReport> obstacles;
  // Bumps found in this frame and in one within the last 0.5 s, about where this one is:
  // noise clears a bump's bar in one frame, rarely in two, a cable in both. The others
  // found in this frame alone are unconfirmed (a single frame, or a bump's first sight).
  std::vector<ObstacleReport> bumps;
  std::vector<ObstacleReport> unconfirmed_bumps;
  DropoffReport dropoff;
  DrivabilityGrid grid;
  FreeDirections free;
  Smoothness smoothness;
  SmoothnessMap smoothness_map;
  std::vector<RoughReport> rough;  // nearest first
  StageTimes times;

  // Colour floor expansion (when enabled and the frame has colour): the floor of range and
  // colour together on the label grid, and how far it reaches ahead on the floor plane
  // (horizontal distance in G within 15 deg of straight ahead, capped at max_reach_m; 0 = none).
  bool color_floor = false;
  std::string color_method;             // "polygonal" or "watershed"
  std::vector<uint8_t> floor_expanded;  // per label pixel, 1 = floor
  double floor_far_m = 0.0;             // with colour
  double range_floor_far_m = 0.0;       // from range alone
  // Where the floor first widens on a side beyond where it ran between walls: a junction or
  // an opening, distance ahead (-1 = none), with colour and from the range floor alone.
  double junction_m = -1.0, range_junction_m = -1.0;
  bool junction_left = false, junction_right = false;
  // How far the floor runs unbroken down a lane 0.8 m wide ahead (12 m at most).
  double lane_floor_m = 0.0, range_lane_floor_m = 0.0;
};

}  // namespace wayfind::stack
