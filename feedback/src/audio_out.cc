#include "wayfind/feedback/audio_out.h"

#include <alsa/asoundlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace wayfind::feedback {
namespace {

constexpr float kCeiling = 0.89f;  // -1 dBFS
constexpr int64_t kBlock = 512;    // frames per device write (23 ms)

// Mono 16-bit PCM from a WAV byte stream (espeak-ng --stdout writes a plain RIFF header).
std::vector<float> DecodeWav(const std::string& bytes) {
  std::vector<float> out;
  if (bytes.size() < 44 || bytes.compare(0, 4, "RIFF") != 0) return out;
  size_t pos = 12;
  while (pos + 8 <= bytes.size()) {
    const std::string id = bytes.substr(pos, 4);
    uint32_t len;
    std::memcpy(&len, bytes.data() + pos + 4, 4);
    pos += 8;
    if (id == "data") {
      const size_t end = std::min(bytes.size(), pos + (len == 0xffffffffu ? bytes.size() : len));
      for (size_t i = pos; i + 1 < end; i += 2) {
        int16_t s;
        std::memcpy(&s, bytes.data() + i, 2);
        out.push_back(s / 32768.0f);
      }
      break;
    }
    pos += len;
  }
  return out;
}

// ALSA reports to stderr on its own (e.g. "cannot find card '0'"); we say it once, ourselves.
extern "C" void QuietAlsa(const char*, int, const char*, int, const char*, ...) {}

}  // namespace

std::string WavHeader(uint32_t frames) {
  std::string h(44, '\0');
  auto put32 = [&](size_t at, uint32_t v) { std::memcpy(&h[at], &v, 4); };
  auto put16 = [&](size_t at, uint16_t v) { std::memcpy(&h[at], &v, 2); };
  std::memcpy(&h[0], "RIFF", 4);
  put32(4, 36 + frames * 4);
  std::memcpy(&h[8], "WAVEfmt ", 8);
  put32(16, 16);
  put16(20, 1);
  put16(22, 2);
  put32(24, kAudioRate);
  put32(28, kAudioRate * 4);
  put16(32, 4);
  put16(34, 16);
  std::memcpy(&h[36], "data", 4);
  put32(40, frames * 4);
  return h;
}

bool IsAudioFile(const std::string& s) {
  if (s.size() < 4) return false;
  std::string e = s.substr(s.size() - 4);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".wav";
}

std::vector<float> BeepSamples(double frequency_hz) {
  const size_t n = static_cast<size_t>(kBeepSeconds * kAudioRate);
  std::vector<float> s(n);
  for (size_t i = 0; i < n; ++i) {
    const double env = std::sin(M_PI * i / n);
    s[i] =
        static_cast<float>(kBeepLevel * env * std::sin(2 * M_PI * frequency_hz * i / kAudioRate));
  }
  return s;
}

bool EspeakFound() {
  static const bool found = std::system("command -v espeak-ng > /dev/null 2>&1") == 0;
  return found;
}

std::vector<float> SpeechSamples(const std::string& text) {
  if (!EspeakFound()) return {};
  std::string safe;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || std::strchr(" ,.'-", c)) safe += c;
  }
  const std::string cmd = "espeak-ng --stdout -s " +
                          std::to_string(static_cast<int>(kSpeechWordsPerMin)) + " \"" + safe +
                          "\" 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {};
  std::string bytes;
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) bytes.append(buf, got);
  if (pclose(p) != 0) return {};
  return DecodeWav(bytes);
}

// ---------------------------------------------------------------------------------------
// StreamMixer

void StreamMixer::AddBeep(int64_t at, const Beep& b) {
  voices_.push_back({std::max(at, pos_), BeepSamples(b.frequency_hz),
                     b.ear != Ear::kRight ? 1.0f : 0.0f, b.ear != Ear::kLeft ? 1.0f : 0.0f, false});
}

void StreamMixer::AddSpeech(int64_t at, std::vector<float> mono) {
  if (mono.empty()) return;
  int64_t start = std::max(at, pos_);
  for (const Voice& v : voices_) {
    if (v.speech) start = std::max(start, v.start + static_cast<int64_t>(v.pcm.size()));
  }
  voices_.push_back({start, std::move(mono), kSpeechLevel, kSpeechLevel, true});
}

void StreamMixer::CutSpeech(int64_t at) {
  for (Voice& v : voices_) {
    if (!v.speech) continue;
    const int64_t keep = std::max<int64_t>(0, at - v.start);
    if (keep < static_cast<int64_t>(v.pcm.size())) v.pcm.resize(keep);
  }
}

