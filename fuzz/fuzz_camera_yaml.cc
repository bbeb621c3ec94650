// A camera.yaml from arbitrary bytes (sensors::ParseCameraYaml, what ReadCameraYaml reads).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "wayfind/sensors/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    double scale = 0;
    wayfind::sensors::ParseCameraYaml(text, "fuzz/camera.yaml", &scale);
  });
  return 0;
}
