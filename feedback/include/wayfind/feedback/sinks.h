// Where feedback goes: readable console lines, JSON lines (one time-stamped event a line),
// an audio track rendered to WAV (beeps synthesised; speech through the espeak-ng program,
// found at run time), and the belt's serial line protocol (docs/belt.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sound_map.h"

namespace wayfind::feedback {

std::string ConsoleLine(const Message& m);
std::string JsonLine(const Message& m);

/// "BELT <i0> .. <i6> <p0> .. <p6>\n": intensities 0-255, pulse rates in tenths of Hz,
/// motor 0 far left to 6 far right.
std::string BeltLine(const BeltPattern& p);

/// Sends belt patterns to a belt on a serial line (docs/belt.md): a tty (set raw, 8N1), a
/// FIFO or a file. A line goes out when the pattern changes and otherwise every `keepalive_s`
/// (less than the belt's 500 ms silence limit). A write never blocks: a full line buffer drops
/// the line (counted). A failed write (unplugged, hung up) does not throw: ok() turns false and
/// error() says why, so the caller can tell the user the belt is gone.
class BeltLink {
 public:
  /// Throws std::runtime_error naming the path and the reason when it cannot be opened.
  /// Ignores SIGPIPE (if nobody handles it) so a reader that goes away is a write error.
  explicit BeltLink(const std::string& path, int baud = 115200, double keepalive_s = 0.2);
  ~BeltLink();
  BeltLink(const BeltLink&) = delete;
  BeltLink& operator=(const BeltLink&) = delete;

  /// The pattern at time t (seconds). Returns false once the link has failed.
  bool Send(double t, const BeltPattern& p);
  /// All motors off now (at the end of a session).
  void Off(double t);
  /// Sends `out.belt`; when the link has just failed, adds the warning "Belt disconnected."
  /// to `out.speech` (once), so the user hears that the belt is gone.
  void Deliver(double t, GuideOutput& out);
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  int64_t lines() const { return lines_; }
  int64_t dropped() const { return dropped_; }

 private:
  void Write(const std::string& line);
  std::string path_;
  int fd_ = -1;
  double keepalive_s_;
  double last_t_ = -1e9;
  std::string last_line_;
  std::string error_;
  int64_t lines_ = 0, dropped_ = 0;
  bool failure_said_ = false;
};

/// A stereo 16-bit audio track at 22050 Hz (espeak-ng's rate), for a whole simulated run:
/// the sounds are kept and mixed at Write through StreamMixer (audio_out.h), so the file
/// never clips.
class AudioTrack {
 public:
  static constexpr int kRate = 22050;
  /// A 120 ms beep at time t (s) in the ears of `beep`.
  void AddBeep(double t, const Beep& beep);
  /// Speech at time t through espeak-ng; returns false (and adds nothing) when the program
  /// is not installed or fails. `espeak_found()` tells which.
  bool AddSpeech(double t, const std::string& text);
  /// Cuts short, at time t, any sentence still being said then (a danger pre-empts it).
  void CutSpeech(double t);
  static bool espeak_found();
  /// Writes a WAV file (via a temporary name). Throws std::runtime_error on failure.
  void Write(const std::string& path) const;
  double duration_s() const;

 private:
  std::vector<std::pair<int64_t, Beep>> beeps_;  // (start sample, beep)
  struct Sentence {
    int64_t start;
    std::vector<float> pcm;
  };
  std::vector<Sentence> speech_;
};

}  // namespace wayfind::feedback
