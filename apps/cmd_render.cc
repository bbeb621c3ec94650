// wayfind render: one simulated camera frame of a scene, written as PNGs.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/visualize.h"
#include "wayfind/sim/camera.h"

namespace wayfind::apps {
namespace {

struct RenderArgs {
  std::string scene = "tour";
  std::string pose;
  std::string camera = "kinect1";
  std::string noise;  // empty: the camera's own model
  uint64_t seed = 1;
  std::string out;
};

bool ParsePose(const std::string& s, double v[6], std::string& err) {
  std::stringstream ss(s);
  std::string item;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 6) {
      err = "--pose: more than 6 values (x,y,z,roll,pitch,yaw)";
      return false;
    }
    try {
      size_t used = 0;
      v[n] = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v[n])) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      err = "--pose: '" + item + "' is not a number";
      return false;
    }
    ++n;
  }
  if (n != 6) {
    err = "--pose: expected 6 comma-separated numbers x,y,z,roll,pitch,yaw";
    return false;
  }
  return true;
}

int Run(RenderArgs a) {
  namespace fs = std::filesystem;
  double pose[6] = {0, 0, 0, 0, 0, 0};
  std::string err;
  scenes::Scene scene;
  try {
    scene = scenes::LoadScene(scenes::ResolveScene(a.scene));
  } catch (const scenes::SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  if (a.pose.empty()) {
    // Default: the scene's start pose, camera at chest height 1.3 m, pitched down 20 deg.
    const auto it = scene.poses.find("start");
    if (it == scene.poses.end()) {
      std::cerr << "error: --pose is required: scene '" << scene.name << "' has no start pose\n";
      return 2;
    }
    pose[0] = it->second.position_W.x();
    pose[1] = it->second.position_W.y();
    pose[2] = it->second.position_W.z() + 1.3;
    pose[4] = 20.0;
    pose[5] = it->second.yaw_rad * 180.0 / M_PI;
  } else if (!ParsePose(a.pose, pose, err)) {
    std::cerr << "error: " << err << "\n";
    return 2;
  }
  sim::CameraConfig cfg;
  try {
    cfg.intrinsics = sim::IntrinsicsFor(a.camera);
    if (a.noise.empty()) {
      cfg.noise = sim::DefaultNoiseFor(a.camera);
      a.noise = sim::NoiseKindName(cfg.noise);
    } else {
      cfg.noise = sim::NoiseKindFromName(a.noise);
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  cfg.model = a.camera;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec) {
    std::cerr << "error: cannot create " << a.out << ": " << ec.message() << "\n";
    return 3;
  }
  try {
    sim::Renderer renderer;
    renderer.Upload(scene);
    sim::SimCamera cam(renderer, cfg, a.seed);
    constexpr double kDeg = M_PI / 180.0;
    const Eigen::Isometry3d X_WC = sim::CameraPoseFromBody(
        {pose[0], pose[1], pose[2]}, pose[3] * kDeg, pose[4] * kDeg, pose[5] * kDeg);
    sensors::RgbdFrame frame;
    const auto t0 = std::chrono::steady_clock::now();
    cam.Capture(X_WC, 0, frame);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const auto& view = cam.view();
    const fs::path out(a.out);
    sensors::WriteDepthPng((out / "depth.png").string(), frame.depth);
    sensors::WriteColorPng((out / "color.png").string(), frame.color);
    sensors::WriteGray8Png((out / "labels.png").string(), view.width, view.height, view.cls);
    sensors::WriteGray16Png((out / "instances.png").string(), view.width, view.height,
                            view.instance);
    sensors::WriteColorPng((out / "depth_preview.png").string(),
                           sensors::ColorizeDepth(frame.depth));
    sensors::WriteColorPng((out / "labels_preview.png").string(),
                           sensors::ColorizeLabels(view.width, view.height, view.cls));
    const auto& k = frame.intrinsics;
    std::ostringstream cam_yaml;
    cam_yaml.precision(10);
    cam_yaml << "noise: " << a.noise << "\nseed: " << a.seed << "\n";
    const Eigen::Quaterniond q(X_WC.rotation());
    cam_yaml << "# X_WC: optical frame in the scene's world frame (tx ty tz qx qy qz qw)\n"
             << "X_WC: [" << X_WC.translation().x() << ", " << X_WC.translation().y() << ", "
             << X_WC.translation().z() << ", " << q.x() << ", " << q.y() << ", " << q.z() << ", "
             << q.w() << "]\n";
    sensors::WriteFileAtomic(
        (out / "camera.yaml").string(),
        sensors::CameraYamlText(
            "intrinsics of depth.png (pixels); depth is z in the optical frame, mm (1000 a metre)",
            k, 1000, {{"model", a.camera}}, cam_yaml.str()));
    size_t valid = 0;
    for (auto d : frame.depth.mm) valid += d > 0;
    std::cerr << "rendered " << scene.name << " (" << k.width << "x" << k.height << ", noise "
              << a.noise << ") in " << ms << " ms on " << renderer.description() << ": "
              << 100.0 * valid / frame.depth.mm.size() << "% valid depth\n";
    std::cout << "wrote depth.png color.png labels.png instances.png depth_preview.png "
                 "labels_preview.png camera.yaml to "
              << a.out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}

}  // namespace

void RegisterRender(CLI::App& app) {
  static RenderArgs args;
  auto* cmd = app.add_subcommand("render", "Render one simulated RGB-D frame of a scene");
  cmd->add_option("SCENE", args.scene, "Scene file or bundled scene name")->capture_default_str();
  cmd->add_option("--pose", args.pose,
                  "Camera body pose in the scene's world frame: x,y,z (m),roll,pitch,yaw (deg; "
                  "positive pitch looks down). Default: the start pose, 1.3 m up, 20 deg down");
  cmd->add_option("--camera", args.camera,
                  "kinect1, kinect2, realsense, realsense424 or an intrinsics YAML file")
      ->capture_default_str();
  cmd->add_option("--noise", args.noise,
                  "ideal, kinect1, kinect2 or realsense (default: the camera's own)");
  cmd->add_option("--seed", args.seed, "Seed of the noise generator")->capture_default_str();
  cmd->add_option("--out", args.out, "Output folder")->required();
  cmd->callback([] { SetExitCode(Run(args)); });
}

}  // namespace wayfind::apps
