#include "live.h"

#include <algorithm>
#include <cctype>
#include <chrono>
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
  stack::StackParams sp;
  sp.camera.height_m = o.camera_height_m;
  stack::Stack st(sp);
  feedback::Guide guide;
  feedback::WheelchairAdvisor advisor;
  std::optional<sensors::ImuSample> att;
  double att_arrival_s = -1e9;
  bool imu_reported_lost = false;
  std::vector<double> stack_ms;
  sensors::RgbdFrame frame;
  // A command is printed when it changes; numbers inside the reason do not count as a change.
  auto command = [&](double t, const feedback::WheelchairCommand& c) {
    if (res.commands.empty() ||
        feedback::ReasonGist(res.commands.back().reason) != feedback::ReasonGist(c.reason) ||
        res.commands.back().stop != c.stop) {
      res.commands.push_back({t, c.speed_limit_mps, c.stop, c.reason});
      print(feedback::CommandLine(t, c));
    }
  };
  auto speak = [&](feedback::GuideOutput out) {
    if (o.belt) o.belt->Deliver(now_s(), out);
    for (const auto& m : out.speech) {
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
    // Attitude: everything that has arrived; the newest one counts.
    while (imu != nullptr) {
      auto s = imu->NextFor(0.0);
      if (!s) break;
      ++res.imu_samples;
      if (o.record) o.record->AddImu(*s);
      if (s->rpy_rad) {
        att = s;
        att_arrival_s = now_s();
        imu_reported_lost = false;
      }
    }
    if (imu != nullptr && !imu_reported_lost && att && now_s() - att_arrival_s > o.imu_max_age_s) {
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
      if (o.wheelchair) {
        command(tf, advisor.Tick(tf));
      } else {
        speak(guide.Tick(tf));
      }
      continue;
    }
    ++res.frames;
    if (o.record) o.record->AddFrame(frame);
    if (!o.run_stack) continue;
    const bool att_fresh = att && tf - att_arrival_s <= o.imu_max_age_s;
    const auto c0 = Clock::now();
    const auto& report = st.Process(frame, att_fresh ? att : std::nullopt);
    stack_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - c0).count());
    res.valid_frames += report.valid;
    if (o.wheelchair) {
      command(tf, advisor.Update(tf, report, o.chair_speed_mps));
    } else {
      speak(guide.Update(tf, report));
    }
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
