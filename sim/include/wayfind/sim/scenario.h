// Scenarios: a scene, a walker, sensors, a duration and a seed; and the run that steps them on
// one simulated clock, emitting time-stamped camera frames and IMU samples.
//
// Clock: physics at physics_rate_hz (default 600 Hz, so 30 Hz camera and 100 Hz IMU fall on
// physics steps); time stamps in nanoseconds from the start of the run.
// Poses: X_WC is the camera optical frame C in the scene's world frame W.
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wayfind/scenes/scene.h"
#include "wayfind/sensors/sources.h"
#include "wayfind/sim/camera.h"
#include "wayfind/sim/imu.h"
#include "wayfind/sim/world.h"

namespace wayfind::sim {

struct Scenario {
  std::string name;
  std::string source_path;  // file it came from, if any
  std::string text;         // the scenario file as written (copied into datasets)
  std::string scene_ref;    // as written in the file
  scenes::Scene scene;
  WalkerParams walker;
  Eigen::Vector3d start_W = Eigen::Vector3d::Zero();
  double start_yaw_rad = 0.0;
  std::vector<Eigen::Vector3d> waypoints_W;  // the last one is the goal
  CameraConfig camera;
  std::string camera_name = "kinect1";
  std::string noise_name = "kinect1";
  double camera_rate_hz = 30.0;
  ImuNoiseParams imu;
  double physics_rate_hz = 600.0;
  double duration_s = 10.0;
  uint64_t seed = 1;
};

/// Loads a scenario file; its scene is a bundled name or a path relative to the file.
/// Throws scenes::SceneError naming the file, the line and the field.
Scenario LoadScenario(const std::string& path_or_name);
Scenario LoadScenarioFromString(const std::string& yaml, const std::string& origin,
                                const std::string& base_dir);
/// Replaces the scenario's camera (kinect1, kinect2, realsense, realsense424 or an intrinsics
/// YAML file, which may carry a lens distortion) and its noise model (ideal, kinect1, kinect2,
/// realsense); an empty name keeps what the scenario says, and a new camera without a noise
/// name takes its own model. Throws std::invalid_argument with the reason.
void OverrideCamera(Scenario& s, const std::string& camera, const std::string& noise);
/// Whether the physics steps a whole number of times (one or more) per sample at `rate_hz`.
bool DividesPhysicsRate(double physics_rate_hz, double rate_hz);
/// Replaces the camera's frame rate (the physics and the attitude sensor keep theirs).
/// Throws std::invalid_argument unless it divides the physics rate.
void OverrideCameraRate(Scenario& s, double rate_hz);
/// Bundled scenarios (scenes/data/scenarios/*.yaml), sorted by name.
std::vector<std::string> ListBundledScenarios();

/// One run of a scenario. Not copyable; owns the physics world, walker and sensor models.
class ScenarioRun {
 public:
  enum class Output { kCamera, kImu };

  /// `render` false runs physics and IMU only (no OSMesa context is made).
  explicit ScenarioRun(const Scenario& scenario, bool render = true);
  ~ScenarioRun();

  /// Steps the clock to the next sensor output; false once the duration is over.
  bool Advance(Output& what);

  /// When false, the next camera outputs carry the pose but are not rendered (used to
  /// resume datasets; the noise of each frame has its own seed, so later frames agree).
  void set_render_frames(bool on) { render_frames_ = on; }

  const sensors::RgbdFrame& frame() const { return frame_; }
  /// Whether camera frames carry colour (the scenario's camera says; off saves the colour
  /// pass when nothing reads it).
  void set_render_color(bool on);
  /// The colour image of the last camera frame: the frame's own, else rendered now at its
  /// pose (the same bytes; colour has no noise). Empty without a renderer.
  const sensors::ColorImage& FrameColor();
  const RenderedView& view() const;  // labels of the last rendered frame
  const Eigen::Isometry3d& X_WC() const { return X_WC_; }
  const sensors::ImuSample& imu() const { return imu_; }
  /// The attitude sensor of this run (its drawn mounting offset and initial offsets).
  const ImuModel& imu_model() const { return imu_model_; }
  sensors::TimestampNs stamp_ns() const { return stamp_ns_; }
  double time_s() const { return static_cast<double>(step_) / scenario_.physics_rate_hz; }
  uint64_t camera_frames() const { return camera_count_; }
  const std::vector<SimEvent>& events() const { return events_; }
  Walker& walker() { return *walker_; }
  const Scenario& scenario() const { return scenario_; }
  /// A long cane swept ahead of the walker along its heading (the simulated user's probe):
  /// whether the ground steps down by more than 8 cm, or ends, within `reach_m` of its feet
  /// and 0.2 m either side. A ramp descends in small steps, so it is no drop. Static world.
  bool CaneFindsDrop(double reach_m) const;

 private:
  void Physics();
  // Puts the scene's people where they are at time t in the renderer (once per time).
  void PoseMovers(double t);

  const Scenario& scenario_;
  std::unique_ptr<PhysicsWorld> world_;
  std::unique_ptr<Walker> walker_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<SimCamera> camera_;
  ImuModel imu_model_;
  int64_t step_ = 0;
  int64_t steps_total_ = 0;
  int64_t camera_every_ = 20;
  int64_t imu_every_ = 6;
  bool render_frames_ = true;
  sensors::RgbdFrame frame_;
  sensors::ColorImage color_;  // FrameColor's when the frame has none
  uint64_t color_frame_ = ~0ull;
  sensors::ImuSample imu_;
  Eigen::Isometry3d X_WC_ = Eigen::Isometry3d::Identity();
  sensors::TimestampNs stamp_ns_ = 0;
  uint64_t camera_count_ = 0;
  std::vector<SimEvent> events_;
  std::deque<Eigen::Isometry3d> imu_poses_;  // camera body poses of the last physics steps
  bool pending_camera_ = false;
  bool pending_imu_ = false;
  std::vector<scenes::Triangle> moving_;  // the people's bodies at moving_t_
  double moving_t_ = -1;
  double frame_t_ = 0;  // time of the last camera frame
};

/// The run as the sensors/ interfaces a real camera and attitude sensor implement. Both share
/// the run's clock: reading the camera queues the IMU samples up to its frame, which the IMU
/// source then returns (and nothing more until the next frame). Read alone, the IMU source
/// steps the run itself.
class SimSensors {
 public:
  explicit SimSensors(ScenarioRun& run) : run_(run) {}
  sensors::RgbdSource& camera() { return camera_; }
  sensors::ImuSource& imu() { return imu_; }

 private:
  class Camera final : public sensors::RgbdSource {
   public:
    explicit Camera(SimSensors& s) : s_(s) {}
    bool Next(sensors::RgbdFrame& frame) override;
    sensors::Intrinsics intrinsics() const override;
    std::string description() const override;

   private:
    SimSensors& s_;
  };
  class Imu final : public sensors::ImuSource {
   public:
    explicit Imu(SimSensors& s) : s_(s) {}
    std::optional<sensors::ImuSample> Next() override;
    std::string description() const override { return "simulated attitude sensor"; }

   private:
    SimSensors& s_;
  };

  ScenarioRun& run_;
  std::deque<sensors::ImuSample> imu_queue_;
  bool ended_ = false;
  bool camera_used_ = false;
  Camera camera_{*this};
  Imu imu_{*this};
};

}  // namespace wayfind::sim
