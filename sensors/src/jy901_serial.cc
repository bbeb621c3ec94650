#include "wayfind/sensors/jy901_serial.h"

#include "wayfind/sensors/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace wayfind::sensors {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Jy901Serial::Jy901Serial(const std::string& path, int baud) : path_(path), baud_(baud) {
  const SerialPort port = OpenSerialPort(path, baud, SerialMode::kRead, "attitude sensor");
  fd_ = port.fd;
  is_tty_ = port.is_tty;
  if (is_tty_) ::tcflush(fd_, TCIFLUSH);
  t0_ns_ = NowNs();
}

Jy901Serial::~Jy901Serial() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<ImuSample> Jy901Serial::Next() {
  while (true) {
    auto s = NextFor(1.0);
    if (s || ended_) return s;
  }
}

std::optional<ImuSample> Jy901Serial::NextFor(double timeout_s) {
  const int64_t deadline = NowNs() + static_cast<int64_t>(timeout_s * 1e9);
  uint8_t buf[512];
  while (pending_.empty() && !ended_) {
    const int64_t left_ms = (deadline - NowNs()) / 1000000;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, left_ms)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      ended_ = true;
      break;
    }
    if (r == 0) {
      if (left_ms <= 0) break;  // timeout
      continue;
    }
    const ssize_t n = ::read(fd_, buf, sizeof(buf));
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      // End of a file or FIFO; a tty whose other side hung up (EIO on a pty).
      if (!is_tty_ || n < 0 || (p.revents & POLLHUP)) ended_ = true;
      if (!ended_ && NowNs() >= deadline) break;
      continue;
    }
    decoded_.clear();
    parser_.Feed(std::span<const uint8_t>(buf, static_cast<size_t>(n)), NowNs() - t0_ns_, decoded_);
    for (const auto& s : decoded_) pending_.push_back(s);
    // A stream that is always readable but never a packet (/dev/zero, noise) still ends the
    // wait at its deadline.
    if (pending_.empty() && NowNs() >= deadline) break;
  }
  if (pending_.empty()) return std::nullopt;
  ImuSample s = pending_.front();
  pending_.pop_front();
  return s;
}

std::string Jy901Serial::description() const {
  return "JY-901 on " + path_ + (is_tty_ ? " at " + std::to_string(baud_) + " baud" : "");
}

}  // namespace wayfind::sensors
