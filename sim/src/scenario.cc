#include "wayfind/sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "wayfind/scenes/yaml_fields.h"

namespace wayfind::sim {
namespace {

using scenes::SceneError;
using scenes::internal::Fields;
constexpr double kDeg = M_PI / 180.0;

// A pose given as the name of a scene pose or as {position, yaw_deg}.
void PoseField(Fields& f, const std::string& key, const scenes::Scene& scene,
               const std::string& origin, Eigen::Vector3d& pos, double* yaw) {
  const YAML::Node n = f.Take(key);
  if (n.IsScalar()) {
    const auto it = scene.poses.find(n.Scalar());
    if (it == scene.poses.end()) f.Fail(key, "scene has no pose named '" + n.Scalar() + "'");
    pos = it->second.position_W;
    if (yaw) *yaw = it->second.yaw_rad;
    return;
  }
  Fields pf(n, origin, f.where() + "." + key);
  pos = pf.Vec3("position");
  const double y = pf.Number("yaw_deg", 0.0) * kDeg;
  if (yaw) *yaw = y;
  pf.Finish();
}

}  // namespace

Scenario LoadScenarioFromString(const std::string& yaml, const std::string& origin,
                                const std::string& base_dir) {
  const YAML::Node root = scenes::internal::ParseYamlMap(yaml, origin, "scenario");
  Scenario s;
  s.text = yaml;
  Fields top(root, origin, "scenario");
  if (!top.Has("scene") && top.Has("elements")) {
    top.Fail("scene",
             "missing: this is a scene file (it has 'elements'), and a scenario is wanted: a "
             "file naming a scene, a walker and its goal (see scenes/data/scenarios/ and "
             "'Writing a scenario' in README.md)");
  }
  s.name = top.String("name", std::filesystem::path(origin).stem().string());
  // The name is a folder of every dataset written from the scenario: a plain file name.
  if (s.name.empty() || s.name.size() > 100 || s.name == "." || s.name == ".." ||
      s.name.find_first_not_of(
          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") !=
          std::string::npos) {
    top.Fail("name", "'" + s.name +
                         "' is not a plain name (1-100 of A-Z a-z 0-9 . _ -; no '/' or '..'): "
                         "it names the sequence's folder");
  }
  s.scene_ref = top.String("scene");
  {
    const std::filesystem::path rel = std::filesystem::path(base_dir) / s.scene_ref;
    std::string path;
    try {
      path =
          std::filesystem::is_regular_file(rel) ? rel.string() : scenes::ResolveScene(s.scene_ref);
    } catch (const SceneError& e) {
      top.Fail("scene", e.what());
    }
    s.scene = scenes::LoadScene(path);
  }
  s.duration_s = top.Positive("duration", 10.0);
  s.seed = static_cast<uint64_t>(top.Integer("seed", 1, 0, 1 << 30));
  s.physics_rate_hz = top.Positive("physics_rate_hz", 600.0);
  if (s.duration_s > 3600) top.Fail("duration", "at most 3600 s");
  // Bullet steps at this rate: 20 kHz is 72 million steps an hour, bounded work.
  if (s.physics_rate_hz > 20000) top.Fail("physics_rate_hz", "at most 20000 Hz");

  const YAML::Node wn = top.Take("walker");
  if (!wn) top.Fail("walker", "missing required field");
  Fields w(wn, origin, "walker");
  const std::string type = w.Choice("type", {"pedestrian", "wheelchair"}, "pedestrian");
  s.walker = type == "wheelchair" ? WalkerParams::Wheelchair() : WalkerParams::Pedestrian();
  auto& wp = s.walker;
  wp.speed_mps = w.Positive("speed", wp.speed_mps);
  if (wp.speed_mps > 3.0) w.Fail("speed", "at most 3 m/s");
  wp.camera_height_m = w.Positive("camera_height", wp.camera_height_m);
  wp.camera_pitch_deg = w.Number("camera_pitch_deg", wp.camera_pitch_deg);
  if (std::abs(wp.camera_pitch_deg) > 89) w.Fail("camera_pitch_deg", "must be within +-89 deg");
  wp.step_height_m = w.Positive("step_height", wp.step_height_m);
  wp.max_climb_deg = w.Positive("max_climb_deg", wp.max_climb_deg);
  if (w.Has("gait")) {
    Fields g(w.Take("gait"), origin, "walker.gait");
    wp.gait.frequency_hz = g.Positive("frequency_hz", wp.gait.frequency_hz);
    wp.gait.bob_m = g.NonNegative("bob_m", wp.gait.bob_m);
    wp.gait.sway_m = g.NonNegative("sway_m", wp.gait.sway_m);
    wp.gait.pitch_deg = g.NonNegative("pitch_deg", wp.gait.pitch_deg);
    wp.gait.roll_deg = g.NonNegative("roll_deg", wp.gait.roll_deg);
    g.Finish();
  }
  if (!w.Has("start")) w.Fail("start", "missing required field");
  PoseField(w, "start", s.scene, origin, s.start_W, &s.start_yaw_rad);
  if (w.Has("waypoints")) {
    const YAML::Node list = w.Take("waypoints");
    if (!list.IsSequence()) w.Fail("waypoints", "expected a list of [x, y, z]");
    for (size_t i = 0; i < list.size(); ++i) {
      if (!list[i].IsSequence() || list[i].size() != 3)
        w.Fail("waypoints", "expected [x, y, z] items");
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        try {
          p[k] = list[i][k].as<double>();
        } catch (const YAML::Exception&) {
          w.Fail("waypoints", "expected numbers");
        }
      }
      s.waypoints_W.push_back(p);
    }
  }
  if (w.Has("goal")) {
    Eigen::Vector3d g;
    PoseField(w, "goal", s.scene, origin, g, nullptr);
    s.waypoints_W.push_back(g);
  }
  w.Finish();

  if (top.Has("sensors")) {
    Fields sf(top.Take("sensors"), origin, "sensors");
    s.camera_name = sf.String("camera", "kinect1");
    s.noise_name = sf.Choice("noise", {"ideal", "kinect1", "kinect2", "realsense"},
                             NoiseKindName(DefaultNoiseFor(s.camera_name)));
    try {
      const std::string cam =
          std::filesystem::is_regular_file(std::filesystem::path(base_dir) / s.camera_name)
              ? (std::filesystem::path(base_dir) / s.camera_name).string()
              : s.camera_name;
      s.camera.intrinsics = IntrinsicsFor(cam);
    } catch (const std::invalid_argument& e) {
      sf.Fail("camera", e.what());
    }
    s.camera.noise = NoiseKindFromName(s.noise_name);
    s.camera_rate_hz = sf.Positive("camera_rate_hz", 30.0);
    s.imu.rate_hz = sf.Positive("imu_rate_hz", s.imu.rate_hz);
    s.camera.kinect1.max_range_m = sf.Positive("max_range", s.camera.kinect1.max_range_m);
    s.camera.color = sf.Bool("color", true);
    if (sf.Has("imu_mount_offset_deg")) {
      const YAML::Node list = sf.Take("imu_mount_offset_deg");
      if (!list.IsSequence() || list.size() != 3) {
        sf.Fail("imu_mount_offset_deg", "expected [roll, pitch, yaw] in degrees");
      }
      for (int k = 0; k < 3; ++k) {
        try {
          s.imu.mount_offset_deg[k] = list[k].as<double>();
        } catch (const YAML::Exception&) {
          sf.Fail("imu_mount_offset_deg", "expected numbers");
        }
        if (!(std::abs(s.imu.mount_offset_deg[k]) <= 45)) {
          sf.Fail("imu_mount_offset_deg", "each angle must be within +-45 degrees");
        }
      }
    }
    s.imu.mount_offset_range_deg =
        sf.NonNegative("imu_mount_offset_range_deg", s.imu.mount_offset_range_deg);
    s.imu.accel_initial_bias_mg = sf.NonNegative("imu_accel_bias_mg", s.imu.accel_initial_bias_mg);
    s.imu.gyro_initial_bias_dps = sf.NonNegative("imu_gyro_bias_dps", s.imu.gyro_initial_bias_dps);
    s.imu.quantise = sf.Bool("imu_quantise", s.imu.quantise);
    if (const std::string e = s.imu.Validate(); !e.empty()) sf.Fail("imu_rate_hz", e);
    sf.Finish();
  } else {
    s.camera.noise = NoiseKindFromName(s.noise_name);
  }
  s.camera.model = s.camera_name;
  for (const auto& [key, rate] :
       {std::pair<const char*, double>{"sensors.camera_rate_hz", s.camera_rate_hz},
        {"sensors.imu_rate_hz", s.imu.rate_hz}}) {
    if (!DividesPhysicsRate(s.physics_rate_hz, rate)) {
      top.Fail("physics_rate_hz", std::string("must be a whole multiple of ") + key);
    }
  }
  top.Finish();
  return s;
}

Scenario LoadScenario(const std::string& path_or_name) {
  std::string path = path_or_name;
  if (!std::filesystem::is_regular_file(path)) {
    const std::string dir = scenes::BundledSceneDir();
    const auto p = std::filesystem::path(dir) / "scenarios" / (path_or_name + ".yaml");
    if (dir.empty() || !std::filesystem::is_regular_file(p)) {
      throw SceneError(path_or_name + ": no such scenario file or bundled scenario");
    }
    path = p.string();
  }
  Scenario s = LoadScenarioFromString(scenes::internal::ReadTextFile(path, "scenario"), path,
                                      std::filesystem::path(path).parent_path().string());
  s.source_path = path;
  return s;
}

bool DividesPhysicsRate(double physics_rate_hz, double rate_hz) {
  const double ratio = physics_rate_hz / rate_hz;
  return std::abs(ratio - std::round(ratio)) <= 1e-9 && ratio >= 1;
}

void OverrideCameraRate(Scenario& s, double rate_hz) {
  if (!DividesPhysicsRate(s.physics_rate_hz, rate_hz)) {
    std::ostringstream m;
    m << "camera rate " << rate_hz << " Hz must divide " << s.name << "'s physics rate of "
      << s.physics_rate_hz << " Hz";
    throw std::invalid_argument(m.str());
  }
  s.camera_rate_hz = rate_hz;
}

void OverrideCamera(Scenario& s, const std::string& camera, const std::string& noise) {
  if (!camera.empty()) {
    s.camera.intrinsics = IntrinsicsFor(camera);
    s.camera_name = camera;
    if (noise.empty()) {
      s.camera.noise = DefaultNoiseFor(camera);
      s.noise_name = NoiseKindName(s.camera.noise);
    }
  }
  if (!noise.empty()) {
    s.camera.noise = NoiseKindFromName(noise);
    s.noise_name = NoiseKindName(s.camera.noise);
  }
}

std::vector<std::string> ListBundledScenarios() {
  std::vector<std::string> names;
  const std::string dir = scenes::BundledSceneDir();
  const auto sdir = std::filesystem::path(dir) / "scenarios";
  if (dir.empty() || !std::filesystem::is_directory(sdir)) return names;
  for (const auto& e : std::filesystem::directory_iterator(sdir)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// ---- The run ----

ScenarioRun::ScenarioRun(const Scenario& s, bool render)
    : scenario_(s), imu_model_(s.imu, s.seed * 7919 + 17) {
  world_ = std::make_unique<PhysicsWorld>(s.scene);
  walker_ = s.walker.type == WalkerParams::Type::kWheelchair
                ? MakeWheelchair(*world_, s.walker, s.start_W, s.start_yaw_rad)
                : MakePedestrian(*world_, s.walker, s.start_W, s.start_yaw_rad);
  walker_->SetWaypoints(s.waypoints_W);
  if (render) {
    renderer_ = std::make_unique<Renderer>();
    renderer_->Upload(s.scene);
    camera_ = std::make_unique<SimCamera>(*renderer_, s.camera, s.seed);
  }
  camera_every_ = std::llround(s.physics_rate_hz / s.camera_rate_hz);
  imu_every_ = std::llround(s.physics_rate_hz / s.imu.rate_hz);
  steps_total_ = std::llround(s.duration_s * s.physics_rate_hz);
  imu_poses_.push_back(walker_->CameraBodyPose());
}

ScenarioRun::~ScenarioRun() = default;

bool ScenarioRun::CaneFindsDrop(double reach_m) const {
  constexpr double kStepM = 0.05, kDropM = 0.08;
  const Eigen::Isometry3d X_WB = walker_->BodyPose();
  const Eigen::Vector3d fwd = X_WB.linear().col(0), left = X_WB.linear().col(1);
  for (double side : {-0.2, 0.0, 0.2}) {
    double z_prev = X_WB.translation().z();
    for (double s = kStepM; s <= reach_m + 1e-9; s += kStepM) {
      const Eigen::Vector3d p = X_WB.translation() + fwd * s + left * side;
      const RayHit g = world_->RayCast(Eigen::Vector3d(p.x(), p.y(), z_prev + 0.3),
                                       Eigen::Vector3d(p.x(), p.y(), z_prev - 1.0));
      if (!g.hit) return true;
      const double z = g.point_W.z();
      // Below the last touch and below the feet: off a box top back to the floor is no drop.
      if (z_prev - z > kDropM && X_WB.translation().z() - z > kDropM) return true;
      z_prev = z;
    }
  }
  return false;
}

const RenderedView& ScenarioRun::view() const {
  static const RenderedView kEmpty;
  return camera_ ? camera_->view() : kEmpty;
}

void ScenarioRun::set_render_color(bool on) {
  if (camera_) camera_->set_color(on && scenario_.camera.color);
}

const sensors::ColorImage& ScenarioRun::FrameColor() {
  if (!frame_.color.empty() || !camera_ || !scenario_.camera.color) return frame_.color;
  if (color_frame_ != frame_.sequence) {
    PoseMovers(frame_t_);
    camera_->RenderColor(X_WC_, color_);
    color_frame_ = frame_.sequence;
  }
  return color_;
}

void ScenarioRun::PoseMovers(double t) {
  if (!renderer_ || scenario_.scene.movers.empty() || t == moving_t_) return;
  moving_.clear();
  for (const auto& m : scenario_.scene.movers) m.AppendTriangles(t, moving_);
  renderer_->SetMoving(moving_, scenario_.scene.materials);
  moving_t_ = t;
}

void ScenarioRun::Physics() {
  const double dt = 1.0 / scenario_.physics_rate_hz;
  ++step_;
  world_->MoveMovers(time_s());
  walker_->Step(time_s(), dt, events_);
  imu_poses_.push_back(walker_->CameraBodyPose());
  while (imu_poses_.size() > 3) imu_poses_.pop_front();
}

bool ScenarioRun::Advance(Output& what) {
  // Outputs due at the current step come IMU first, then camera (same stamp).
  while (true) {
    if (pending_imu_) {
      pending_imu_ = false;
      const double dt = 1.0 / scenario_.physics_rate_hz;
      ImuTruth truth;
      truth.stamp_ns = stamp_ns_;
      const Eigen::Isometry3d& X = imu_poses_.back();
      truth.R_WS = X.linear();
      if (imu_poses_.size() >= 2) {
        const Eigen::Isometry3d& P = imu_poses_[imu_poses_.size() - 2];
        const Eigen::AngleAxisd d(P.linear().transpose() * X.linear());
        truth.omega_S = d.axis() * d.angle() / dt;
      }
      if (imu_poses_.size() >= 3) {
        truth.accel_W = (imu_poses_[2].translation() - 2 * imu_poses_[1].translation() +
                         imu_poses_[0].translation()) /
                        (dt * dt);
      }
      imu_ = imu_model_.Measure(truth);
      what = Output::kImu;
      return true;
    }
    if (pending_camera_) {
      pending_camera_ = false;
      X_WC_ = walker_->CameraBodyPose();
      X_WC_.linear() = X_WC_.linear() * sensors::OpticalFromBody();
      frame_t_ = time_s();
      if (camera_ && render_frames_) {
        PoseMovers(frame_t_);
        camera_->CaptureFrame(X_WC_, stamp_ns_, camera_count_, frame_);
      } else {
        frame_.stamp_ns = stamp_ns_;
        frame_.sequence = camera_count_;
        frame_.intrinsics = scenario_.camera.intrinsics;
      }
      ++camera_count_;
      what = Output::kCamera;
      return true;
    }
    if (step_ >= steps_total_) return false;
    Physics();
    stamp_ns_ = static_cast<sensors::TimestampNs>(
        std::llround(static_cast<double>(step_) * 1e9 / scenario_.physics_rate_hz));
    pending_imu_ = step_ % imu_every_ == 0;
    pending_camera_ = step_ % camera_every_ == 0;
  }
}

bool SimSensors::Camera::Next(sensors::RgbdFrame& frame) {
  s_.camera_used_ = true;
  ScenarioRun::Output what;
  while (!s_.ended_ && s_.run_.Advance(what)) {
    if (what == ScenarioRun::Output::kImu) {
      s_.imu_queue_.push_back(s_.run_.imu());
      continue;
    }
    frame = s_.run_.frame();
    return true;
  }
  s_.ended_ = true;
  return false;
}

sensors::Intrinsics SimSensors::Camera::intrinsics() const {
  return s_.run_.scenario().camera.intrinsics;
}

std::string SimSensors::Camera::description() const {
  return "simulated " + s_.run_.scenario().camera_name + " in scenario " + s_.run_.scenario().name;
}

std::optional<sensors::ImuSample> SimSensors::Imu::Next() {
  // With the camera in use, samples arrive as it reads frames; alone, the IMU drives the run.
  if (s_.imu_queue_.empty() && !s_.ended_ && !s_.camera_used_) {
    ScenarioRun::Output what;
    while (s_.run_.Advance(what)) {
      if (what == ScenarioRun::Output::kImu) {
        s_.imu_queue_.push_back(s_.run_.imu());
        break;
      }
    }
    if (s_.imu_queue_.empty()) s_.ended_ = true;
  }
  if (s_.imu_queue_.empty()) return std::nullopt;
  auto x = s_.imu_queue_.front();
  s_.imu_queue_.pop_front();
  return x;
}

}  // namespace wayfind::sim
