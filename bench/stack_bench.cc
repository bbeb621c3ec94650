// wayfind-bench: the default stack per 640x480 frame on one core, and beside it, on the same
// frames in the same run, baselines built from PCL: planes by IntegralImageNormalEstimation +
// OrganizedMultiPlaneSegmentation (as PCL's tutorial shows), obstacles by VoxelGrid +
// SACSegmentation + EuclideanClusterExtraction. Each baseline runs twice: on the very cloud
// the stack works on (the stack's own DepthToCloud, downsampled as the stack is: equal input)
// and on the full-resolution cloud. All times are the thread's CPU time; building the PCL
// clouds is not timed. Frames come from the simulator (Kinect v1 noise). PCL runs with one
// OpenMP thread, as the stack runs on one core.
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

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <map>

#include "wayfind/sensors/image_io.h"
#include "wayfind/sim/scenario.h"
#include "wayfind/stack/stack.h"

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// This thread's CPU time, in ms.
double ThreadMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(v.size() * q))];
}

// An organized PCL cloud of `c` (NaN where invalid, as the stack's cloud is).
Cloud::Ptr ToPcl(const wayfind::stack::OrganizedCloud& c) {
  Cloud::Ptr cloud(new Cloud(c.width, c.height));
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3f& q = c.points_C[static_cast<size_t>(v) * c.width + u];
      cloud->at(u, v) = pcl::PointXYZ(q.x(), q.y(), q.z());
    }
  }
  cloud->is_dense = false;
  return cloud;
}

// Planes: integral-image normals, then organized multi-plane segmentation. `scale` is the
// grid's downsampling, so that the smoothing window and the smallest plane cover the same
// part of the scene on either grid.
size_t PclPlanes(const Cloud::Ptr& cloud, int scale) {
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
  ne.setMaxDepthChangeFactor(0.03f);
  ne.setNormalSmoothingSize(20.0f / scale);
  ne.setInputCloud(cloud);
  ne.compute(*normals);
  pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
  mps.setMinInliers(1000 / (scale * scale));
  mps.setAngularThreshold(0.05);
  mps.setDistanceThreshold(0.03);
  mps.setInputNormals(normals);
  mps.setInputCloud(cloud);
  std::vector<pcl::PlanarRegion<pcl::PointXYZ>,
              Eigen::aligned_allocator<pcl::PlanarRegion<pcl::PointXYZ>>>
      regions;
  mps.segmentAndRefine(regions);
  return regions.size();
}

// Obstacles: voxel grid, the floor by RANSAC, Euclidean clusters of the rest.
size_t PclObstacles(const Cloud::Ptr& cloud) {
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
  if (rest->empty()) return 0;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(rest);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(0.06);
  ec.setMinClusterSize(20);
  ec.setSearchMethod(tree);
  ec.setInputCloud(rest);
  ec.extract(clusters);
  return clusters.size();
}

