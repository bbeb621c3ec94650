#include "live.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "wayfind/feedback/sinks.h"

namespace wayfind::apps {

LiveResult RunLive(sensors::RgbdSource& camera, sensors::ImuSource* imu, const LiveOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto now_s = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  auto print = [&](const std::string& s) {
    if (o.print) o.print(s);
  };
  LiveResult res;
  SessionOptions so;
  so.stack = o.stack;
  so.stack.camera.height_m = o.camera_height_m;
  so.wheelchair = o.wheelchair;
  so.imu_max_age_s = o.imu_max_age_s;
  Session session(so);
  bool imu_reported_lost = false;
  bool audio_lost = false;
  std::vector<double> stack_ms;
  sensors::RgbdFrame frame;
  // What the session says: the guide's messages, or each change of the wheelchair's command.
  auto tell = [&](double t, const Session::Output& out) {
    if (o.wheelchair) {
      if (!out.command_changed) return;
      const feedback::WheelchairCommand& c = out.command;
      res.commands.push_back({t, c.speed_limit_mps, c.stop, c.reason});
      print(feedback::CommandLine(t, c));
      return;
    }
    feedback::GuideOutput g = out.guide;
    if (o.belt) o.belt->Deliver(now_s(), g);
    if (o.audio) {
      o.audio->Deliver(t, g);
      if (!audio_lost && !o.audio->ok()) {
        audio_lost = true;
        print("audio: " + o.audio->status() + "; going on without sound");
      }
    }
    for (const auto& m : g.speech) {
      res.messages.push_back(m);
      print(feedback::ConsoleLine(m));
    }
  };
  while (true) {
    const double t = now_s();
    if (o.stop && o.stop->load()) {
      res.ended = "stopped by the user";
      break;
    }
    if (o.max_duration_s >= 0 && t >= o.max_duration_s) {
      res.ended = "duration reached";
      break;
    }
    if (o.max_frames >= 0 && res.frames >= o.max_frames) {
      res.ended = "frame limit reached";
      break;
    }
    // Attitude: what has arrived, for at most 20 ms (a flood must not starve the camera or
    // the stop request); the newest one counts.
    const double drain_until = now_s() + 0.02;
    while (imu != nullptr && now_s() < drain_until && !(o.stop && o.stop->load())) {
      auto s = imu->NextFor(0.0);
      if (!s) break;
      ++res.imu_samples;
      if (o.record) o.record->AddImu(*s);
      if (session.AddAttitude(now_s(), *s)) imu_reported_lost = false;
    }
    const double age = session.AttitudeAge(now_s());
    if (imu != nullptr && !imu_reported_lost && std::isfinite(age) && age > o.imu_max_age_s) {
      print("attitude sensor silent: tilt now comes from the floor");
      imu_reported_lost = true;
    }
    const sensors::ReadStatus rs = camera.Read(frame, o.poll_s);
    if (rs == sensors::ReadStatus::kEnd) {
      res.ended = "camera stream ended";
      break;
    }
    const double tf = now_s();
    if (rs == sensors::ReadStatus::kTimeout) {
      ++res.camera_timeouts;
      if (!o.run_stack) continue;
      tell(tf, session.Tick(tf));
      continue;
    }
    ++res.frames;
    if (o.record) o.record->AddFrame(frame);
    if (!o.run_stack) continue;
    const Session::Output& out = session.Frame(tf, frame, o.chair_speed_mps);
    stack_ms.push_back(out.report->times.total_ms);
    res.valid_frames += out.report->valid;
    tell(tf, out);
  }
  if (!stack_ms.empty()) {
    std::nth_element(stack_ms.begin(), stack_ms.begin() + stack_ms.size() / 2, stack_ms.end());
    res.stack_ms_median = stack_ms[stack_ms.size() / 2];
  }
  res.wall_s = now_s();
  if (o.belt) o.belt->Off(res.wall_s);
  return res;
}

}  // namespace wayfind::apps
