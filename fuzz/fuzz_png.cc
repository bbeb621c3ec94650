// A depth PNG from arbitrary bytes (the reader of every depth and label frame).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "wayfind/sensors/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  wayfind::fuzz::ExpectOnlyInputErrors(
      [&] { wayfind::sensors::DepthPngFromMemory(bytes, "fuzz.png"); });
  return 0;
}
