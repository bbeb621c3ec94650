#include "loop.h"

#include <algorithm>
#include <chrono>

namespace wayfind::apps {

LoopResult RunClosedLoop(const sim::Scenario& sc, const LoopOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  LoopResult res;
  sim::ScenarioRun run(sc, true);
  stack::StackParams sp;
  sp.camera.height_m = sc.walker.camera_height_m;
  stack::Stack st(sp);
  feedback::Guide guide;
  feedback::WheelchairAdvisor advisor;
  std::optional<sensors::ImuSample> imu;
  std::vector<double> stack_ms;
  double user_stop_until = -1;          // the simulated pedestrian waits after a danger message
  bool user_halted = false;             // stopped for good (a drop-off ahead)
  double stairs_down_known_until = -1;  // the drop-off ahead is known to be stairs
  auto fault_at = [&](double t, Fault::Kind k) {
    return std::any_of(opt.faults.begin(), opt.faults.end(),
                       [&](const Fault& f) { return f.kind == k && t >= f.from_s && t < f.to_s; });
  };
  auto deliver = [&](feedback::GuideOutput out, double t) {
    if (opt.belt) opt.belt->Deliver(t, out);
    for (const auto& m : out.speech) {
      res.messages.push_back(m);
      res.message_positions_W.push_back(run.walker().BodyPose().translation());
      if (opt.on_message) opt.on_message(m);
      if (opt.audio) res.audio.AddSpeech(t, m.text);
      if (opt.user == User::kGuide) {
        // The simulated user: stops at danger and "no way", slows at stairs, resumes on a
        // free way ahead.
        // A drop-off halts the user until it is known for stairs going down, which are then
        // taken carefully.
        if (m.kind == "dropoff" && t > stairs_down_known_until) user_halted = true;
        if (m.kind == "stairs" && m.text.find("down") != std::string::npos) {
          user_halted = false;
          stairs_down_known_until = t + 10.0;
        }
        if (m.priority == feedback::Priority::kDanger ||
            m.text.find("no way") != std::string::npos) {
          user_stop_until = t + 1.0;
        }
      }
    }
    if (opt.audio) {
      for (const auto& b : out.beeps) res.audio.AddBeep(t, b);
    }
  };
  feedback::WheelchairCommand said;  // the last command reported through on_command
  said.reason = "(none)";
  auto advise = [&](double t, const feedback::WheelchairCommand& c, bool record) {
    if (record) res.commands.push_back({t, c.speed_limit_mps, c.stop, c.reason});
    run.walker().SetSpeedLimit(c.speed_limit_mps);
    if (c.stop != said.stop ||
        feedback::ReasonGist(c.reason) != feedback::ReasonGist(said.reason)) {
      said = c;
      if (opt.on_command) opt.on_command(t, c);
    }
  };
  sim::ScenarioRun::Output what;
  sensors::RgbdFrame frame;
  double last_frame_t = 0;
  while (run.Advance(what)) {
    const double t = run.time_s();
    if (what == sim::ScenarioRun::Output::kImu) {
      if (fault_at(t, Fault::Kind::kImuGone)) {
        imu.reset();
      } else {
        imu = run.imu();
      }
      // Between frames the watchdog keeps time.
      if (opt.user == User::kWheelchair) {
        advise(t, advisor.Tick(t), t - last_frame_t > 0.1);
      } else {
        deliver(guide.Tick(t), t);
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
    const stack::SceneReport& r = st.Process(frame, imu);
    ++res.frames;
    res.valid_frames += r.valid;
    stack_ms.push_back(r.times.total_ms);
    if (opt.on_frame) opt.on_frame(frame, r, run);
    if (opt.user == User::kWheelchair) {
      advise(t, advisor.Update(t, r, run.walker().commanded_speed()), true);
    } else {
      deliver(guide.Update(t, r), t);
      double limit = -1;
      if (t < user_stop_until) limit = 0;
      // Halted by a drop-off: edge closer to probe it (as a cane user would), never nearer
      // than 1.2 m while it is not known for stairs.
      if (user_halted) limit = r.valid && r.dropoff.found && r.dropoff.distance_m > 1.2 ? 0.3 : 0.0;
      if (r.stairs.found && !r.stairs.up && r.stairs.distance_m < 1.5 && !user_halted)
        limit = 0.3;  // carefully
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
