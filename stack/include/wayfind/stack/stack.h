// The perception stack: RGB-D frame + latest attitude sample -> SceneReport.
// Sees only sensors/ types, so the same code runs on the simulator and on a real camera.
// Process() runs the stages of stack/src/stages.h in order, each in a file of its own,
// and times each (SceneReport::times): preprocess, gravity hint and planes, levelling,
// classification, stairs, ramps, floor at other levels, labels, obstacles and bumps,
// drop-offs, terrain grid, free directions, smoothness, colour floor. What they hand each
// other is documented field by field in stack/src/frame_state.h.
// Per-pixel and per-grid-cell buffers are allocated on the first frame and reused; what
// Process() still allocates is small and bounded (lists of planes, clusters, stair levels).
// Keeps a little state between frames: stairs going up seen in the last 3 s (their riser),
// so that from on them the landing stays floor; the attitude sensor's offset as learnt off
// the floor (clusters of the last frames' measures, and the last 64 stretches of floor
// walked, each one orientation: a level walked again after a ramp is the level); the bumps
// found in the last 0.5 s, as a bump is reported once a second frame finds it
// (SceneReport::unconfirmed_bumps: the rest).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "wayfind/sensors/frames.h"
#include "wayfind/stack/params.h"
#include "wayfind/stack/preprocess.h"
#include "wayfind/stack/report.h"

namespace wayfind::stack {

class Stack {
 public:
  explicit Stack(const StackParams& params = {});
  ~Stack();
  /// Processes one frame. `imu` is the latest attitude sample (roll/pitch of the camera
  /// body frame, REP-103), or nullopt when there is none: gravity then comes from the
  /// dominant floor plane. The report stays valid until the next call.
  const SceneReport& Process(const sensors::RgbdFrame& frame,
                             const std::optional<sensors::ImuSample>& imu);
  const StackParams& params() const { return params_; }
  /// The organized cloud in G of the last frame (NaN where invalid).
  const std::vector<Eigen::Vector3f>& cloud_G() const;

 private:
  StackParams params_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wayfind::stack
