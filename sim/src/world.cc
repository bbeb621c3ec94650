#include "wayfind/sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <deque>
#include <map>
#include <sstream>

namespace wayfind::sim {
namespace {

btVector3 Bt(const Eigen::Vector3d& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}
Eigen::Vector3d Ei(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
double Wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

struct RayCallback : btCollisionWorld::ClosestRayResultCallback {
  using ClosestRayResultCallback::ClosestRayResultCallback;
  int triangle = -1;
  btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool normal_in_world) override {
    triangle = r.m_localShapeInfo ? r.m_localShapeInfo->m_triangleIndex : -1;
    return ClosestRayResultCallback::addSingleResult(r, normal_in_world);
  }
};

struct SweepCallback : btCollisionWorld::ClosestConvexResultCallback {
  using ClosestConvexResultCallback::ClosestConvexResultCallback;
  int triangle = -1;
  const btCollisionObject* only = nullptr;    // restrict to the static world and the movers
  const btCollisionObject* object = nullptr;  // what was hit
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    const auto* o = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    if (only && o != only && !(o->getCollisionFlags() & btCollisionObject::CF_KINEMATIC_OBJECT))
      return false;
    return ClosestConvexResultCallback::needsCollision(proxy);
  }
  btScalar addSingleResult(btCollisionWorld::LocalConvexResult& r, bool normal_in_world) override {
    triangle = r.m_localShapeInfo ? r.m_localShapeInfo->m_triangleIndex : -1;
    object = r.m_hitCollisionObject;
    return ClosestConvexResultCallback::addSingleResult(r, normal_in_world);
  }
};

}  // namespace

std::string_view EventName(SimEvent::Kind k) {
  switch (k) {
    case SimEvent::Kind::kCollision:
      return "collision";
    case SimEvent::Kind::kFall:
      return "fall";
    case SimEvent::Kind::kGoalReached:
      return "goal_reached";
  }
  return "unknown";
}

struct PhysicsWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btTriangleMesh mesh{true, false};
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  std::unique_ptr<btDefaultMotionState> motion;
  std::unique_ptr<btRigidBody> body;
  std::vector<std::pair<scenes::SurfaceClass, uint16_t>> labels;  // per triangle
  // People walking: kinematic upright cylinders (user index = instance id) moved by Move().
  std::vector<scenes::Mover> movers;
  std::vector<std::unique_ptr<btCylinderShapeZ>> mover_shapes;
  std::vector<std::unique_ptr<btRigidBody>> mover_bodies;

  // The label of what was hit: a mover's instance, or the static triangle's.
  RayHit FromObject(RayHit h, const btCollisionObject* o, int tri) const {
    if (o && o != body.get() && o->getUserIndex() > 0) {
      h.cls = scenes::SurfaceClass::kObstacle;
      h.instance = static_cast<uint16_t>(o->getUserIndex());
      return h;
    }
    return FromTriangle(h, tri);
  }

  RayHit FromTriangle(RayHit h, int tri) const {
    if (tri >= 0 && static_cast<size_t>(tri) < labels.size()) {
      h.cls = labels[tri].first;
      h.instance = labels[tri].second;
    }
    return h;
  }
};

PhysicsWorld::PhysicsWorld(const scenes::Scene& scene) : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.world.setGravity(btVector3(0, 0, -9.81));
  for (const auto& t : scene.triangles) {
    m.mesh.addTriangle(Bt(t.v[0].cast<double>()), Bt(t.v[1].cast<double>()),
                       Bt(t.v[2].cast<double>()), false);
    m.labels.emplace_back(t.cls, t.instance);
  }
  m.shape = std::make_unique<btBvhTriangleMeshShape>(&m.mesh, true);
  m.motion = std::make_unique<btDefaultMotionState>();
  m.body = std::make_unique<btRigidBody>(0.0, m.motion.get(), m.shape.get());
  m.body->setFriction(0.8);
  m.world.addRigidBody(m.body.get());
  m.movers = scene.movers;
  for (const auto& mv : scene.movers) {
    m.mover_shapes.push_back(
        std::make_unique<btCylinderShapeZ>(btVector3(mv.radius_m, mv.radius_m, mv.height_m / 2)));
    auto b = std::make_unique<btRigidBody>(0.0, nullptr, m.mover_shapes.back().get());
    b->setCollisionFlags(b->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    b->setActivationState(DISABLE_DEACTIVATION);
    b->setUserIndex(mv.instance);
    m.world.addRigidBody(b.get());
    m.mover_bodies.push_back(std::move(b));
  }
  MoveMovers(0.0);
}

