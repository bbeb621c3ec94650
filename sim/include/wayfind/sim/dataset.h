// Benchmark datasets from scenarios, one folder per sequence in the TUM RGB-D layout:
//   rgb/ depth/ labels/  PNGs named by time stamp (depth: 16-bit, value / 5000 = metres of z in
//                        the optical frame, 0 = no reading; labels: class ids, docs/labels.md)
//   rgb.txt depth.txt associations.txt groundtruth.txt (optical centre X_WC: tx ty tz qx qy qz qw)
//   accelerometer.txt    (timestamp ax ay az, IMU frame S = camera body: x forward, y left, z up)
//   imu0/data.csv        (EuRoC: ns, gyro rad/s, accel m/s^2, in S)
//   imu0/attitude.csv    (ns, roll, pitch, yaw in rad: the attitude sensor's output)
//   camera.yaml truth.json events.json scenario.yaml, and .complete when the sequence is done.
// Every file goes through a temporary name and a rename. Each frame's noise has its own seed,
// so a rerun after an interruption skips frames already written and ends byte-identical.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wayfind/sim/scenario.h"

namespace wayfind::sim {

struct DatasetOptions {
  int64_t max_frames = -1;  // camera frames per sequence; -1 = the scenario's duration
  /// Threads rendering frames (each its own renderer); the files are those of one job.
  int jobs = 1;
  /// Called after each frame with (frames done, frames expected).
  std::function<void(uint64_t, uint64_t)> progress;
};

struct SequenceResult {
  uint64_t frames = 0;           // camera frames in the sequence
  uint64_t frames_rendered = 0;  // rendered in this call (the rest existed already)
  bool skipped = false;          // the sequence was complete already
  std::vector<SimEvent> events;
};

/// Writes one sequence into `dir` (created). Throws std::runtime_error on I/O failure.
SequenceResult WriteSequence(const Scenario& scenario, const std::string& dir,
                             const DatasetOptions& options);

/// The scenarios of shard i (0-based) of n: every n-th of the list, starting at i.
std::vector<std::string> ShardOf(const std::vector<std::string>& items, int i, int n);

}  // namespace wayfind::sim
