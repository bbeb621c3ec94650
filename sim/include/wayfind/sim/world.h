// Physics: a Bullet world built from a scene's triangles (static), and the two walkers that
// move through it - a pedestrian (kinematic capsule with step climbing and falls) and a
// wheelchair (a dynamic rigid body on four wheel spheres). No Bullet header is included here.
//
// Frames: world W (x forward, y left, z up). A walker's body frame B has its origin on the
// ground between the feet (pedestrian) or the wheels (wheelchair), x forward, z up.
// The camera body frame K is REP-103 (x forward, y left, z up) at the camera's optical centre;
// the optical frame C follows from K by OpticalFromBody(). The IMU frame S is K.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "wayfind/scenes/scene.h"

namespace wayfind::sim {

struct RayHit {
  bool hit = false;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  double fraction = 1.0;  // along the ray or sweep
  scenes::SurfaceClass cls = scenes::SurfaceClass::kBackground;
  uint16_t instance = 0;
};

/// What happened during a run. Times are seconds since the start.
struct SimEvent {
  enum class Kind { kCollision, kFall, kGoalReached };
  Kind kind = Kind::kCollision;
  double t = 0.0;
  Eigen::Vector3d where_W = Eigen::Vector3d::Zero();
  std::string what;  // e.g. "wall #3", "dropped 0.90 m"
};
std::string_view EventName(SimEvent::Kind k);

/// The world: the scene's triangles (static) and its people (kinematic, moved by
/// MoveMovers). Owns the Bullet collision and dynamics worlds.
class PhysicsWorld {
 public:
  explicit PhysicsWorld(const scenes::Scene& scene);
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  RayHit RayCast(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const;
  /// Sphere of `radius` swept from `from_W` to `to_W` against the static world.
  RayHit SweepSphere(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                     double radius) const;
  /// Moves the scene's people (kinematic cylinders) to where they are at time t.
  void MoveMovers(double t);
  /// The first person whose cylinder overlaps a walker of `radius` standing at p_W.
  RayHit MoverContact(const Eigen::Vector3d& p_W, double radius) const;
  /// Advances the dynamic bodies (wheelchairs) by dt.
  void StepDynamics(double dt);

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Velocity command in the walker's body frame: forward speed and yaw rate.
struct VelocityCommand {
  double forward_mps = 0.0;
  double yaw_rate_radps = 0.0;
};

struct GaitParams {
  double frequency_hz = 1.9;  // steps per second (Tudor-Locke 2011: 115 steps/min)
  double bob_m = 0.03;        // vertical bob, peak to peak, once per step
  double sway_m = 0.02;       // lateral sway, peak to peak, once per stride (two steps)
  double pitch_deg = 1.0;     // pitch oscillation amplitude, once per step
  double roll_deg = 1.0;      // roll oscillation amplitude, once per stride
};

struct WalkerParams {
  enum class Type { kPedestrian, kWheelchair };
  Type type = Type::kPedestrian;
  double speed_mps = 1.2;
  double max_yaw_rate_radps = 1.5;
  double camera_height_m = 1.3;    // above the ground (wheelchair: about 1.0)
  double camera_pitch_deg = 20.0;  // down (wheelchair: about 50)
  double camera_forward_m = 0.1;   // ahead of the body origin
  // Pedestrian
  double radius_m = 0.25;
  double step_height_m = 0.2;
  GaitParams gait;
  // Wheelchair
  double max_climb_deg = 8.0;  // steeper ground stalls the drive
  double waypoint_tolerance_m = 0.3;
  static WalkerParams Pedestrian();
  static WalkerParams Wheelchair();
};

/// A walker moving through the world: waypoint autopilot, or an external velocity command.
class Walker {
 public:
  virtual ~Walker() = default;
  /// Advances by dt seconds at time t (end of the step); appends events.
  virtual void Step(double t, double dt, std::vector<SimEvent>& events) = 0;
  /// Body pose on the ground, X_WB.
  virtual Eigen::Isometry3d BodyPose() const = 0;
  /// Camera body frame K in W (gait motion included).
  virtual Eigen::Isometry3d CameraBodyPose() const = 0;

  /// Waypoints in W; the last one is the goal. Cleared by SetCommand.
  void SetWaypoints(std::vector<Eigen::Vector3d> waypoints) { waypoints_ = std::move(waypoints); }
  /// External controller: overrides the autopilot until ClearCommand().
  void SetCommand(const VelocityCommand& cmd) {
    external_ = true;
    command_ = cmd;
  }
  void ClearCommand() { external_ = false; }
  /// Caps the forward speed of the autopilot (an advisor's limit, a user who stops); < 0 off.
  void SetSpeedLimit(double mps) { speed_limit_ = mps; }
  /// Forward speed commanded in the last step.
  double commanded_speed() const { return commanded_speed_; }
  bool goal_reached() const { return goal_reached_; }
  const WalkerParams& params() const { return params_; }

 protected:
  explicit Walker(const WalkerParams& p) : params_(p) {}
  /// The command for this step: external, or steering toward the next waypoint.
  VelocityCommand Autopilot(const Eigen::Vector3d& position_W, double yaw, double t,
                            std::vector<SimEvent>& events);

  WalkerParams params_;
  std::vector<Eigen::Vector3d> waypoints_;
  size_t next_waypoint_ = 0;
  bool external_ = false;
  bool goal_reached_ = false;
  VelocityCommand command_;
  double speed_limit_ = -1;
  double commanded_speed_ = 0;
};

std::unique_ptr<Walker> MakePedestrian(PhysicsWorld& world, const WalkerParams& p,
                                       const Eigen::Vector3d& start_W, double yaw);
std::unique_ptr<Walker> MakeWheelchair(PhysicsWorld& world, const WalkerParams& p,
                                       const Eigen::Vector3d& start_W, double yaw);

}  // namespace wayfind::sim
