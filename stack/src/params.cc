// Parameters: names of the plane methods, each struct's Validate(), and the YAML loader.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "wayfind/stack/params.h"

namespace wayfind::stack {

PlaneMethod PlaneMethodFromName(const std::string& name) {
  if (name == "cells") return PlaneMethod::kCells;
  if (name == "ransac") return PlaneMethod::kRansac;
  if (name == "normals") return PlaneMethod::kNormals;
  throw std::invalid_argument("unknown plane method '" + name + "' (cells, ransac, normals)");
}

const char* PlaneMethodName(PlaneMethod m) {
  switch (m) {
    case PlaneMethod::kCells:
      return "cells";
    case PlaneMethod::kRansac:
      return "ransac";
    case PlaneMethod::kNormals:
      return "normals";
  }
  return "invalid";
}

namespace {

// "name must be in [lo, hi]" unless lo <= v <= hi (NaN fails).
bool In(double v, double lo, double hi) { return v >= lo && v <= hi; }
std::string Range(const char* name, double lo, double hi) {
  std::ostringstream o;
  o << name << " must be in [" << lo << ", " << hi << "]";
  return o.str();
}
#define WAYFIND_CHECK_RANGE(field, lo, hi) \
  if (!In(field, lo, hi)) return Range(#field, lo, hi)

}  // namespace

std::string CameraParams::Validate() const {
  WAYFIND_CHECK_RANGE(height_m, 0, 5);
  WAYFIND_CHECK_RANGE(quant_m_per_m2, 0, 0.05);
  if (!(range_m > 0.5 && range_m <= 10)) return "range_m must be in (0.5, 10]";
  WAYFIND_CHECK_RANGE(attitude_offset_max_deg, 0, 20);
  if (attitude_offset_frames < 1 || attitude_offset_frames > 100000)
    return "attitude_offset_frames must be in [1, 100000]";
  return {};
}

std::string BumpParams::Validate() const {
  if (!(max_m > min_m && min_m > 0)) return "need 0 < min_m < max_m";
  WAYFIND_CHECK_RANGE(max_m, 0, 0.5);
  return {};
}

std::string PlaneParams::Validate() const {
  if (method != PlaneMethod::kCells && method != PlaneMethod::kRansac &&
      method != PlaneMethod::kNormals)
    return "method must be cells, ransac or normals";
  WAYFIND_CHECK_RANGE(cell_px, 4, 64);
  WAYFIND_CHECK_RANGE(merge_angle_deg, 0.5, 45);
  WAYFIND_CHECK_RANGE(min_region_cells, 1, 10000);
  WAYFIND_CHECK_RANGE(refine_passes, 1, 5);
  WAYFIND_CHECK_RANGE(level_fit_deg, 0, 20);
  WAYFIND_CHECK_RANGE(ransac_iterations, 0, 100000);
  WAYFIND_CHECK_RANGE(ransac_voxel_m, 0.005, 0.5);
  if (!(ransac_probability > 0 && ransac_probability < 1))
    return "ransac_probability must be in (0, 1)";
  if (!(ransac_outlier_ratio >= 0 && ransac_outlier_ratio < 0.99))
    return "ransac_outlier_ratio must be in [0, 0.99)";
  WAYFIND_CHECK_RANGE(normal_max_curvature, 1e-6, 1 / 3.0);
  WAYFIND_CHECK_RANGE(normal_vertical_deg, 0, 45);
  if (!(normal_radius_m > 0.005 && normal_radius_m < 0.5))
    return "normal_radius_m must be in (0.005, 0.5)";
  return {};
}

std::string ClassifyParams::Validate() const {
  WAYFIND_CHECK_RANGE(horizontal_deg, 0, 20);
  WAYFIND_CHECK_RANGE(vertical_deg, 0, 45);
  WAYFIND_CHECK_RANGE(ramp_min_deg, 0, 45);
  WAYFIND_CHECK_RANGE(ramp_max_deg, ramp_min_deg, 60);
  WAYFIND_CHECK_RANGE(min_wall_span_m, 0, 10);
  WAYFIND_CHECK_RANGE(ramp_min_across_m, 0, 10);
  WAYFIND_CHECK_RANGE(ramp_min_along_m, 0, 10);
  WAYFIND_CHECK_RANGE(ramp_min_along_cut_m, 0, ramp_min_along_m);
  WAYFIND_CHECK_RANGE(ramp_min_rise_cut_m, 0, 1);
  WAYFIND_CHECK_RANGE(ramp_max_gap_m, 0.05, 10);
  return {};
}

std::string StairParams::Validate() const {
  if (!(riser_min_m > 0 && riser_max_m > riser_min_m && riser_max_m <= 0.5))
    return "need 0 < riser_min_m < riser_max_m <= 0.5";
  WAYFIND_CHECK_RANGE(lane_m, 0.1, 5);
  return {};
}

std::string RampParams::Validate() const {
  WAYFIND_CHECK_RANGE(min_pixels, 0, 1e7);
  return {};
}

std::string LevelParams::Validate() const {
  WAYFIND_CHECK_RANGE(min_extent_m, 0, 10);
  WAYFIND_CHECK_RANGE(max_below_m, 0, 10);
  WAYFIND_CHECK_RANGE(landing_memory_s, 0, 60);
  return {};
}

std::string ObstacleParams::Validate() const {
  if (!(voxel_m > 0.005 && voxel_m < 0.5)) return "voxel_m must be in (0.005, 0.5)";
  WAYFIND_CHECK_RANGE(min_cluster_voxels, 1, 100000);
  WAYFIND_CHECK_RANGE(pass_near_m, 0, 20);
  WAYFIND_CHECK_RANGE(pass_far_m, 0, 20);
  if (pass_far_m > 0 && pass_far_m <= pass_near_m)
    return "pass_far_m must be 0 (the camera's range) or beyond pass_near_m";
  return {};
}

std::string DropoffParams::Validate() const {
  WAYFIND_CHECK_RANGE(lane_m, 0.05, 5);
  WAYFIND_CHECK_RANGE(min_drop_m, 0.01, 2);
  WAYFIND_CHECK_RANGE(min_points, 1, 1e7);
  return {};
}

std::string TerrainParams::Validate() const {
  if (!(cell_m >= 0.01 && cell_m <= 1)) return "cell_m must be in [0.01, 1]";
  if (!(range_m > 0.5 && range_m <= 10)) return "range_m must be in (0.5, 10]";
  if (!(range_m / cell_m <= 1000)) return "grid too fine (range_m / cell_m > 1000)";
  WAYFIND_CHECK_RANGE(bump_gradient_m, 0.001, 1);
  WAYFIND_CHECK_RANGE(obstacle_gradient_m, bump_gradient_m, 2);
  WAYFIND_CHECK_RANGE(mask_cells, 1, 61);
  return {};
}

std::string FreeParams::Validate() const {
  if (!(safety_distance_m > 0.3 && safety_distance_m <= 10))
    return "safety_distance_m must be in (0.3, 10]";
  return {};
}

std::string SmoothnessParams::Validate() const {
  if (!(r1_m > 0 && r2_m > r1_m && r2_m <= 1)) return "need 0 < r1_m < r2_m <= 1";
  WAYFIND_CHECK_RANGE(rough_sigma_m, 0, 0.5);
  WAYFIND_CHECK_RANGE(rough_noise_margin, 0, 10);
  WAYFIND_CHECK_RANGE(rough_min_area_m2, 0, 100);
  return {};
}

std::string ColorFloorParams::Validate() const {
  WAYFIND_CHECK_RANGE(min_seed_px, 1, 1e7);
  WAYFIND_CHECK_RANGE(mean_shift_spatial, 1, 100);
  WAYFIND_CHECK_RANGE(mean_shift_color, 1, 255);
  WAYFIND_CHECK_RANGE(mean_shift_levels, 0, 4);
  WAYFIND_CHECK_RANGE(hue_min, 0, 255);
  WAYFIND_CHECK_RANGE(lighting_min, -1, 1);
  WAYFIND_CHECK_RANGE(min_image_seed_share, 0, 1);
  WAYFIND_CHECK_RANGE(max_obstacle_share, 0, 1);
  WAYFIND_CHECK_RANGE(canny_low, 0, 1000);
  WAYFIND_CHECK_RANGE(canny_high, canny_low, 1000);
  WAYFIND_CHECK_RANGE(hough_votes, 1, 10000);
  WAYFIND_CHECK_RANGE(hough_min_length_frac, 0, 1);
  WAYFIND_CHECK_RANGE(min_lines, 0, 10000);
  WAYFIND_CHECK_RANGE(max_lines, min_lines, 10000);
  WAYFIND_CHECK_RANGE(min_spread, 0, 1);
  WAYFIND_CHECK_RANGE(horizon_margin_deg, 0, 45);
  WAYFIND_CHECK_RANGE(max_reach_m, 1, 100);
  return {};
}

#undef WAYFIND_CHECK_RANGE

std::string StackParams::Validate() const {
  const std::pair<const char*, std::string> checks[] = {
      {"preprocess", preprocess.Validate()}, {"camera", camera.Validate()},
      {"bumps", bumps.Validate()},           {"planes", planes.Validate()},
      {"classify", classify.Validate()},     {"stairs", stairs.Validate()},
      {"ramps", ramps.Validate()},           {"levels", levels.Validate()},
      {"obstacles", obstacles.Validate()},   {"dropoffs", dropoffs.Validate()},
      {"terrain", terrain.Validate()},       {"free", free.Validate()},
      {"smoothness", smoothness.Validate()}, {"color_floor", color_floor.Validate()}};
  for (const auto& [section, e] : checks)
    if (!e.empty()) return std::string(section) + ": " + e;
  return {};
}

namespace {

// One YAML key of a section: reads the node into its field.
struct Field {
  const char* key;
  std::function<void(const YAML::Node&)> read;
};
template <typename T>
Field F(const char* key, T& v) {
  return {key, [&v](const YAML::Node& n) { v = n.as<T>(); }};
}
struct Section {
  const char* name;
  std::vector<Field> fields;
};

std::vector<Section> Sections(StackParams& p) {
  auto& pp = p.preprocess;
  auto& cam = p.camera;
  auto& pl = p.planes;
  auto& c = p.classify;
  auto& st = p.stairs;
  auto& o = p.obstacles;
  auto& d = p.dropoffs;
  auto& t = p.terrain;
  auto& cf = p.color_floor;
  return {
      {"preprocess",
       {F("min_depth_m", pp.min_depth_m), F("max_depth_m", pp.max_depth_m),
        F("downsample", pp.downsample)}},
      {"camera",
       {F("height_m", cam.height_m), F("quant_m_per_m2", cam.quant_m_per_m2),
        F("range_m", cam.range_m), F("attitude_offset_max_deg", cam.attitude_offset_max_deg),
        F("attitude_offset_frames", cam.attitude_offset_frames)}},
      {"bumps", {F("min_m", p.bumps.min_m), F("max_m", p.bumps.max_m)}},
      {"planes",
       {{"method",
         [&pl](const YAML::Node& n) { pl.method = PlaneMethodFromName(n.as<std::string>()); }},
        F("cell_px", pl.cell_px),
        F("merge_angle_deg", pl.merge_angle_deg),
        F("min_region_cells", pl.min_region_cells),
        F("refine_passes", pl.refine_passes),
        F("level_fit_deg", pl.level_fit_deg),
        F("ransac_voxel_m", pl.ransac_voxel_m),
        F("ransac_probability", pl.ransac_probability),
        F("ransac_outlier_ratio", pl.ransac_outlier_ratio),
        F("ransac_iterations", pl.ransac_iterations),
        F("ransac_seed", pl.ransac_seed),
        F("normal_radius_m", pl.normal_radius_m),
        F("normal_max_curvature", pl.normal_max_curvature),
        F("normal_vertical_deg", pl.normal_vertical_deg),
        F("normal_wall_products", pl.normal_wall_products)}},
      {"classify",
       {F("horizontal_deg", c.horizontal_deg), F("vertical_deg", c.vertical_deg),
        F("ramp_min_deg", c.ramp_min_deg), F("ramp_max_deg", c.ramp_max_deg),
        F("min_wall_span_m", c.min_wall_span_m), F("ramp_min_across_m", c.ramp_min_across_m),
        F("ramp_min_along_m", c.ramp_min_along_m),
        F("ramp_min_along_cut_m", c.ramp_min_along_cut_m),
        F("ramp_min_rise_cut_m", c.ramp_min_rise_cut_m), F("ramp_max_gap_m", c.ramp_max_gap_m)}},
      {"stairs",
       {F("riser_min_m", st.riser_min_m), F("riser_max_m", st.riser_max_m),
        F("lane_m", st.lane_m)}},
      {"ramps", {F("min_pixels", p.ramps.min_pixels)}},
      {"levels",
       {F("min_extent_m", p.levels.min_extent_m), F("max_below_m", p.levels.max_below_m),
        F("landing_memory_s", p.levels.landing_memory_s)}},
      {"obstacles",
       {F("voxel_m", o.voxel_m), F("min_cluster_voxels", o.min_cluster_voxels),
        F("pass_near_m", o.pass_near_m), F("pass_far_m", o.pass_far_m)}},
      {"dropoffs",
       {F("lane_m", d.lane_m), F("min_drop_m", d.min_drop_m), F("min_points", d.min_points)}},
      {"terrain",
       {F("cell_m", t.cell_m), F("range_m", t.range_m), F("bump_gradient_m", t.bump_gradient_m),
        F("obstacle_gradient_m", t.obstacle_gradient_m), F("mask_cells", t.mask_cells),
        F("mask_in_window", t.mask_in_window)}},
      {"free", {F("safety_distance_m", p.free.safety_distance_m)}},
      {"smoothness",
       {F("r1_m", p.smoothness.r1_m), F("r2_m", p.smoothness.r2_m),
        F("rough_sigma_m", p.smoothness.rough_sigma_m),
        F("rough_noise_margin", p.smoothness.rough_noise_margin),
        F("rough_min_area_m2", p.smoothness.rough_min_area_m2)}},
      {"color_floor",
       {F("enabled", cf.enabled), F("min_seed_px", cf.min_seed_px),
        F("mean_shift_spatial", cf.mean_shift_spatial), F("mean_shift_color", cf.mean_shift_color),
        F("mean_shift_levels", cf.mean_shift_levels), F("hue_min", cf.hue_min),
        F("lighting_min", cf.lighting_min), F("min_image_seed_share", cf.min_image_seed_share),
        F("max_obstacle_share", cf.max_obstacle_share), F("canny_low", cf.canny_low),
        F("canny_high", cf.canny_high), F("hough_votes", cf.hough_votes),
        F("hough_min_length_frac", cf.hough_min_length_frac), F("min_lines", cf.min_lines),
        F("max_lines", cf.max_lines), F("min_spread", cf.min_spread),
        F("horizon_margin_deg", cf.horizon_margin_deg), F("max_reach_m", cf.max_reach_m)}},
  };
}

}  // namespace

StackParams LoadStackParams(const std::string& path) {
  StackParams p;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root.IsNull()) return p;
  if (!root.IsMap()) throw std::runtime_error(path + ":1: expected a map of parameter sections");
  const std::vector<Section> sections = Sections(p);
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string name = it->first.Scalar();
    auto fail = [&](const YAML::Node& at, const std::string& field, const std::string& what) {
      throw std::runtime_error(path + ":" + std::to_string(at.Mark().line + 1) + ": field '" +
                               field + "': " + what);
    };
    const Section* sec = nullptr;
    for (const auto& s : sections)
      if (name == s.name) sec = &s;
    if (!sec) fail(it->first, name, "unknown section");
    if (!it->second.IsMap()) fail(it->second, name, "expected a map of fields");
    for (auto jt = it->second.begin(); jt != it->second.end(); ++jt) {
      const std::string key = jt->first.Scalar();
      const std::string field = name + "." + key;
      const Field* f = nullptr;
      for (const auto& x : sec->fields)
        if (key == x.key) f = &x;
      if (!f) fail(jt->first, field, "unknown key");
      try {
        f->read(jt->second);
      } catch (const YAML::Exception&) {
        fail(jt->second, field, "wrong type");
      } catch (const std::invalid_argument& e) {
        fail(jt->second, field, e.what());
      }
    }
  }
  if (const std::string e = p.Validate(); !e.empty()) throw std::runtime_error(path + ": " + e);
  return p;
}

}  // namespace wayfind::stack
