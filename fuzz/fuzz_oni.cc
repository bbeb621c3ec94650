// An .oni recording from arbitrary bytes: the container walked, every frame decoded (depth
// codecs, colour JPEG and raw), and the bytes decoded as one 16z / 16zT frame.
#include <cstdint>
#include <vector>

#include "fuzz_util.h"
#include "wayfind/sensors/oni_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = wayfind::fuzz::Scratch() / "in.oni";
  wayfind::fuzz::WriteFile(path, std::string(reinterpret_cast<const char*>(data), size));
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    wayfind::sensors::ReadOniInfo(path.string());
    auto src = wayfind::sensors::OpenOniFile({path.string(), true, false});
    wayfind::sensors::RgbdFrame f;
    for (int i = 0; i < 50 && src->Next(f); ++i) {
    }
  });
  static std::vector<uint16_t> out(4096), scratch;
  for (bool table : {false, true}) {
    wayfind::fuzz::ExpectOnlyInputErrors([&] {
      wayfind::sensors::DecodeDepth16z(data, size, table, out.data(), out.size(), scratch);
    });
  }
  return 0;
}
