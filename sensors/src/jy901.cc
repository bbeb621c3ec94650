#include "wayfind/sensors/jy901.h"

#include <cmath>

namespace wayfind::sensors {
namespace {
constexpr uint8_t kHeader = 0x55;
constexpr size_t kPacket = 11;
constexpr double kGravity = 9.80665;
constexpr double kDegToRad = M_PI / 180.0;

int16_t Word(const uint8_t* p, int i) {
  return static_cast<int16_t>(static_cast<uint16_t>(p[2 + 2 * i]) |
                              (static_cast<uint16_t>(p[3 + 2 * i]) << 8));
}
}  // namespace

std::vector<uint8_t> EncodeJy901Packet(uint8_t type, const int16_t words[4]) {
  std::vector<uint8_t> p(kPacket);
  p[0] = kHeader;
  p[1] = type;
  for (int i = 0; i < 4; ++i) {
    const auto w = static_cast<uint16_t>(words[i]);
    p[2 + 2 * i] = static_cast<uint8_t>(w & 0xff);
    p[3 + 2 * i] = static_cast<uint8_t>(w >> 8);
  }
  unsigned sum = 0;
  for (size_t i = 0; i < 10; ++i) sum += p[i];
  p[10] = static_cast<uint8_t>(sum & 0xff);
  return p;
}

void Jy901Parser::Feed(std::span<const uint8_t> bytes, TimestampNs stamp_ns,
                       std::vector<ImuSample>& out) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  size_t i = 0;
  while (buffer_.size() - i >= kPacket) {
    const uint8_t* p = buffer_.data() + i;
    if (p[0] != kHeader || p[1] < 0x50 || p[1] > 0x5f) {
      ++i;
      ++bytes_skipped_;
      continue;
    }
    unsigned sum = 0;
    for (size_t k = 0; k < 10; ++k) sum += p[k];
    if ((sum & 0xff) != p[10]) {
      ++checksum_errors_;
      ++i;  // resynchronise on the next header byte
      ++bytes_skipped_;
      continue;
    }
    HandlePacket(p, stamp_ns, out);
    ++packets_ok_;
    i += kPacket;
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(i));
}

void Jy901Parser::HandlePacket(const uint8_t* p, TimestampNs stamp_ns,
                               std::vector<ImuSample>& out) {
  Eigen::Vector3d v(Word(p, 0), Word(p, 1), Word(p, 2));
  v /= 32768.0;
  switch (p[1]) {
    case 0x51:
      accel_ = v * 16.0 * kGravity;
      break;
    case 0x52:
      gyro_ = v * 2000.0 * kDegToRad;
      break;
    case 0x53: {
      ImuSample s;
      s.stamp_ns = stamp_ns;
      s.accel_mps2 = accel_;
      s.gyro_radps = gyro_;
      s.rpy_rad = v * M_PI;  // v in [-1, 1) -> [-180, 180) deg
      out.push_back(s);
      break;
    }
    default:
      break;  // other WitMotion packets (time, magnetometer, ...) are valid but unused
  }
}

}  // namespace wayfind::sensors
