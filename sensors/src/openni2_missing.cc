// Built without OpenNI2: every entry point says so.
#include <stdexcept>

#include "wayfind/sensors/openni2.h"

namespace wayfind::sensors {
namespace {
[[noreturn]] void Missing() {
  throw std::runtime_error(
      "this wayfind was built without OpenNI2: install libopenni2-dev (ci/setup does) and "
      "rebuild with -DWAYFIND_WITH_OPENNI2=ON");
}
}  // namespace

bool OpenNi2Built() { return false; }
std::vector<std::string> ListOpenNi2Devices() { return {}; }
std::unique_ptr<RgbdSource> OpenOpenNi2(const OpenNi2Options&) { Missing(); }
int OniFrameCount(const std::string&) { Missing(); }

}  // namespace wayfind::sensors
