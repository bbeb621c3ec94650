#include "loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace wayfind::apps {
namespace {

double Yaw(const Eigen::Isometry3d& X_WB) {
  const Eigen::Vector3d x = X_WB.linear().col(0);
  return std::atan2(x.y(), x.x());
}

}  // namespace

LoopResult RunClosedLoop(const sim::Scenario& sc, const LoopOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  LoopResult res;
  sim::ScenarioRun run(sc, true);
  run.set_render_color(opt.color || opt.stack.color_floor.enabled);  // the colour floor reads it
  SessionOptions so;
  so.stack = opt.stack;
  if (so.stack.camera.height_m <= 0) so.stack.camera.height_m = sc.walker.camera_height_m;
  so.wheelchair = opt.user == User::kWheelchair;
  Session session(so);
  std::vector<double> stack_ms;
  double user_stop_until = -1;  // the simulated pedestrian waits after a danger message
  bool user_halted = false;     // stopped by a drop-off: probes with the cane
  Eigen::Vector3d halted_at_W = Eigen::Vector3d::Zero();
  double halted_for_m = 0;  // walked this far with the cane on ground, the drop-off was false
  double stairs_down_known_until = -1;  // the drop-off ahead is known to be stairs
  double step_down_until = -1;          // ... or a step down (a kerb)
  auto fault_at = [&](double t, Fault::Kind k) {
    return std::any_of(opt.faults.begin(), opt.faults.end(),
                       [&](const Fault& f) { return f.kind == k && t >= f.from_s && t < f.to_s; });
  };
  auto deliver = [&](feedback::GuideOutput out, double t) {
    if (opt.belt) opt.belt->Deliver(t, out);
    if (out.cut_speech) {
      // The sentence being said is the last one delivered.
      if (!res.message_cut_t.empty()) res.message_cut_t.back() = t;
      if (opt.audio) res.audio.CutSpeech(t);
    }
    for (const auto& m : out.speech) {
      res.messages.push_back(m);
      res.message_positions_W.push_back(run.walker().BodyPose().translation());
      res.message_yaws_rad.push_back(Yaw(run.walker().BodyPose()));
      res.message_cut_t.push_back(-1);
      if (opt.on_message) opt.on_message(m);
      if (opt.audio) res.audio.AddSpeech(t, m.text);
      if (opt.user == User::kGuide) {
        // The simulated user: stops at danger and "no way", slows at stairs, resumes on a
        // free way ahead.
        // A drop-off halts the user until it is known for stairs going down, which are then
        // taken carefully, or until the cane shows it false (below).
        // A step down (a kerb) is taken carefully, like stairs.
        if (m.kind == feedback::MessageKind::kDropoff && m.action == feedback::Action::kStairsDown)
          step_down_until = t + 10.0;
        else if (m.kind == feedback::MessageKind::kDropoff && t > stairs_down_known_until) {
          user_halted = true;
          halted_at_W = run.walker().BodyPose().translation();
          halted_for_m = std::max(1.0, m.claim.distance_m) + 0.5;
        }
        if (m.kind == feedback::MessageKind::kStairs && m.action == feedback::Action::kStairsDown) {
          user_halted = false;
          stairs_down_known_until = t + 10.0;
        }
        if (m.priority == feedback::Priority::kDanger || m.action == feedback::Action::kNoWay) {
          user_stop_until = t + 1.0;
        }
      }
    }
    if (opt.audio) {
      for (const auto& b : out.beeps) res.audio.AddBeep(t, b);
    }
  };
  auto advise = [&](double t, const Session::Output& o, bool record) {
    const feedback::WheelchairCommand& c = o.command;
    if (record) res.commands.push_back({t, c.speed_limit_mps, c.stop, c.reason});
    run.walker().SetSpeedLimit(c.speed_limit_mps);
    if (o.command_changed && opt.on_command) opt.on_command(t, c);
  };
  sim::ScenarioRun::Output what;
  sensors::RgbdFrame frame;
  double last_frame_t = 0;
  while (run.Advance(what)) {
    const double t = run.time_s();
    if (what == sim::ScenarioRun::Output::kImu) {
      if (fault_at(t, Fault::Kind::kImuGone)) {
        session.LoseAttitude();
      } else {
        session.AddAttitude(t, run.imu());
      }
      // Between frames the watchdog keeps time.
      const Session::Output& o = session.Tick(t);
      if (opt.user == User::kWheelchair) {
        advise(t, o, t - last_frame_t > 0.1);
      } else {
        deliver(o.guide, t);
      }
      continue;
    }
    if (fault_at(t, Fault::Kind::kCameraSilent)) continue;  // no frame arrives
    frame = run.frame();
    if (fault_at(t, Fault::Kind::kZeroFrames))
      std::fill(frame.depth.mm.begin(), frame.depth.mm.end(), 0);
    if (fault_at(t, Fault::Kind::kBadValues)) {
      for (size_t i = 0; i < frame.depth.mm.size(); ++i)
        frame.depth.mm[i] = static_cast<uint16_t>((i * 7919) % 65535 + 1);
    }
    last_frame_t = t;
    const Session::Output& o = session.Frame(t, frame, run.walker().commanded_speed());
    const stack::SceneReport& r = *o.report;
    ++res.frames;
    res.trajectory.push_back(
        {t, run.walker().BodyPose().translation(), Yaw(run.walker().BodyPose())});
    res.valid_frames += r.valid;
    stack_ms.push_back(r.times.total_ms);
    if (opt.on_frame) opt.on_frame(frame, r, run);
    if (opt.user == User::kWheelchair) {
      advise(t, o, true);
    } else {
      deliver(o.guide, t);
      double limit = -1;
      if (t < user_stop_until) limit = 0;
      // Halted by a drop-off: on slowly while the cane finds ground a metre ahead (as a cane
      // user would), until the edge is known for stairs; past where the edge was said to be
      // with ground all the way, the warning was false and the user walks on.
      if (user_halted) {
        limit = run.CaneFindsDrop(1.0) ? 0.0 : 0.3;
        if (limit > 0 &&
            (run.walker().BodyPose().translation() - halted_at_W).norm() > halted_for_m)
          user_halted = false;
      }
      if (r.stairs.found && !r.stairs.up && r.stairs.distance_m < 1.5 && !user_halted)
        limit = 0.3;  // carefully
      if (t < step_down_until && r.dropoff.found && r.dropoff.distance_m < 1.5 && !user_halted)
        limit = 0.3;
      run.walker().SetSpeedLimit(limit);
    }
  }
  for (const auto& e : run.events()) {
    res.collisions += e.kind == sim::SimEvent::Kind::kCollision;
    res.falls += e.kind == sim::SimEvent::Kind::kFall;
  }
  if (opt.belt) opt.belt->Off(run.time_s());
  res.events = run.events();
  res.goal_reached = run.walker().goal_reached();
  res.final_position_W = run.walker().BodyPose().translation();
  std::sort(stack_ms.begin(), stack_ms.end());
  if (!stack_ms.empty()) res.stack_ms_median = stack_ms[stack_ms.size() / 2];
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace wayfind::apps
