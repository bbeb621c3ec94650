// wayfind-bench: the default stack per 640x480 frame on one core, and beside it, on the same
// frames in the same run, a baseline built from PCL (IntegralImageNormalEstimation +
// OrganizedMultiPlaneSegmentation for planes; VoxelGrid + SACSegmentation +
// EuclideanClusterExtraction for obstacles). Frames come from the simulator (Kinect v1 noise).
#include <pcl/features/integral_image_normal.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

#include "wayfind/sensors/image_io.h"
#include "wayfind/sim/scenario.h"
#include "wayfind/stack/stack.h"

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a) {
  return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double P95(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[std::min(v.size() - 1, v.size() * 95 / 100)];
}

struct PclResult {
  size_t planes = 0, clusters = 0;
};

PclResult PclBaseline(const wayfind::sensors::RgbdFrame& f) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr cloud(new Cloud(f.depth.width, f.depth.height));
  const auto& k = f.intrinsics;
  for (int v = 0; v < f.depth.height; ++v) {
    for (int u = 0; u < f.depth.width; ++u) {
      auto& p = cloud->at(u, v);
      const uint16_t mm = f.depth.at(u, v);
      if (!mm) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      p.z = mm * 0.001f;
      p.x = static_cast<float>((u - k.cx) / k.fx) * p.z;
      p.y = static_cast<float>((v - k.cy) / k.fy) * p.z;
    }
  }
  cloud->is_dense = false;
  PclResult res;
  // Planes.
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(0.03f);
  ne.setNormalSmoothingSize(20.0f);
  ne.setInputCloud(cloud);
  ne.compute(*normals);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(1000);
  mps.setAngularThreshold(0.05);
  mps.setDistanceThreshold(0.03);
  mps.setInputNormals(normals);
  mps.setInputCloud(cloud);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  mps.segmentAndRefine(regions);
  res.planes = regions.size();
  // Obstacles: voxel grid, floor by RANSAC, Euclidean clusters of the rest.
  Cloud::Ptr voxels(new Cloud);
  pcl::VoxelGrid<pcl::PointXYZ> vg;
  vg.setInputCloud(cloud);
  vg.setLeafSize(0.04f, 0.04f, 0.04f);
  vg.filter(*voxels);
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.03);
  seg.setMaxIterations(200);
  seg.setInputCloud(voxels);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients coeffs;
  seg.segment(*inliers, coeffs);
  Cloud::Ptr rest(new Cloud);
  pcl::ExtractIndices<pcl::PointXYZ> ex;
  ex.setInputCloud(voxels);
  ex.setIndices(inliers);
  ex.setNegative(true);
  ex.filter(*rest);
  if (!rest->empty()) {
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(rest);
    std::vector<pcl::PointIndices> clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.06);
    ec.setMinClusterSize(20);
    ec.setSearchMethod(tree);
    ec.setInputCloud(rest);
    ec.extract(clusters);
    res.clusters = clusters.size();
  }
  return res;
}

}  // namespace

int main(int argc, char** argv) {
  setenv("LP_NUM_THREADS", "1", 0);
  CLI::App app{"wayfind-bench: the stack per frame against a PCL baseline on the same frames"};
  std::string scenario = "walk_tour", json_out;
  int frames = 60;
  app.add_option("--scenario", scenario, "Scenario whose frames are used")->capture_default_str();
  app.add_option("--frames", frames, "Number of frames")->capture_default_str();
  app.add_option("--json", json_out, "Write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  using namespace wayfind;
  sim::Scenario sc;
  try {
    sc = sim::LoadScenario(scenario);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  // Frames first (not timed), every 5th of the run for variety.
  std::vector<sensors::RgbdFrame> fs;
  std::vector<sensors::ImuSample> att;
  {
    sim::ScenarioRun run(sc, true);
    sim::ScenarioRun::Output what;
    sensors::ImuSample last;
    uint64_t n = 0;
    while (static_cast<int>(fs.size()) < frames && run.Advance(what)) {
      if (what == sim::ScenarioRun::Output::kImu) {
        last = run.imu();
        continue;
      }
      if (n++ % 5) continue;
      fs.push_back(run.frame());
      att.push_back(last);
    }
  }
  stack::StackParams p;
  p.camera.height_m = sc.walker.camera_height_m;
  stack::Stack st(p);
  stack::StackParams pc = p;
  pc.color_floor.enabled = true;
  stack::Stack st_color(pc);  // the same stack with the colour floor expansion
  std::vector<double> t_stack, t_color, t_pcl;
  size_t planes = 0, clusters = 0;
  for (size_t i = 0; i < fs.size(); ++i) {
    auto t = Clock::now();
    const auto& r = st.Process(fs[i], att[i]);
    t_stack.push_back(Ms(t));
    (void)r;
    t = Clock::now();
    (void)st_color.Process(fs[i], att[i]);
    t_color.push_back(Ms(t));
    t = Clock::now();
    const PclResult pr = PclBaseline(fs[i]);
    t_pcl.push_back(Ms(t));
    planes += pr.planes;
    clusters += pr.clusters;
  }
  const double ms = Median(t_stack), pms = Median(t_pcl);
  std::cout << "frames " << fs.size() << " of " << sc.name << " (" << fs[0].depth.width << "x"
            << fs[0].depth.height << ")\n"
            << "wayfind stack   median " << ms << " ms, p95 " << P95(t_stack) << " ms\n"
            << "stack + colour  median " << Median(t_color) << " ms, p95 " << P95(t_color)
            << " ms (colour floor expansion, " << Median(t_color) / ms << "x the range stack)\n"
            << "PCL baseline    median " << pms << " ms, p95 " << P95(t_pcl) << " ms (" << planes
            << " planes, " << clusters << " clusters in all)\n"
            << "speed-up        " << pms / ms << "x\n";
  if (!json_out.empty()) {
    nlohmann::json j = {{"frames", fs.size()},   {"scenario", sc.name},
                        {"stack_median_ms", ms}, {"stack_p95_ms", P95(t_stack)},
                        {"pcl_median_ms", pms},  {"pcl_p95_ms", P95(t_pcl)},
                        {"speedup", pms / ms},   {"stack_color_median_ms", Median(t_color)}};
    sensors::WriteFileAtomic(json_out, j.dump(2) + "\n");
  }
  return 0;
}
