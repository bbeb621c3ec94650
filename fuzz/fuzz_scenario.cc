// A scenario file from arbitrary bytes (sim::LoadScenarioFromString); scenes by bundled name.
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "wayfind/sim/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    wayfind::sim::LoadScenarioFromString(text, "fuzz.yaml", wayfind::fuzz::Scratch().string());
  });
  return 0;
}
