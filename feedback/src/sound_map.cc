#include "wayfind/feedback/sound_map.h"

#include <cmath>

namespace wayfind::feedback {

std::optional<Beep> BeepFor(Side side, double d) {
  if (!std::isfinite(d) || d < 0) return std::nullopt;
  // Table II: upper bound of each band (m) and its frequency (Hz).
  struct Band {
    double upper_m;
    double hz;
  };
  static constexpr Band kBands[] = {{0.30, 1500}, {1.0, 700}, {1.5, 650}, {2.0, 600},
                                    {2.5, 550},   {3.0, 500}, {3.5, 450}};
  for (const Band& b : kBands) {
    if (d < b.upper_m) {
      const Ear ear = side == Side::kLeft    ? Ear::kLeft
                      : side == Side::kRight ? Ear::kRight
                                             : Ear::kBoth;
      return Beep{b.hz, ear};
    }
  }
  return std::nullopt;
}

}  // namespace wayfind::feedback
