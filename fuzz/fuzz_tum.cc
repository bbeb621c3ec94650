// A TUM-layout folder from arbitrary bytes: the input, split at lines "====", becomes
// associations.txt (or depth.txt and rgb.txt when it has three parts or more),
// imu0/data.csv, imu0/attitude.csv and camera.yaml; then every frame is read.
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "wayfind/sensors/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  size_t at = 0;
  while (parts.size() < 5) {
    const size_t sep = text.find("\n====\n", at);
    parts.push_back(text.substr(at, sep == std::string::npos ? std::string::npos : sep - at));
    if (sep == std::string::npos) break;
    at = sep + 6;
  }
  const fs::path d = wayfind::fuzz::Scratch() / "seq";
  static const bool made = fs::create_directories(d / "imu0");
  (void)made;
  for (const char* f :
       {"associations.txt", "depth.txt", "rgb.txt", "imu0/data.csv", "imu0/attitude.csv"}) {
    ::unlink((d / f).c_str());
  }
  const bool listed = parts.size() >= 3;
  wayfind::fuzz::WriteFile(d / (listed ? "depth.txt" : "associations.txt"), parts[0]);
  if (listed) wayfind::fuzz::WriteFile(d / "rgb.txt", parts[1]);
  const size_t k = listed ? 2 : 1;
  if (parts.size() > k) wayfind::fuzz::WriteFile(d / "imu0" / "data.csv", parts[k]);
  if (parts.size() > k + 1) wayfind::fuzz::WriteFile(d / "imu0" / "attitude.csv", parts[k + 1]);
  wayfind::fuzz::WriteFile(d / "camera.yaml", parts.size() > k + 2
                                                  ? parts[k + 2]
                                                  : "width: 8\nheight: 6\nfx: 5\nfy: 5\ncx: 3.5\n"
                                                    "cy: 2.5\n");
  wayfind::fuzz::ExpectOnlyInputErrors([&] {
    wayfind::sensors::TumSequence seq(d.string());
    wayfind::sensors::RgbdFrame f;
    for (int i = 0; i < 4; ++i) {
      wayfind::fuzz::ExpectOnlyInputErrors([&] { seq.Next(f); });
    }
  });
  return 0;
}
