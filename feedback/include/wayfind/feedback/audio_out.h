// Sound for a live session: the guide's speech (one voice, cut short by a danger) and its
// stereo beeps (NAVI Table II), mixed as they come and played on an ALSA device or streamed
// to a WAV file. ALSA, not PortAudio: it is what every Debian machine has under any sound
// server (PulseAudio and PipeWire provide an ALSA "default"), it names devices the way users
// know them ("default", "hw:1,0", "plughw:CARD=Headset"), and a blocking write from one thread
// paces the stream without a callback layer. Speech comes from the espeak-ng program.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "wayfind/feedback/guide.h"
#include "wayfind/feedback/sound_map.h"

namespace wayfind::feedback {

inline constexpr int kAudioRate = 22050;  // espeak-ng's rate; stereo 16-bit everywhere
inline constexpr float kBeepLevel = 0.3f;
inline constexpr float kSpeechLevel = 0.8f;
inline constexpr double kBeepSeconds = 0.12;

/// One beep's samples (mono, level kBeepLevel, a sine under a half-sine envelope: no clicks).
std::vector<float> BeepSamples(double frequency_hz);
/// `text` spoken by the espeak-ng program at kSpeechWordsPerMin, mono at kAudioRate, level
/// 1; empty when espeak-ng is not installed or fails. Only letters, digits and ",.'-" reach
/// the shell.
std::vector<float> SpeechSamples(const std::string& text);
bool EspeakFound();
/// A 44-byte RIFF header for `frames` stereo 16-bit frames at kAudioRate.
std::string WavHeader(uint32_t frames);

/// True for a target AudioOut writes as a WAV file (a name ending in .wav, any case).
bool IsAudioFile(const std::string& target);

/// Mixes sounds that start at given sample positions into interleaved stereo 16-bit PCM,
/// as a stream: it holds only the sounds still playing. A peak limiter (instant attack,
/// 50 ms release, ceiling 0.89) keeps any sum of voices from clipping.
class StreamMixer {
 public:
  void AddBeep(int64_t at, const Beep& b);
  /// One voice: a sentence starts at `at` or when the sentence before it ends, if later.
  void AddSpeech(int64_t at, std::vector<float> mono);
  /// Speech still sounding at `at` ends there.
  void CutSpeech(int64_t at);
  /// Renders the next n frames (2n samples, left first) and advances the position.
  void Render(int64_t n, int16_t* out);
  int64_t position() const { return pos_; }
  /// Frames until every sound added so far has ended (0 when silent).
  int64_t remaining() const;

 private:
  struct Voice {
    int64_t start;
    std::vector<float> pcm;
    float gain_l, gain_r;
    bool speech;
  };
  std::vector<Voice> voices_;
  int64_t pos_ = 0;
  float gain_ = 1.0f;  // the limiter's
};

/// Where a session's sound goes: `none`, an ALSA device name (`default`, `hw:1,0`, `null`,
/// any PCM alsa.conf defines) or a FILE.wav. A file gets every sound at the time stamped on
/// it (so a replay's WAV is the same in every run); a device plays it as soon as it is ready
/// (a speech sentence once espeak-ng has spoken it, about 0.1 s). A device that cannot be
/// opened or fails later is no error: ok() turns false, status() says why, and the session
/// goes on without sound.
class AudioOut {
 public:
  explicit AudioOut(const std::string& target);
  ~AudioOut();  // Close()
  AudioOut(const AudioOut&) = delete;
  AudioOut& operator=(const AudioOut&) = delete;

  /// The guide's output at session time t (seconds, non-decreasing): a cut, the sentence
  /// that starts now, the beeps. Never blocks on synthesis or on the device.
  void Deliver(double t, const GuideOutput& out);
  /// Lets what is still sounding end, then closes the device or the file (renamed from its
  /// temporary name into place). Throws std::runtime_error when the file cannot be written.
  void Close();

  bool enabled() const { return kind_ != Kind::kNone; }
  bool ok() const;
  /// What plays where ("ALSA device default, 22050 Hz stereo"), or why nothing does.
  std::string status() const;
  bool espeak() const { return espeak_; }
  int64_t frames_written() const;

 private:
  enum class Kind { kNone, kFile, kDevice };
  struct Item {
    double t;
    enum { kSpeech, kCut, kBeep } what;
    std::string text;
    Beep beep;
    int64_t gen;  // device mode: a cut since it was queued makes it stale
  };
  void Worker();
  void Player();
  void Fail(const std::string& why);
  void WriteFileUpTo(int64_t frame);  // file mode, worker thread

  Kind kind_ = Kind::kNone;
  std::string target_, tmp_path_;
  bool espeak_ = false;
  double t0_ = -1;  // session time of sample 0 (file mode)

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  bool closing_ = false, closed_ = false;
  bool busy_ = false;  // the worker holds an item
  int64_t gen_ = 0;    // cuts so far
  std::string error_;
  StreamMixer mixer_;  // under mu_
  int64_t written_ = 0;
  std::FILE* file_ = nullptr;
  void* pcm_ = nullptr;  // snd_pcm_t*
  std::thread worker_, player_;
};

}  // namespace wayfind::feedback
