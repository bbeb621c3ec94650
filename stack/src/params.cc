#include <yaml-cpp/yaml.h>

#include <set>
#include <stdexcept>

#include "wayfind/stack/stack.h"

namespace wayfind::stack {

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
  if (!root.IsMap()) throw std::runtime_error(path + ":1: expected a map of parameters");
  struct D {
    const char* key;
    double* v;
  };
  const D doubles[] = {{"min_depth_m", &p.preprocess.min_depth_m},
                       {"max_depth_m", &p.preprocess.max_depth_m},
                       {"merge_angle_deg", &p.merge_angle_deg},
                       {"horizontal_deg", &p.horizontal_deg},
                       {"vertical_deg", &p.vertical_deg},
                       {"normal_radius_m", &p.normal_radius_m},
                       {"normal_max_curvature", &p.normal_max_curvature},
                       {"ramp_min_deg", &p.ramp_min_deg},
                       {"ramp_max_deg", &p.ramp_max_deg},
                       {"riser_min_m", &p.riser_min_m},
                       {"riser_max_m", &p.riser_max_m},
                       {"stair_lane_m", &p.stair_lane_m},
                       {"voxel_m", &p.voxel_m},
                       {"range_m", &p.range_m},
                       {"bump_max_m", &p.bump_max_m},
                       {"bump_min_m", &p.bump_min_m},
                       {"grid_cell_m", &p.grid_cell_m},
                       {"grid_range_m", &p.grid_range_m},
                       {"bump_gradient_m", &p.bump_gradient_m},
                       {"obstacle_gradient_m", &p.obstacle_gradient_m},
                       {"safety_distance_m", &p.safety_distance_m},
                       {"smooth_r1_m", &p.smooth_r1_m},
                       {"smooth_r2_m", &p.smooth_r2_m}};
  struct I {
    const char* key;
    int* v;
  };
  const I ints[] = {{"downsample", &p.preprocess.downsample},
                    {"cell_px", &p.cell_px},
                    {"min_region_cells", &p.min_region_cells},
                    {"refine_passes", &p.refine_passes},
                    {"ransac_iterations", &p.ransac_iterations},
                    {"min_cluster_voxels", &p.min_cluster_voxels},
                    {"mask_cells", &p.mask_cells}};
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    const int line = it->second.Mark().line + 1;
    auto fail = [&](const std::string& what) {
      throw std::runtime_error(path + ":" + std::to_string(line) + ": field '" + key +
                               "': " + what);
    };
    bool known = false;
    try {
      for (const auto& d : doubles) {
        if (key == d.key) {
          *d.v = it->second.as<double>();
          known = true;
        }
      }
      for (const auto& d : ints) {
        if (key == d.key) {
          *d.v = it->second.as<int>();
          known = true;
        }
      }
      if (key == "method") {
        p.method = PlaneMethodFromName(it->second.as<std::string>());
        known = true;
      }
    } catch (const YAML::Exception&) {
      fail("wrong type");
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    if (!known) fail("unknown key");
  }
  if (const std::string e = p.Validate(); !e.empty()) throw std::runtime_error(path + ": " + e);
  return p;
}

}  // namespace wayfind::stack
