// The live loop on the host clock: a camera that stalls must stop the wheelchair within the
// watchdog time and say "Sensor lost" to the pedestrian; both recover when frames return.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "live.h"

namespace wayfind::apps {
namespace {

using Clock = std::chrono::steady_clock;

// A level floor seen by a camera 1.3 m up, pitched down 20 deg, at 30 Hz; silent in
// [stall_from, stall_to) seconds after construction.
class FloorCamera final : public sensors::RgbdSource {
 public:
  FloorCamera(double stall_from, double stall_to, double end)
      : t0_(Clock::now()), from_(stall_from), to_(stall_to), end_(end) {
    k_ = sensors::Intrinsics::FromFov(320, 240, 57, 43);
    const double pitch = 20 * M_PI / 180, h = 1.3;
    floor_.Resize(k_.width, k_.height);
    for (int v = 0; v < k_.height; ++v) {
      for (int u = 0; u < k_.width; ++u) {
        // Ray (x, y, 1) in the optical frame; gravity there is (0, cos p, sin p).
        const double y = (v - k_.cy) / k_.fy;
        const double down = y * std::cos(pitch) + std::sin(pitch);
        const double z = down > 1e-6 ? h / down : 0;
        floor_.at(u, v) = z > 0.5 && z < 4.5 ? static_cast<uint16_t>(std::lround(z * 1000)) : 0;
      }
    }
  }
  bool Next(sensors::RgbdFrame& f) override { return Read(f, 1.0) == sensors::ReadStatus::kFrame; }
  sensors::ReadStatus Read(sensors::RgbdFrame& f, double timeout_s) override {
    const double t = Elapsed();
    if (t >= end_) return sensors::ReadStatus::kEnd;
    if (t >= from_ && t < to_) {
      std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
      return sensors::ReadStatus::kTimeout;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(33));
    f.depth = floor_;
    f.intrinsics = k_;
    f.stamp_ns = static_cast<sensors::TimestampNs>(Elapsed() * 1e9);
    f.sequence = n_++;
    if (t < from_) last_before_stall_ = Elapsed();
    return sensors::ReadStatus::kFrame;
  }
  sensors::Intrinsics intrinsics() const override { return k_; }
  std::string description() const override { return "test floor camera"; }
  /// When the last frame before the silence was handed over (seconds since construction).
  double last_before_stall() const { return last_before_stall_; }

 private:
  double Elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  Clock::time_point t0_;
  double from_, to_, end_;
  sensors::Intrinsics k_;
  sensors::DepthImage floor_;
  uint64_t n_ = 0;
  double last_before_stall_ = 0;
};

TEST(Live, WheelchairStopsWithin200msOfASilentCameraAndGoesOnAfter) {
  FloorCamera cam(1.0, 1.6, 2.6);
  LiveOptions o;
  o.wheelchair = true;
  o.camera_height_m = 1.3;
  const LiveResult r = RunLive(cam, nullptr, o);
  EXPECT_EQ(r.ended, "camera stream ended");
  EXPECT_GT(r.frames, 10);
  EXPECT_GT(r.valid_frames, r.frames * 9 / 10) << "a level floor is seen";
  EXPECT_GT(r.camera_timeouts, 10);
  bool went_before = false, stopped = false, went_after = false;
  for (const auto& c : r.commands) {
    if (c.t < 1.0 && !c.stop) went_before = true;
    if (c.stop && c.reason.find("no valid frame") != std::string::npos) {
      stopped = true;
      // 200 ms after the last frame, plus one poll and the time the stack took on that frame
      // (a few ms here; more under the sanitizers).
      const double late = 0.02 + 0.01 + 3e-3 * r.stack_ms_median;
      EXPECT_GT(c.t, cam.last_before_stall() + 0.2 - 0.02);  // the clocks start apart by ms
      EXPECT_LE(c.t, cam.last_before_stall() + 0.2 + late) << "the watchdog is 200 ms";
    }
    if (c.t > 1.6 && !c.stop) went_after = true;
  }
  EXPECT_TRUE(went_before);
  EXPECT_TRUE(stopped);
  EXPECT_TRUE(went_after);
}

TEST(Live, PedestrianHearsSensorLostOnceAndTheLimitsEndTheSession) {
  FloorCamera cam(0.8, 2.0, 10.0);
  LiveOptions o;
  o.max_duration_s = 2.4;
  std::vector<std::string> lines;
  o.print = [&](const std::string& s) { lines.push_back(s); };
  const LiveResult r = RunLive(cam, nullptr, o);
  EXPECT_EQ(r.ended, "duration reached");
  int lost = 0;
  for (const auto& m : r.messages) lost += m.text.find("Sensor lost") != std::string::npos;
  EXPECT_EQ(lost, 1) << "said once, not at every poll";
  EXPECT_EQ(lines.size(), r.messages.size());
}

}  // namespace
}  // namespace wayfind::apps
