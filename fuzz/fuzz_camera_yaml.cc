// A camera.yaml from arbitrary bytes (sensors::ReadCameraYaml).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "wayfind/sensors/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = wayfind::fuzz::Scratch() / "camera.yaml";
  wayfind::fuzz::WriteFile(path, std::string(reinterpret_cast<const char*>(data), size));
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    double scale = 0;
    wayfind::sensors::ReadCameraYaml(path.string(), &scale);
  });
  return 0;
}
