// A scene file from arbitrary bytes (scenes::LoadSceneFromString).
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "wayfind/scenes/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    wayfind::scenes::LoadSceneFromString(text, "fuzz.yaml", wayfind::fuzz::Scratch().string());
  });
  return 0;
}
