// The perception stack: RGB-D frame + latest attitude sample -> SceneReport.
// Sees only sensors/ types, so the same code runs on the simulator and on a real camera.
// Per-pixel and per-grid-cell buffers are allocated on the first frame and reused; what
// Process() still allocates is small and bounded (lists of planes, clusters, stair levels).
// Keeps a little state between frames: stairs going up seen in the last 3 s (their riser),
// so that from on them the landing stays floor.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "wayfind/sensors/frames.h"
#include "wayfind/stack/preprocess.h"
#include "wayfind/stack/report.h"

namespace wayfind::stack {

enum class PlaneMethod {
  kCells,    // default: cell-based region growing (the idea of CAPE)
  kRansac,   // the NAVI paper: sequential RANSAC with Manhattan-world classification
  kNormals,  // the guide paper: normal-component thresholds with adaptive thresholds
};
PlaneMethod PlaneMethodFromName(const std::string& name);  // throws std::invalid_argument
const char* PlaneMethodName(PlaneMethod m);

/// Colour floor expansion (the NAVI paper, Section II-B). Off by default: it costs more than
/// the range stack; `wayfind eval` measures both.
struct ColorFloorParams {
  bool enabled = false;
  int min_seed_px = 50;             // range floor pixels needed to start
  double mean_shift_spatial = 6.0;  // pyramid mean-shift window radius (grid pixels)
  double mean_shift_color = 18.0;   // colour window radius
  int mean_shift_levels = 1;
  double hue_min = 30;                // back-projection value (0-255) of a colour seed
  double lighting_min = 0.3;          // formula 3 correlation a colour-seeded region needs
  double min_image_seed_share = 0.2;  // of a region's pixels, to count without range seeds
  double max_obstacle_share = 0.02;   // range obstacle pixels a floor region may hold
  double canny_low = 30, canny_high = 90;
  int hough_votes = 30;
  double hough_min_length_frac = 0.08;  // of the grid width
  int min_lines = 6, max_lines = 80;    // polygonal segmentation between these,
  double min_spread = 0.4;              // and lines touching this share of 4x4 blocks
  double horizon_margin_deg = 0.5;      // floor only below the horizon by this much
  double max_reach_m = 20.0;            // reported reach is capped here
};

struct StackParams {
  ColorFloorParams color_floor;
  PreprocessParams preprocess{0.4, 8.0, 2};
  PlaneMethod method = PlaneMethod::kCells;
  // Planes
  int cell_px = 8;                // cell side on the processed grid
  double merge_angle_deg = 12.0;  // region growing: normal agreement
  int min_region_cells = 3;
  int refine_passes = 2;               // pixel refinement passes at region boundaries
  double normal_radius_m = 0.03;       // normals method: the guide paper's search radius
  double normal_max_curvature = 0.05;  // normals method: no normal where the patch bends more
  double horizontal_deg = 2.5;         // tilt below this: horizontal (levelled by the IMU)
  double vertical_deg = 15.0;          // within this of vertical: vertical
  double ramp_min_deg = 2.5;           // ADA: steeper than 1:20 (2.86 deg) is a ramp
  double ramp_max_deg = 15.0;
  int ransac_iterations = 200;
  double quant_m_per_m2 = 0.0035;  // depth quantisation step / z^2 (Kinect v1: 1/8 px)
  double camera_height_m = 0.0;    // expected height above the floor; 0 = unknown
  uint64_t ransac_seed = 1;
  // Stairs (building codes: risers 102-185 mm, treads >= 279 mm)
  double riser_min_m = 0.08, riser_max_m = 0.22;
  double stair_lane_m = 1.0;  // half-width of the lane searched ahead
  // Obstacles (the obstacle paper's chain)
  double voxel_m = 0.04;
  double range_m = 4.0;      // pass-through ahead
  double bump_max_m = 0.05;  // lower clusters are bumps, higher obstacles
  double bump_min_m = 0.012;
  int min_cluster_voxels = 3;
  // Terrain (the wheelchair paper)
  double grid_cell_m = 0.05;
  double grid_range_m = 4.0;
  double bump_gradient_m = 0.015;
  double obstacle_gradient_m = 0.10;
  int mask_cells = 15;
  // Guidance
  double safety_distance_m = 2.0;  // NAVI: free directions within 2 m
  // Smoothness (the guide paper)
  double smooth_r1_m = 0.03, smooth_r2_m = 0.10;

  std::string Validate() const;  // empty when valid
};

/// Reads parameters from a YAML file; keys are the field names above, plus `method`.
/// Throws std::runtime_error naming the file, the line and the field.
StackParams LoadStackParams(const std::string& path);

class Stack {
 public:
  explicit Stack(const StackParams& params = {});
  ~Stack();
  /// Processes one frame. `imu` is the latest attitude sample (roll/pitch of the camera
  /// body frame, REP-103), or nullopt when there is none: gravity then comes from the
  /// dominant floor plane. The report stays valid until the next call.
  const SceneReport& Process(const sensors::RgbdFrame& frame,
                             const std::optional<sensors::ImuSample>& imu);
  const StackParams& params() const { return params_; }
  /// The organized cloud in G of the last frame (NaN where invalid).
  const std::vector<Eigen::Vector3f>& cloud_G() const;

 private:
  StackParams params_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wayfind::stack
