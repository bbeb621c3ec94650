// Source interfaces the stack reads from. The simulator, recordings and real hardware
// implement them; the stack never knows which one it is talking to.
#pragma once

#include <optional>
#include <string>

#include "wayfind/sensors/frames.h"

namespace wayfind::sensors {

/// What a timed read of a source gave.
enum class ReadStatus { kFrame, kTimeout, kEnd };

/// A stream of RGB-D frames. Next() blocks until a frame is ready or the stream ends.
class RgbdSource {
 public:
  virtual ~RgbdSource() = default;
  /// Fills `frame` (reusing its buffers) and returns true; false at the end of the stream.
  virtual bool Next(RgbdFrame& frame) = 0;
  /// Waits at most `timeout_s` for a frame. Live sources override it so a silent camera is
  /// noticed; recorded ones always have the next frame ready.
  virtual ReadStatus Read(RgbdFrame& frame, double timeout_s) {
    (void)timeout_s;
    return Next(frame) ? ReadStatus::kFrame : ReadStatus::kEnd;
  }
  /// Intrinsics of the frames this source delivers.
  virtual Intrinsics intrinsics() const = 0;
  virtual std::string description() const = 0;
};

/// A stream of IMU / attitude samples.
class ImuSource {
 public:
  virtual ~ImuSource() = default;
  /// Next sample, or nullopt at the end of the stream.
  virtual std::optional<ImuSample> Next() = 0;
  /// Waits at most `timeout_s` for a sample (0 = only what has arrived); nullopt when none.
  /// Live sources override it; recorded ones have every sample ready.
  virtual std::optional<ImuSample> NextFor(double timeout_s) {
    (void)timeout_s;
    return Next();
  }
  virtual std::string description() const = 0;
};

}  // namespace wayfind::sensors
