// Evaluation of the stack against a dataset's truth (`wayfind eval`): the totals a run
// accumulates frame by frame, the per-frame measures (each a function tests can call), and
// the metrics as JSON. Truth points come in the scene's world frame W; reports are in the
// stack's gravity frame G (report.h), so each frame's pose maps W into G.
#pragma once

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/frames.h"
#include "wayfind/stack/report.h"

namespace wayfind::apps::eval {

struct Stats {
  std::vector<double> v;
  void Add(double x) { v.push_back(x); }
  double Quantile(double q) const;
  double Mean() const;
};

struct Counter {
  int hit = 0, total = 0;
  double Rate() const;
};

struct Totals {
  // Pixel confusion per class id 0..11 (truth x predicted).
  std::map<std::pair<int, int>, long> confusion;
  Counter stairs_detect, stairs_count_visible, stairs_direction, ramps_detect, obstacles_recall,
      obstacles_precision, bumps_as_bumps, bumps_precision, cable_not_obstacle, dropoffs_detect,
      frames_valid;
  // Frames with no ramp (no drop-off) within 4 m ahead: `hit` counts those reporting one.
  Counter ramps_false, dropoffs_false;
  // Frames with no stair within 4 m ahead nor stair pixels in view: `hit` counts those
  // reporting stairs.
  Counter stairs_false;
  // Frames whose stairs report calls its count whole (StairReport::complete, the count the
  // guide says aloud): `hit` counts those where it is the stair's true number of steps.
  Counter stairs_whole;
  // Rough ground on the smoothness map's cells within 3.5 m: precision (hit: true rough among
  // the cells called rough) and recall (hit: called rough among the truly rough).
  Counter rough_precision, rough_recall;
  // The drivability grid's cells against the truth (the worst truth class of the pixels in
  // each cell: obstacle, then bump, ramp, floor; walls, doors, stairs and floor 8 cm or more
  // below the camera's floor are obstacles to a wheelchair): grid[truth][predicted], classes as
  // stack::Drivability (0 unknown .. 4).
  long grid[5][5] = {};
  Stats riser_err, tread_err, stair_dist_err, slope_err, obstacle_pos_err, dropoff_dist_err;
  // The angle between the stack's up (its R_GC) and the true up, per levelled frame (deg).
  Stats level_err;
  std::map<std::string, Stats> stage_ms;
  int frames = 0;
  // Floor over the whole image (no depth needed), range only vs range + colour, by the
  // horizontal distance of each pixel's ray on the world floor plane: [0,3), [3,8), >= 8 m
  // (or above the horizon), and beyond 4 m.
  struct FloorBin {
    long truth = 0, range_pred = 0, range_tp = 0, color_pred = 0, color_tp = 0;
  };
  FloorBin by_dist[4];  // 0-3, 3-8, beyond, >4
  long color_only_tp = 0;
  std::map<std::string, int> color_methods;
};

/// One evaluated frame: what was seen, its truth and where the camera was.
struct FrameTruth {
  const sensors::RgbdFrame* frame = nullptr;
  const sensors::ColorImage* labels = nullptr;             // truth label ids in the red channel
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // set by SetPose
  Eigen::Matrix3d R_GW = Eigen::Matrix3d::Identity();      // set by SetPose
  const scenes::SceneTruth* truth = nullptr;
  int downsample = 1;  // of the report's label grid
  std::string name, stamp;
  /// The camera's pose in W, and with it G of this frame (origin at the camera, the optical
  /// axis's yaw).
  void SetPose(const Eigen::Isometry3d& X_WC_in);
  /// A world point in G of this frame.
  Eigen::Vector3d ToG(const Eigen::Vector3d& p_W) const {
    return R_GW * (p_W - X_WC.translation());
  }
};

/// Truth label id of docs/labels.md -> the stack's (door frames are walls, rough is floor).
int TruthToStack(int c);

/// Each adds one frame's figures to `T`; `verbose` (may be null) gets per-frame findings.
void AddStageTimes(const stack::SceneReport& r, Totals& T);
void AddPixels(const FrameTruth& f, const stack::SceneReport& r, double within_m, Totals& T,
               std::ostream* verbose);
void AddColorFloor(const FrameTruth& f, const stack::SceneReport& r, Totals& T);
/// The drivability grid against the truth labels, cell by cell.
void AddGrid(const FrameTruth& f, const stack::SceneReport& r, Totals& T);
/// Returns whether the frame counted for stairs (two steps within 3 m) and they were found.
Counter AddStairs(const FrameTruth& f, const stack::SceneReport& r, Totals& T,
                  std::ostream* verbose);
void AddRamps(const FrameTruth& f, const stack::SceneReport& r, Totals& T, std::ostream* verbose);
/// The levelling's error: the stack's up against the true up, when the frame was levelled.
void AddLevel(const FrameTruth& f, const stack::SceneReport& r, Totals& T, std::ostream* verbose);
void AddObjects(const FrameTruth& f, const stack::SceneReport& r, Totals& T, std::ostream* verbose);
void AddDropoffs(const FrameTruth& f, const stack::SceneReport& r, Totals& T,
                 std::ostream* verbose);

/// The metrics of the whole run (floor_whole_image when the colour floor ran).
nlohmann::json Metrics(const Totals& T, bool color_floor);
/// The table `wayfind eval` prints.
void PrintMetrics(const nlohmann::json& out, const Totals& T, double within_m,
                  const std::string& method, std::ostream& o);

/// groundtruth.txt (TUM: stamp tx ty tz qx qy qz qw): the camera's pose X_WC per stamp.
struct Pose {
  sensors::TimestampNs t;
  Eigen::Isometry3d X_WC;
};
std::vector<Pose> ReadGroundTruth(const std::string& path);
/// The pose within 1 ms of t_ns (poses rising in time), or null.
const Pose* PoseAt(const std::vector<Pose>& gt, int64_t t_ns);
/// The walker's expected camera height from a dataset's scenario.yaml (walker.camera_height,
/// else 1.0 for a wheelchair and 1.3 for a pedestrian; 1.3 when the file cannot be read).
double ScenarioCameraHeight(const std::string& scenario_yaml);

}  // namespace wayfind::apps::eval