PhysicsWorld::~PhysicsWorld() {
  for (auto& b : impl_->mover_bodies) impl_->world.removeRigidBody(b.get());
  impl_->world.removeRigidBody(impl_->body.get());
}

void PhysicsWorld::MoveMovers(double t) {
  auto& m = *impl_;
  for (size_t i = 0; i < m.movers.size(); ++i) {
    const scenes::Pose2 p = m.movers[i].PoseAt(t);
    btTransform x;
    x.setIdentity();
    x.setOrigin(Bt(p.position_W + Eigen::Vector3d(0, 0, m.movers[i].height_m / 2)));
    m.mover_bodies[i]->setWorldTransform(x);
    m.mover_bodies[i]->setInterpolationWorldTransform(x);
  }
}

RayHit PhysicsWorld::MoverContact(const Eigen::Vector3d& p_W, double radius) const {
  RayHit h;
  for (size_t i = 0; i < impl_->movers.size(); ++i) {
    const auto& mv = impl_->movers[i];
    const btVector3& o = impl_->mover_bodies[i]->getWorldTransform().getOrigin();
    const Eigen::Vector2d c(o.x(), o.y()), d = p_W.head<2>() - c;
    if (d.norm() > radius + mv.radius_m) continue;
    const Eigen::Vector2d at = c + d.normalized() * mv.radius_m;
    h.hit = true;
    h.point_W = Eigen::Vector3d(at.x(), at.y(), p_W.z());
    h.cls = scenes::SurfaceClass::kObstacle;
    h.instance = mv.instance;
    h.fraction = 0;
    return h;
  }
  return h;
}