int64_t StreamMixer::remaining() const {
  int64_t end = pos_;
  for (const Voice& v : voices_) end = std::max(end, v.start + static_cast<int64_t>(v.pcm.size()));
  return end - pos_;
}

void StreamMixer::Render(int64_t n, int16_t* out) {
  const float release = 1.0f / (0.05f * kAudioRate);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t at = pos_ + i;
    float l = 0, r = 0;
    for (const Voice& v : voices_) {
      const int64_t k = at - v.start;
      if (k < 0 || k >= static_cast<int64_t>(v.pcm.size())) continue;
      l += v.gain_l * v.pcm[k];
      r += v.gain_r * v.pcm[k];
    }
    const float peak = std::max(std::abs(l), std::abs(r));
    if (peak * gain_ > kCeiling) {
      gain_ = kCeiling / peak;
    } else {
      gain_ = std::min(1.0f, gain_ + release);
      if (peak * gain_ > kCeiling) gain_ = kCeiling / peak;
    }
    out[2 * i] = static_cast<int16_t>(std::lround(l * gain_ * 32767.0f));
    out[2 * i + 1] = static_cast<int16_t>(std::lround(r * gain_ * 32767.0f));
  }
  pos_ += n;
  voices_.erase(std::remove_if(voices_.begin(), voices_.end(),
                               [&](const Voice& v) {
                                 return v.start + static_cast<int64_t>(v.pcm.size()) <= pos_;
                               }),
                voices_.end());
}

// ---------------------------------------------------------------------------------------
// AudioOut

AudioOut::AudioOut(const std::string& target) : target_(target) {
  if (target.empty() || target == "none") return;
  espeak_ = EspeakFound();
  if (IsAudioFile(target)) {
    kind_ = Kind::kFile;
    tmp_path_ = target + ".part";
    file_ = std::fopen(tmp_path_.c_str(), "wb");
    if (!file_)
      throw std::runtime_error("audio file " + target + ": cannot write (" + std::strerror(errno) +
                               ")");
    const std::string h = WavHeader(0);
    std::fwrite(h.data(), 1, h.size(), file_);
    worker_ = std::thread([this] { Worker(); });
    return;
  }
  kind_ = Kind::kDevice;
  snd_lib_error_set_handler(&QuietAlsa);
  snd_pcm_t* h = nullptr;
  int err = snd_pcm_open(&h, target.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
  if (err >= 0) {
    err = snd_pcm_set_params(h, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 2, kAudioRate,
                             1, 100000);
    if (err < 0) snd_pcm_close(h);
  }
  if (err < 0) {
    error_ = "no sound: ALSA device '" + target + "': " + snd_strerror(err);
    snd_config_update_free_global();  // ALSA's parsed configuration, kept for later opens
    return;
  }
  pcm_ = h;
  worker_ = std::thread([this] { Worker(); });
  player_ = std::thread([this] { Player(); });
}

AudioOut::~AudioOut() {
  try {
    Close();
  } catch (...) {
  }
}

bool AudioOut::ok() const {
  std::lock_guard<std::mutex> lock(mu_);
  return error_.empty();
}

std::string AudioOut::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!error_.empty()) return error_;
  const std::string voice = espeak_ ? "speech and beeps" : "beeps only (espeak-ng not found)";
  switch (kind_) {
    case Kind::kNone:
      return "no sound (--audio none)";
    case Kind::kFile:
      return "sound to " + target_ + ", 22050 Hz stereo, " + voice;
    case Kind::kDevice:
      return "sound on ALSA device '" + target_ + "', 22050 Hz stereo, " + voice;
  }
  return "";
}

int64_t AudioOut::frames_written() const {
  std::lock_guard<std::mutex> lock(mu_);
  return written_;
}

void AudioOut::Fail(const std::string& why) {
  if (error_.empty()) error_ = why;
}

void AudioOut::Deliver(double t, const GuideOutput& out) {
  if (kind_ == Kind::kNone) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (closing_ || !error_.empty()) return;
  if (t0_ < 0) t0_ = t;
  if (kind_ == Kind::kDevice) {
    // Beeps and cuts sound now; a sentence once it is synthesised (unless cut before).
    if (out.cut_speech) {
      ++gen_;
      mixer_.CutSpeech(mixer_.position());
      queue_.erase(std::remove_if(queue_.begin(), queue_.end(),
                                  [](const Item& i) { return i.what == Item::kSpeech; }),
                   queue_.end());
    }
    for (const Beep& b : out.beeps) mixer_.AddBeep(mixer_.position(), b);
  } else {
    if (out.cut_speech) queue_.push_back({t, Item::kCut, {}, {}, gen_});
    for (const Beep& b : out.beeps) queue_.push_back({t, Item::kBeep, {}, b, gen_});
  }
  if (espeak_) {
    for (const Message& m : out.speech) queue_.push_back({t, Item::kSpeech, m.text, {}, gen_});
  }
  cv_.notify_all();
}

