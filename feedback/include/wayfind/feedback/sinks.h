// Where feedback goes: readable console lines, JSON lines (one time-stamped event a line),
// an audio track rendered to WAV (beeps synthesised; speech through the espeak-ng program,
// found at run time), and the belt's serial line protocol (docs/belt.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wayfind/feedback/guide.h"

namespace wayfind::feedback {

std::string ConsoleLine(const Message& m);
std::string JsonLine(const Message& m);

/// "BELT <i0> .. <i6> <p0> .. <p6>\n": intensities 0-255, pulse rates in tenths of Hz,
/// motor 0 far left to 6 far right.
std::string BeltLine(const BeltPattern& p);

/// A stereo 16-bit audio track at 22050 Hz (espeak-ng's rate), mixed as events come.
class AudioTrack {
 public:
  static constexpr int kRate = 22050;
  /// A 120 ms beep at time t (s) in the ears of `beep`.
  void AddBeep(double t, const Beep& beep);
  /// Speech at time t through espeak-ng; returns false (and adds nothing) when the program
  /// is not installed or fails. `espeak_found()` tells which.
  bool AddSpeech(double t, const std::string& text);
  static bool espeak_found();
  /// Writes a WAV file (via a temporary name). Throws std::runtime_error on failure.
  void Write(const std::string& path) const;
  double duration_s() const { return static_cast<double>(left_.size()) / kRate; }

 private:
  void Ensure(size_t n);
  std::vector<float> left_, right_;
};

}  // namespace wayfind::feedback