RayHit PhysicsWorld::RayCast(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const {
  RayCallback cb(Bt(from), Bt(to));
  impl_->world.rayTest(Bt(from), Bt(to), cb);
  RayHit h;
  if (!cb.hasHit() || cb.m_collisionObject != impl_->body.get()) return h;
  h.hit = true;
  h.point_W = Ei(cb.m_hitPointWorld);
  h.normal_W = Ei(cb.m_hitNormalWorld).normalized();
  h.fraction = cb.m_closestHitFraction;
  return impl_->FromTriangle(h, cb.triangle);
}

RayHit PhysicsWorld::SweepSphere(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                 double radius) const {
  btSphereShape sphere(radius);
  btTransform a, b;
  a.setIdentity();
  b.setIdentity();
  a.setOrigin(Bt(from));
  b.setOrigin(Bt(to));
  SweepCallback cb(Bt(from), Bt(to));
  cb.only = impl_->body.get();
  impl_->world.convexSweepTest(&sphere, a, b, cb);
  RayHit h;
  if (!cb.hasHit()) return h;
  h.hit = true;
  h.point_W = Ei(cb.m_hitPointWorld);
  h.normal_W = Ei(cb.m_hitNormalWorld).normalized();
  h.fraction = cb.m_closestHitFraction;
  return impl_->FromObject(h, cb.object, cb.triangle);
}

void PhysicsWorld::StepDynamics(double dt) { impl_->world.stepSimulation(dt, 0); }

WalkerParams WalkerParams::Pedestrian() { return {}; }

WalkerParams WalkerParams::Wheelchair() {
  WalkerParams p;
  p.type = Type::kWheelchair;
  p.speed_mps = 0.5;  // typical indoor powered wheelchair (reference.md)
  p.camera_height_m = 1.0;
  p.camera_pitch_deg = 50.0;
  p.camera_forward_m = 0.3;
  p.max_yaw_rate_radps = 1.0;
  return p;
}

VelocityCommand Walker::Autopilot(const Eigen::Vector3d& pos, double yaw, double t,
                                  std::vector<SimEvent>& events) {
  if (external_) return command_;
  while (next_waypoint_ < waypoints_.size()) {
    const Eigen::Vector2d d = (waypoints_[next_waypoint_] - pos).head<2>();
    if (d.norm() > params_.waypoint_tolerance_m) break;
    if (++next_waypoint_ == waypoints_.size() && !goal_reached_) {
      goal_reached_ = true;
      events.push_back({SimEvent::Kind::kGoalReached, t, pos, "goal"});
    }
  }
  if (next_waypoint_ >= waypoints_.size()) return {};
  const Eigen::Vector2d d = (waypoints_[next_waypoint_] - pos).head<2>();
  const double err = Wrap(std::atan2(d.y(), d.x()) - yaw);
  VelocityCommand c;
  c.yaw_rate_radps = std::clamp(2.5 * err, -params_.max_yaw_rate_radps, params_.max_yaw_rate_radps);
  c.forward_mps = params_.speed_mps * std::max(0.0, std::cos(err));
  if (speed_limit_ >= 0) c.forward_mps = std::min(c.forward_mps, speed_limit_);
  commanded_speed_ = c.forward_mps;
  return c;
}

namespace {

std::string Describe(const RayHit& h) {
  std::ostringstream o;
  o << scenes::ClassName(h.cls) << " #" << h.instance;
  return o.str();
}

class Pedestrian final : public Walker {
 public:
  Pedestrian(PhysicsWorld& w, const WalkerParams& p, const Eigen::Vector3d& start, double yaw)
      : Walker(p), world_(w), pos_(start), yaw_(yaw) {
    // Settle onto the ground below the start.
    const RayHit g = world_.RayCast(pos_ + Eigen::Vector3d(0, 0, p.step_height_m),
                                    pos_ - Eigen::Vector3d(0, 0, 5));
    if (g.hit) pos_.z() = g.point_W.z();
  }

  void Step(double t, double dt, std::vector<SimEvent>& events) override {
    const VelocityCommand c = Autopilot(pos_, yaw_, t, events);
    yaw_ = Wrap(yaw_ + c.yaw_rate_radps * dt);
    const double v = c.forward_mps;
    speed_ = v;
    if (airborne_) {
      if (out_of_scene_) return;
      vz_ -= 9.81 * dt;
      const double z0 = pos_.z();
      pos_.z() += vz_ * dt;
      // The ray spans the whole step's fall, so a fast fall cannot pass through a floor.
      const RayHit g = world_.RayCast(Eigen::Vector3d(pos_.x(), pos_.y(), z0 + 0.5),
                                      pos_ - Eigen::Vector3d(0, 0, 0.01));
      if (!g.hit && fall_start_z_ - pos_.z() > kOutOfSceneM) {
        // Nothing below: fallen off the scene. Told once; the walker stays where it is.
        out_of_scene_ = true;
        std::ostringstream o;
        o.precision(2);
        o << std::fixed << "fell off the scene (nothing below, " << kOutOfSceneM << " m down)";
        events.push_back({SimEvent::Kind::kFall, t, pos_, o.str()});
        return;
      }
      if (g.hit && g.point_W.z() >= pos_.z()) {
        pos_.z() = g.point_W.z();
        airborne_ = false;
        vz_ = 0;
        const double drop = fall_start_z_ - pos_.z();
        if (drop > 0.25) {
          std::ostringstream o;
          o.precision(2);
          o << std::fixed << "dropped " << drop << " m";
          events.push_back({SimEvent::Kind::kFall, t, pos_, o.str()});
        }
      }
      return;
    }
    // Horizontal move: spheres at knee and chest height swept against the world; what is
    // below the step height is stepped over.
    const Eigen::Vector3d dir(std::cos(yaw_), std::sin(yaw_), 0);
    Eigen::Vector3d delta = dir * v * dt;
    if (v > 0) {
      const double r = params_.radius_m;
      double frac = 1.0;
      RayHit first;
      for (double h : {params_.step_height_m + r + 0.01, 1.2}) {
        const Eigen::Vector3d a = pos_ + Eigen::Vector3d(0, 0, h);
        const RayHit hit = world_.SweepSphere(a, a + delta + dir * 0.02, r);
        if (hit.hit && hit.fraction < frac && std::abs(hit.normal_W.z()) < 0.7) {
          frac = hit.fraction;
          first = hit;
        }
      }
      if (!first.hit) {
        // A person walking into the walker meets it even when the walker's sweep does not.
        first = world_.MoverContact(pos_ + delta, r);
        frac = first.hit ? 0.0 : 1.0;
      }
      if (first.hit) {
        delta *= std::max(0.0, frac - 0.05);
        if (t - last_collision_t_ > 1.0 || first.instance != last_collision_instance_) {
          events.push_back({SimEvent::Kind::kCollision, t, first.point_W, Describe(first)});
        }
        last_collision_t_ = t;
        last_collision_instance_ = first.instance;
      }
    }
    pos_ += delta;
    // Ground: step up or down by at most the step height; beyond that the walker falls.
    const RayHit g = GroundBelow(pos_);
    if (!g.hit || g.point_W.z() < pos_.z() - params_.step_height_m) {
      // A foot spans a crack (a seam between two floors): ground within a foot's half
      // length around keeps the walker up.
      if (!FootOnGround()) StartFall();
    } else {
      pos_.z() = g.point_W.z();
    }
    if (v > 0) phase_ += 2 * M_PI * params_.gait.frequency_hz * dt * (v / params_.speed_mps);
  }

  Eigen::Isometry3d BodyPose() const override {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = pos_;
    X.linear() = Eigen::AngleAxisd(yaw_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return X;
  }

  Eigen::Isometry3d CameraBodyPose() const override {
    const auto& gp = params_.gait;
    const double a = std::min(1.0, speed_ / std::max(1e-6, params_.speed_mps));
    const double bob = a * 0.5 * gp.bob_m * std::sin(phase_);
    const double sway = a * 0.5 * gp.sway_m * std::sin(phase_ / 2);
    const double pitch =
        params_.camera_pitch_deg * M_PI / 180 + a * gp.pitch_deg * M_PI / 180 * std::sin(phase_);
    const double roll = a * gp.roll_deg * M_PI / 180 * std::sin(phase_ / 2);
    Eigen::Isometry3d X = BodyPose();
    X.translate(Eigen::Vector3d(params_.camera_forward_m, sway, params_.camera_height_m + bob));
    X.rotate(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
    return X;
  }

 private:
  RayHit GroundBelow(const Eigen::Vector3d& p) const {
    return world_.RayCast(p + Eigen::Vector3d(0, 0, params_.step_height_m + 0.01),
                          p - Eigen::Vector3d(0, 0, 20));
  }

  bool FootOnGround() const {
    constexpr double kFootHalf = 0.1;
    for (const auto& o : {Eigen::Vector3d(kFootHalf, 0, 0), Eigen::Vector3d(-kFootHalf, 0, 0),
                          Eigen::Vector3d(0, kFootHalf, 0), Eigen::Vector3d(0, -kFootHalf, 0)}) {
      const RayHit g = GroundBelow(pos_ + o);
      if (g.hit && std::abs(g.point_W.z() - pos_.z()) <= params_.step_height_m) return true;
    }
    return false;
  }

  void StartFall() {
    airborne_ = true;
    vz_ = 0;
    fall_start_z_ = pos_.z();
  }

  PhysicsWorld& world_;
  Eigen::Vector3d pos_;
  double yaw_;
  double speed_ = 0;
  double phase_ = 0;
  static constexpr double kOutOfSceneM = 10.0;
  bool airborne_ = false;
  bool out_of_scene_ = false;
  double vz_ = 0;
  double fall_start_z_ = 0;
  double last_collision_t_ = -1e9;
  uint16_t last_collision_instance_ = 0;
};

class Wheelchair final : public Walker {
 public:
  Wheelchair(PhysicsWorld& w, const WalkerParams& p, const Eigen::Vector3d& start, double yaw)
      : Walker(p), world_(w) {
    auto& bw = world_.impl().world;
    // Chassis and seat box above four wheel spheres; the body origin is on the ground.
    chassis_ = std::make_unique<btBoxShape>(btVector3(0.35, 0.3, 0.2));
    wheel_ = std::make_unique<btSphereShape>(kWheelR);
    compound_ = std::make_unique<btCompoundShape>();
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(btVector3(0, 0, 0.45));
    compound_->addChildShape(tr, chassis_.get());
    for (double x : {-0.25, 0.25}) {
      for (double y : {-0.28, 0.28}) {
        tr.setOrigin(btVector3(x, y, kWheelR));
        compound_->addChildShape(tr, wheel_.get());
      }
    }
    const double mass = 120.0;  // chair and user
    btVector3 inertia;
    compound_->calculateLocalInertia(mass, inertia);
    btTransform start_tr;
    start_tr.setIdentity();
    const RayHit g =
        world_.RayCast(start + Eigen::Vector3d(0, 0, 0.5), start - Eigen::Vector3d(0, 0, 5));
    const double z = g.hit ? g.point_W.z() : start.z();
    start_tr.setOrigin(btVector3(start.x(), start.y(), z + 0.005));
    start_tr.setRotation(btQuaternion(btVector3(0, 0, 1), yaw));
    motion_ = std::make_unique<btDefaultMotionState>(start_tr);
    btRigidBody::btRigidBodyConstructionInfo info(mass, motion_.get(), compound_.get(), inertia);
    info.m_friction = 0.9;
    body_ = std::make_unique<btRigidBody>(info);
    body_->setActivationState(DISABLE_DEACTIVATION);
    bw.addRigidBody(body_.get());
  }

  ~Wheelchair() override { world_.impl().world.removeRigidBody(body_.get()); }

  void Step(double t, double dt, std::vector<SimEvent>& events) override {
    const Eigen::Isometry3d X = BodyPose();
    const double yaw = std::atan2(X.linear()(1, 0), X.linear()(0, 0));
    VelocityCommand c = Autopilot(X.translation(), yaw, t, events);
    // Drive while any wheel touches the ground (the rear wheels push the chair over an edge);
    // stall on slopes beyond the climb limit.
    const Eigen::Vector3d up = X.linear().col(2);
    bool grounded = false;
    for (double x : {-0.25, 0.25}) {
      for (double y : {-0.28, 0.28}) {
        grounded =
            grounded ||
            world_.RayCast(X * Eigen::Vector3d(x, y, 0.1), X * Eigen::Vector3d(x, y, -0.05)).hit;
      }
    }
    const Eigen::Vector3d fwd = X.linear().col(0);
    const double climb = std::asin(std::clamp(fwd.z(), -1.0, 1.0)) * 180 / M_PI;
    if (climb > params_.max_climb_deg && c.forward_mps > 0) c.forward_mps = 0;
    btVector3 v = body_->getLinearVelocity();
    btVector3 w = body_->getAngularVelocity();
    if (grounded && up.z() > 0.5) {
      // Along the chassis' forward axis (up a ramp when it is pitched); gravity keeps z
      // otherwise, so the chair can still drop.
      const Eigen::Vector3d hv = fwd * c.forward_mps;
      const double vz = hv.z() > 0 ? std::max<double>(v.z(), hv.z()) : v.z();
      body_->setLinearVelocity(btVector3(hv.x(), hv.y(), vz));
      body_->setAngularVelocity(btVector3(w.x(), w.y(), c.yaw_rate_radps));
    }
    world_.StepDynamics(dt);
    // Falls: more than 5 cm lost within 0.5 s.
    const double z = BodyPose().translation().z();
    history_.emplace_back(t, z);
    while (!history_.empty() && history_.front().first < t - 0.5) history_.pop_front();
    double zmax = z;
    for (const auto& [ht, hz] : history_) zmax = std::max(zmax, hz);
    if (zmax - z > 0.05 && !falling_) {
      falling_ = true;
      std::ostringstream o;
      o.precision(2);
      o << std::fixed << "dropped " << zmax - z << " m within 0.5 s";
      events.push_back({SimEvent::Kind::kFall, t, BodyPose().translation(), o.str()});
    } else if (zmax - z < 0.01) {
      falling_ = false;
    }
    // Collisions: contacts whose normal is mostly horizontal (not the ground under the wheels).
    auto& disp = world_.impl().dispatcher;
    for (int i = 0; i < disp.getNumManifolds(); ++i) {
      const btPersistentManifold* m = disp.getManifoldByIndexInternal(i);
      const bool mine = m->getBody0() == body_.get() || m->getBody1() == body_.get();
      if (!mine) continue;
      for (int k = 0; k < m->getNumContacts(); ++k) {
        const btManifoldPoint& pt = m->getContactPoint(k);
        if (pt.getDistance() > 0.005 || std::abs(pt.m_normalWorldOnB.z()) > 0.6) continue;
        const bool first = m->getBody0() == body_.get();
        const int tri = first ? pt.m_index1 : pt.m_index0;
        RayHit h;
        h.point_W = Ei(pt.getPositionWorldOnB());
        h = world_.impl().FromObject(h, first ? m->getBody1() : m->getBody0(), tri);
        if (t - last_collision_t_ > 1.0 || h.instance != last_collision_instance_) {
          events.push_back({SimEvent::Kind::kCollision, t, h.point_W, Describe(h)});
        }
        last_collision_t_ = t;
        last_collision_instance_ = h.instance;
      }
    }
  }

  Eigen::Isometry3d BodyPose() const override {
    const btTransform& tr = body_->getWorldTransform();
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    const btQuaternion q = tr.getRotation();
    X.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
    X.translation() = Ei(tr.getOrigin());
    return X;
  }

  Eigen::Isometry3d CameraBodyPose() const override {
    Eigen::Isometry3d X = BodyPose();
    X.translate(Eigen::Vector3d(params_.camera_forward_m, 0, params_.camera_height_m));
    X.rotate(Eigen::AngleAxisd(params_.camera_pitch_deg * M_PI / 180, Eigen::Vector3d::UnitY()));
    return X;
  }

 private:
  static constexpr double kWheelR = 0.1;
  PhysicsWorld& world_;
  std::unique_ptr<btBoxShape> chassis_;
  std::unique_ptr<btSphereShape> wheel_;
  std::unique_ptr<btCompoundShape> compound_;
  std::unique_ptr<btDefaultMotionState> motion_;
  std::unique_ptr<btRigidBody> body_;
  std::deque<std::pair<double, double>> history_;
  bool falling_ = false;
  double last_collision_t_ = -1e9;
  uint16_t last_collision_instance_ = 0;
};

}  // namespace

std::unique_ptr<Walker> MakePedestrian(PhysicsWorld& world, const WalkerParams& p,
                                       const Eigen::Vector3d& start_W, double yaw) {
  return std::make_unique<Pedestrian>(world, p, start_W, yaw);
}

std::unique_ptr<Walker> MakeWheelchair(PhysicsWorld& world, const WalkerParams& p,
                                       const Eigen::Vector3d& start_W, double yaw) {
  return std::make_unique<Wheelchair>(world, p, start_W, yaw);
}

}  // namespace wayfind::sim