void AudioOut::WriteFileUpTo(int64_t frame) {
  std::vector<int16_t> buf;
  while (mixer_.position() < frame) {
    const int64_t n = std::min<int64_t>(4096, frame - mixer_.position());
    buf.resize(2 * n);
    mixer_.Render(n, buf.data());
    if (std::fwrite(buf.data(), sizeof(int16_t), buf.size(), file_) != buf.size()) {
      Fail("audio file " + target_ + ": write failed (" + std::strerror(errno) + ")");
      return;
    }
    written_ += n;
  }
}

void AudioOut::Worker() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return !queue_.empty() || closing_; });
    if (queue_.empty()) break;
    Item item = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    if (kind_ == Kind::kFile) {
      const int64_t at = std::llround((item.t - t0_) * kAudioRate);
      if (error_.empty()) WriteFileUpTo(at);
      if (item.what == Item::kBeep) mixer_.AddBeep(at, item.beep);
      if (item.what == Item::kCut) mixer_.CutSpeech(at);
      if (item.what == Item::kSpeech) {
        lock.unlock();
        std::vector<float> pcm = SpeechSamples(item.text);
        lock.lock();
        mixer_.AddSpeech(at, std::move(pcm));
      }
    } else if (item.what == Item::kSpeech) {
      lock.unlock();
      std::vector<float> pcm = SpeechSamples(item.text);
      lock.lock();
      if (item.gen == gen_) mixer_.AddSpeech(mixer_.position(), std::move(pcm));
    }
    busy_ = false;
    cv_.notify_all();
  }
}

void AudioOut::Player() {
  auto* h = static_cast<snd_pcm_t*>(pcm_);
  std::vector<int16_t> buf(2 * kBlock);
  while (true) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (!error_.empty()) break;
      if (closing_ && queue_.empty() && !busy_ && mixer_.remaining() == 0) break;
      mixer_.Render(kBlock, buf.data());
    }
    const int16_t* p = buf.data();
    snd_pcm_uframes_t left = kBlock;
    while (left > 0) {
      snd_pcm_sframes_t n = snd_pcm_writei(h, p, left);
      if (n < 0) n = snd_pcm_recover(h, static_cast<int>(n), 1);  // an underrun, a suspend
      if (n < 0) {
        std::lock_guard<std::mutex> lock(mu_);
        Fail("sound stopped: ALSA device '" + target_ + "': " + snd_strerror(static_cast<int>(n)));
        return;
      }
      p += 2 * n;
      left -= static_cast<snd_pcm_uframes_t>(n);
    }
    std::lock_guard<std::mutex> lock(mu_);
    written_ += kBlock;
  }
}

void AudioOut::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_) return;
    closed_ = true;
    closing_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (player_.joinable()) player_.join();
  if (pcm_) {
    auto* h = static_cast<snd_pcm_t*>(pcm_);
    if (ok()) snd_pcm_drain(h);
    snd_pcm_close(h);
    pcm_ = nullptr;
    snd_config_update_free_global();
  }
  if (file_) {
    std::string err;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (error_.empty()) WriteFileUpTo(mixer_.position() + mixer_.remaining());
      err = error_;
      const std::string h = WavHeader(static_cast<uint32_t>(written_));
      if (err.empty() && (std::fseek(file_, 0, SEEK_SET) != 0 ||
                          std::fwrite(h.data(), 1, h.size(), file_) != h.size()))
        err = "audio file " + target_ + ": header write failed";
    }
    if (std::fclose(file_) != 0 && err.empty()) err = "audio file " + target_ + ": close failed";
    file_ = nullptr;
    std::error_code ec;
    if (err.empty()) std::filesystem::rename(tmp_path_, target_, ec);
    if (!err.empty() || ec) {
      std::filesystem::remove(tmp_path_, ec);
      throw std::runtime_error(err.empty() ? "audio file " + target_ + ": cannot rename" : err);
    }
  }
}

}  // namespace wayfind::feedback
