// The NAVI paper's sound map (Aladren et al., Table II): a stereo beep whose frequency follows
// the obstacle's distance band and whose ear follows its side.
#pragma once

#include <optional>

namespace wayfind::feedback {

enum class Side { kLeft, kFront, kRight };
enum class Ear { kLeft, kRight, kBoth };

struct Beep {
  double frequency_hz = 0.0;
  Ear ear = Ear::kBoth;
};

/// Beep for an obstacle at `distance_m` on `side`; nullopt beyond 3.5 m (no beep) or for a
/// distance that is not a finite non-negative number.
std::optional<Beep> BeepFor(Side side, double distance_m);

}  // namespace wayfind::feedback
