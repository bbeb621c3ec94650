// Parameters of the perception stack: one struct per stage, each with Validate() (empty when
// valid, else the reason). Lengths in metres, angles in degrees. StackParams gathers them;
// LoadStackParams reads them from YAML, one section per struct and one key per field.
#pragma once

#include <cstdint>
#include <string>

#include "wayfind/stack/preprocess.h"

namespace wayfind::stack {

enum class PlaneMethod {
  kCells,    // default: cell-based region growing (the idea of CAPE)
  kRansac,   // the NAVI paper: sequential RANSAC with Manhattan-world classification
  kNormals,  // the guide paper: normal-component thresholds with adaptive thresholds
};
PlaneMethod PlaneMethodFromName(const std::string& name);  // throws std::invalid_argument
const char* PlaneMethodName(PlaneMethod m);

/// The camera as worn or mounted, its depth quantisation and how far ahead its readings are
/// used.
struct CameraParams {
  double height_m = 0.0;           // expected height above the floor; 0 = unknown
  double quant_m_per_m2 = 0.0035;  // depth quantisation step / z^2 (Kinect v1: 1/8 px)
  double range_m = 4.0;  // stairs, obstacles (the pass-through) and drop-offs look this far ahead
  // The attitude sensor's up is corrected by the floor: a floor plane within this angle of
  // the sensor's up (and at the expected height when known) measures the sensor's offset, or
  // two walls facing apart when they disagree with it or no floor is in view; the median over
  // the last attitude_offset_frames such frames corrects it. 0: no correction.
  // (A few degrees of mounting and an accelerometer's 60 mg offset, 3.4 deg, on each of two
  // axes add up to 9 deg and more.)
  double attitude_offset_max_deg = 12.0;
  int attitude_offset_frames = 300;
  std::string Validate() const;
};

/// What stands above the floor but lower than max_m is a bump (a cable, a threshold), not an
/// obstacle; nearer the floor than min_m is floor. Obstacles and the terrain grid share these.
struct BumpParams {
  double min_m = 0.012;
  double max_m = 0.05;
  std::string Validate() const;
};

/// Plane segmentation (planes.cc, planes_ransac.cc, planes_normals.cc).
struct PlaneParams {
  PlaneMethod method = PlaneMethod::kCells;
  int cell_px = 8;                // cells: cell side on the processed grid
  double merge_angle_deg = 12.0;  // cells: region growing's normal agreement
  int min_region_cells = 3;       // cells: smaller regions are dropped
  int refine_passes = 2;          // cells: pixel refinement passes at region boundaries
  double level_fit_deg = 2.5;     // cells: regions within twice this of level may go level
  // ransac (NAVI): a voxel filter first, then per plane m hypotheses by formula (1),
  // m = log(1-P) / log(1-(1-e)^3): P = 99.87% and e = 60% outliers give the paper's 100.
  double ransac_voxel_m = 0.05;
  double ransac_probability = 0.9987;  // P
  double ransac_outlier_ratio = 0.6;   // e
  int ransac_iterations = 0;           // > 0: this many hypotheses instead of formula (1)
  uint64_t ransac_seed = 1;            // ransac: its generator's seed
  double normal_radius_m = 0.03;       // normals: the guide paper's search radius
  double normal_max_curvature = 0.05;  // normals: no normal where the patch bends more
  double normal_vertical_deg = 15.0;   // normals: within this of vertical is a wall normal
  bool normal_wall_products = false;   // normals: part walls by normal products (the paper)
  std::string Validate() const;
};

/// The NAVI method's hypotheses per plane: formula (1) from ransac_probability and
/// ransac_outlier_ratio (3 points a plane), unless ransac_iterations fixes them.
int RansacIterations(const PlaneParams& p);

/// Plane classes in the gravity frame (classify.cc).
struct ClassifyParams {
  double horizontal_deg = 2.5;  // tilt below this: horizontal (levelled by the IMU)
  double vertical_deg = 15.0;   // within this of vertical: vertical
  double ramp_min_deg = 2.5;    // ADA: steeper than 1:20 (2.86 deg) is a ramp
  double ramp_max_deg = 15.0;
  double min_wall_span_m = 0.8;    // a narrower vertical plane is an object's face
  double ramp_min_across_m = 0.5;  // ADA: 36 in wide
  double ramp_min_along_m = 0.5;   // along its slope: a 1:12 ramp of 40 mm runs 0.5 m
  // A ramp running out of the image's bottom (one's near end below the view, as at a crest)
  // is longer than seen: this much along, rising at least ramp_min_rise_cut_m, will do.
  double ramp_min_along_cut_m = 0.25;
  double ramp_min_rise_cut_m = 0.03;
  // Its points may leave no gap along the slope this long (and 30% of its length): a fit
  // across a kerb's shadow, of the floor's end and the lower floor, leaves one.
  double ramp_max_gap_m = 0.25;
  std::string Validate() const;
};

/// Stairs from the height histogram (stairs.cc). Building codes: risers 102-185 mm.
struct StairParams {
  double riser_min_m = 0.08, riser_max_m = 0.22;
  double lane_m = 1.0;  // half-width of the lane searched ahead (as far as camera.range_m)
  std::string Validate() const;
};

/// The ramp report (ramps.cc).
struct RampParams {
  int min_pixels = 200;  // the largest ramp plane needs this many pixels
  std::string Validate() const;
};

/// Floor at other levels (levels.cc).
struct LevelParams {
  double min_extent_m = 0.6;      // a level plane this wide both ways is floor
  double max_below_m = 3.0;       // down to this far below the floor one stands on
  double landing_memory_s = 3.0;  // stairs going up seen this recently make landings floor
  std::string Validate() const;
};

/// Obstacles and bumps by voxel clustering (obstacles.cc; the obstacle paper's chain).
struct ObstacleParams {
  double voxel_m = 0.04;
  int min_cluster_voxels = 3;
  // The pass-through: points this far ahead (x in G) are candidates. pass_far_m 0 is
  // camera.range_m; the obstacle paper's wheelchair used 0.5-1.4 m.
  double pass_near_m = 0.2;
  double pass_far_m = 0;
  std::string Validate() const;
};

/// Drop-offs: where the floor ends and ground lies lower (dropoffs.cc).
struct DropoffParams {
  double lane_m = 0.4;       // half-width of the lane ahead
  double min_drop_m = 0.08;  // ground this far below the floor is lower
  int min_points = 30;       // of lower ground beyond the edge
  std::string Validate() const;
};

/// The wheelchair paper's drivability grid and the bumps it shows (terrain.cc); bumps by
/// BumpParams, ramps steeper than classify.ramp_min_deg.
struct TerrainParams {
  double cell_m = 0.05;
  double range_m = 4.0;  // the grid's reach ahead
  double bump_gradient_m = 0.015;
  double obstacle_gradient_m = 0.10;
  int mask_cells = 15;  // the connected averaging mask's side, in cells
  // Grow the mask through floor inside the window only, as the paper does (its code: 1 cm
  // cells, mask_cells 30); by default floor connected anywhere in the grid counts.
  bool mask_in_window = false;
  std::string Validate() const;
};

/// Free directions (free_directions.cc; NAVI).
struct FreeParams {
  double safety_distance_m = 2.0;  // a direction is free this far
  std::string Validate() const;
};

/// The guide paper's smoothness measures (smoothness.cc).
struct SmoothnessParams {
  double r1_m = 0.03, r2_m = 0.10;  // the two normal radii
  // A cell is rough where the spread of the ground within r2 about its plane, beyond the
  // sensor's noise at that range (times rough_noise_margin), exceeds rough_sigma_m (median over the
  // cell and its neighbours); a patch of rough cells counts from rough_min_area_m2. Bumps, ramps
  // and low objects inside a patch are its unevenness, not reported apart.
  double rough_sigma_m = 0.006;
  // Real sensors are noisier than the stack's model (Nguyen's): the noise is taken this many
  // times the model's.
  double rough_noise_margin = 1.5;
  double rough_min_area_m2 = 0.15;
  std::string Validate() const;
};

/// Colour floor expansion (the NAVI paper, Section II-B; color_floor.cc). Off by default: it
/// costs more than the range stack; `wayfind eval` measures both.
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
  std::string Validate() const;
};

struct StackParams {
  PreprocessParams preprocess{0.4, 8.0, 2};
  CameraParams camera;
  BumpParams bumps;
  PlaneParams planes;
  ClassifyParams classify;
  StairParams stairs;
  RampParams ramps;
  LevelParams levels;
  ObstacleParams obstacles;
  DropoffParams dropoffs;
  TerrainParams terrain;
  FreeParams free;
  SmoothnessParams smoothness;
  ColorFloorParams color_floor;

  std::string Validate() const;  // empty when valid, else "section: reason"
};

/// Reads parameters from a YAML file: a map of sections named as the fields of StackParams
/// (`planes:`, `stairs:`, ...), each a map of that struct's fields; `planes.method` is a name.
/// Missing keys keep their defaults. Throws std::runtime_error naming the file, the line and
/// the field of an unknown key, a wrong type or an invalid value.
StackParams LoadStackParams(const std::string& path);

}  // namespace wayfind::stack
