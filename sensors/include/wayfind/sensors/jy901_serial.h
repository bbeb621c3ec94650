// The JY-901 attitude sensor on a serial line as an ImuSource: a tty (set raw, 8N1, at the given
// baud rate with termios) or any other byte stream (a file, a FIFO, a pseudo-terminal).
// Samples are in the sensor's body frame S (see frames.h) and stamped with the host's
// monotonic clock, in nanoseconds since the source was opened.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "wayfind/sensors/jy901.h"
#include "wayfind/sensors/sources.h"

namespace wayfind::sensors {

class Jy901Serial final : public ImuSource {
 public:
  /// Opens `path`. Throws std::runtime_error naming the path and the reason (missing device,
  /// no permission, a baud rate termios does not know).
  explicit Jy901Serial(const std::string& path, int baud = 9600);
  ~Jy901Serial() override;
  Jy901Serial(const Jy901Serial&) = delete;
  Jy901Serial& operator=(const Jy901Serial&) = delete;

  /// Blocks until a sample; nullopt at the end of the stream (end of file, hang-up).
  std::optional<ImuSample> Next() override;
  /// Waits at most `timeout_s`; nullopt on timeout or at the end (ended() tells which).
  std::optional<ImuSample> NextFor(double timeout_s) override;
  bool ended() const { return ended_; }
  bool is_tty() const { return is_tty_; }
  const Jy901Parser& parser() const { return parser_; }
  std::string description() const override;

 private:
  std::string path_;
  int baud_;
  int fd_ = -1;
  bool is_tty_ = false;
  bool ended_ = false;
  int64_t t0_ns_ = 0;
  Jy901Parser parser_;
  std::vector<ImuSample> decoded_;
  std::deque<ImuSample> pending_;
};

}  // namespace wayfind::sensors
