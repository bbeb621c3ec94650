// Source interfaces the stack reads from. The simulator, recordings and real hardware
// implement them; the stack never knows which one it is talking to.
#pragma once

#include <optional>
#include <string>

#include "wayfind/sensors/frames.h"

namespace wayfind::sensors {

/// A stream of RGB-D frames. Next() blocks until a frame is ready or the stream ends.
class RgbdSource {
 public:
  virtual ~RgbdSource() = default;
  /// Fills `frame` (reusing its buffers) and returns true; false at the end of the stream.
  virtual bool Next(RgbdFrame& frame) = 0;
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
  virtual std::string description() const = 0;
};

}  // namespace wayfind::sensors
