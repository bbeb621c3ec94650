// JY-901 serial bytes, fed in the chunk sizes the first byte picks (sensors::Jy901Parser).
#include <cstdint>
#include <span>
#include <vector>

#include "wayfind/sensors/jy901.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t chunk = 1 + data[0] % 64;
  wayfind::sensors::Jy901Parser parser;
  std::vector<wayfind::sensors::ImuSample> out;
  for (size_t i = 1; i < size; i += chunk) {
    const size_t n = std::min(chunk, size - i);
    parser.Feed(std::span<const uint8_t>(data + i, n), static_cast<int64_t>(i), out);
  }
  for (const auto& s : out) {
    // Whatever the bytes, what comes out is a finite number.
    if (!s.accel_mps2.allFinite() || !s.gyro_radps.allFinite()) __builtin_trap();
  }
  return 0;
}