// Runs `f`, adds its CPU time to `ms` and returns its result.
template <typename F>
auto Timed(std::vector<double>& ms, F&& f) {
  const double t = ThreadMs();
  auto r = f();
  ms.push_back(ThreadMs() - t);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // One core for everyone: PCL's OpenMP threads would spin-wait on this thread's clock, and
  // libgomp reads OMP_NUM_THREADS when it loads, so the program restarts itself with it set.
  if (!std::getenv("OMP_NUM_THREADS")) {
    setenv("OMP_NUM_THREADS", "1", 1);
    execv("/proc/self/exe", argv);  // on failure, go on as we are
  }
  setenv("LP_NUM_THREADS", "1", 0);
  CLI::App app{"wayfind-bench: the stack per frame against a PCL baseline on the same frames"};
  std::string scenario = "walk_tour", json_out;
  int frames = 60, stack_only = 0;
  app.add_option("--scenario", scenario, "Scenario whose frames are used")->capture_default_str();
  app.add_option("--frames", frames, "Number of frames")->capture_default_str();
  app.add_option("--stack-only", stack_only,
                 "Run only the stack, this many times over the frames (warm; for profiling), "
                 "and print its stage medians");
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
  stack::PreprocessParams full = p.preprocess;
  full.downsample = 1;
  const int ds = p.preprocess.downsample;
  std::map<std::string, std::vector<double>> stage;  // the stack's own stage times
  // Each stage's median, in the stack's order, the total and the colour floor apart.
  auto print_stages = [&] {
    for (const auto& e : st.Process(fs[0], att[0]).times.Entries()) {
      const std::string n = e.name;
      if (n == "total" || n == "color_floor") continue;
      std::cout << " " << n << " " << Quantile(stage[n], 0.5);
    }
  };
  if (stack_only > 0) {
    for (int k = 0; k < stack_only; ++k) {
      for (size_t i = 0; i < fs.size(); ++i) {
        for (const auto& e : st.Process(fs[i], att[i]).times.Entries())
          stage[e.name].push_back(e.ms);
      }
    }
    std::cout << "the stack alone, " << stack_only << " x " << fs.size() << " frames of " << sc.name
              << ", thread CPU time, median ms: range stack " << Quantile(stage["total"], 0.5)
              << "\n  stages:";
    print_stages();
    std::cout << "\n";
    return 0;
  }
  std::vector<double> color, pcl_planes_eq, pcl_obst_eq, pcl_eq, pcl_planes_full, pcl_obst_full,
      pcl_full;
  size_t planes_eq = 0, planes_full = 0, clusters_eq = 0, clusters_full = 0, stack_planes = 0;
  stack::OrganizedCloud c;
  for (size_t i = 0; i < fs.size(); ++i) {
    const auto& r = st.Process(fs[i], att[i]);
    for (const auto& e : r.times.Entries()) stage[e.name].push_back(e.ms);
    stack_planes += r.planes.size();
    const auto& rc = st_color.Process(fs[i], att[i]);
    if (rc.color_floor) color.push_back(rc.times.color_ms);  // when the floor was seen
    stack::DepthToCloud(fs[i].depth, fs[i].intrinsics, p.preprocess, c);
    const Cloud::Ptr eq = ToPcl(c);
    planes_eq += Timed(pcl_planes_eq, [&] { return PclPlanes(eq, ds); });
    clusters_eq += Timed(pcl_obst_eq, [&] { return PclObstacles(eq); });
    pcl_eq.push_back(pcl_planes_eq.back() + pcl_obst_eq.back());
    stack::DepthToCloud(fs[i].depth, fs[i].intrinsics, full, c);
    const Cloud::Ptr fc = ToPcl(c);
    planes_full += Timed(pcl_planes_full, [&] { return PclPlanes(fc, 1); });
    clusters_full += Timed(pcl_obst_full, [&] { return PclObstacles(fc); });
    pcl_full.push_back(pcl_planes_full.back() + pcl_obst_full.back());
  }
  const double total = Quantile(stage["total"], 0.5), planes = Quantile(stage["planes"], 0.5),
               obst = Quantile(stage["obstacles"], 0.5);
  const double med_planes_eq = Quantile(pcl_planes_eq, 0.5), med_eq = Quantile(pcl_eq, 0.5),
               med_obst_eq = Quantile(pcl_obst_eq, 0.5), med_full = Quantile(pcl_full, 0.5),
               med_planes_full = Quantile(pcl_planes_full, 0.5);
  std::cout << "frames " << fs.size() << " of " << sc.name << " (" << fs[0].depth.width << "x"
            << fs[0].depth.height << "; the stack and the equal-input baseline work on "
            << c.width / ds << "x" << c.height / ds << "); thread CPU time, median (p95) ms\n";
  std::cout << "wayfind stack   " << total << " (" << Quantile(stage["total"], 0.95)
            << ") range stack; colour floor apart " << Quantile(color, 0.5) << " (in "
            << color.size() << " frames)\n  stages:";
  print_stages();
  std::cout << "\n"
            << "PCL, equal input: planes " << med_planes_eq << ", obstacles " << med_obst_eq
            << ", both " << med_eq << " (" << Quantile(pcl_eq, 0.95) << ")\n"
            << "PCL, full 640x480: planes " << med_planes_full << ", obstacles "
            << Quantile(pcl_obst_full, 0.5) << ", both " << med_full << " ("
            << Quantile(pcl_full, 0.95) << ")\n"
            << "planes found in all: stack " << stack_planes << ", PCL equal input " << planes_eq
            << ", PCL full " << planes_full << "; PCL clusters " << clusters_eq << " / "
            << clusters_full << "\n"
            << "ratios (PCL / stack, medians): planes on equal input " << med_planes_eq / planes
            << "x, obstacles on equal input " << med_obst_eq / obst
            << "x, range stack vs PCL on equal input " << med_eq / total
            << "x, vs PCL at full resolution " << med_full / total << "x\n";
  if (!json_out.empty()) {
    nlohmann::json j = {{"frames", fs.size()},
                        {"scenario", sc.name},
                        {"clock", "thread CPU time"},
                        {"stack_total_median_ms", total},
                        {"stack_total_p95_ms", Quantile(stage["total"], 0.95)},
                        {"color_floor_median_ms", Quantile(color, 0.5)},
                        {"pcl_equal_planes_median_ms", med_planes_eq},
                        {"pcl_equal_obstacles_median_ms", med_obst_eq},
                        {"pcl_equal_median_ms", med_eq},
                        {"pcl_full_planes_median_ms", med_planes_full},
                        {"pcl_full_median_ms", med_full},
                        {"ratio_planes_equal", med_planes_eq / planes},
                        {"ratio_obstacles_equal", med_obst_eq / obst},
                        {"ratio_stack_equal", med_eq / total},
                        {"ratio_stack_full", med_full / total}};
    for (const auto& [n, v] : stage) j["stage_median_ms"][n] = Quantile(v, 0.5);
    sensors::WriteFileAtomic(json_out, j.dump(2) + "\n");
  }
  return 0;
}
