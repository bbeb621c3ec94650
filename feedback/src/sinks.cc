#include "wayfind/feedback/sinks.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/serial_port.h"

namespace wayfind::feedback {
namespace {

const char* PriorityName(Priority p) {
  switch (p) {
    case Priority::kInfo:
      return "info";
    case Priority::kWarning:
      return "warning";
    case Priority::kDanger:
      return "danger";
  }
  return "info";
}

std::string JsonEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    o += c;
  }
  return o;
}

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

}  // namespace

std::string ConsoleLine(const Message& m) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(2);
  o << "[" << m.t << " s] "
    << (m.priority == Priority::kDanger    ? "DANGER "
        : m.priority == Priority::kWarning ? "warning "
                                           : "")
    << m.text;
  return o.str();
}

std::string JsonLine(const Message& m) {
  std::ostringstream o;
  o.precision(3);
  o << std::fixed << "{\"t\": " << m.t << ", \"priority\": \"" << PriorityName(m.priority)
    << "\", \"kind\": \"" << MessageKindName(m.kind) << "\", \"text\": \"" << JsonEscape(m.text)
    << "\"}";
  return o.str();
}

std::string BeltLine(const BeltPattern& p) {
  std::ostringstream o;
  o << "BELT";
  for (double i : p.intensity)
    o << " " << static_cast<int>(std::lround(std::clamp(i, 0.0, 1.0) * 255));
  for (double h : p.pulse_hz) o << " " << static_cast<int>(std::lround(h * 10));
  o << "\n";
  return o.str();
}

BeltLink::BeltLink(const std::string& path, int baud, double keepalive_s)
    : path_(path), keepalive_s_(keepalive_s) {
  struct sigaction old {};
  if (::sigaction(SIGPIPE, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) {
    ::signal(SIGPIPE, SIG_IGN);
  }
  fd_ = sensors::OpenSerialPort(path, baud, sensors::SerialMode::kWrite, "belt").fd;
}

void BeltLink::Off(double t) {
  last_t_ = t;
  last_line_ = BeltLine(BeltPattern{});
  Write(last_line_);
}

BeltLink::~BeltLink() {
  if (fd_ >= 0) ::close(fd_);
}

bool BeltLink::Send(double t, const BeltPattern& p) {
  if (!ok()) return false;
  std::string line = BeltLine(p);
  if (line == last_line_ && t - last_t_ < keepalive_s_) return true;
  last_t_ = t;
  last_line_ = std::move(line);
  Write(last_line_);
  return ok();
}

void BeltLink::Deliver(double t, GuideOutput& out) {
  if (Send(t, out.belt) || failure_said_) return;
  failure_said_ = true;
  out.speech.push_back(
      {t, Priority::kWarning, MessageKind::kSensor, "Belt disconnected.", Action::kNone, {}});
}

void BeltLink::Write(const std::string& line) {
  if (!ok()) return;
  const ssize_t n = ::write(fd_, line.data(), line.size());
  if (n == static_cast<ssize_t>(line.size())) {
    ++lines_;
  } else if (n >= 0 || errno == EAGAIN || errno == EINTR) {
    ++dropped_;  // a partial line runs into the next one, which the belt rejects as malformed
  } else {
    error_ = "belt " + path_ + ": " + std::strerror(errno);
  }
}

void AudioTrack::Ensure(size_t n) {
  if (left_.size() < n) {
    left_.resize(n, 0.0f);
    right_.resize(n, 0.0f);
  }
}

void AudioTrack::AddBeep(double t, const Beep& b) {
  const size_t start = static_cast<size_t>(std::max(0.0, t) * kRate);
  const size_t n = static_cast<size_t>(0.12 * kRate);
  Ensure(start + n);
  for (size_t i = 0; i < n; ++i) {
    const double env = std::sin(M_PI * i / n);  // no clicks
    const float s = static_cast<float>(0.3 * env * std::sin(2 * M_PI * b.frequency_hz * i / kRate));
    if (b.ear != Ear::kRight) left_[start + i] += s;
    if (b.ear != Ear::kLeft) right_[start + i] += s;
  }
}

bool AudioTrack::espeak_found() {
  static const bool found = std::system("command -v espeak-ng > /dev/null 2>&1") == 0;
  return found;
}

bool AudioTrack::AddSpeech(double t, const std::string& text) {
  if (!espeak_found()) return false;
  std::string safe;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || std::strchr(" ,.'-", c)) safe += c;
  }
  const std::string cmd = "espeak-ng --stdout -s " +
                          std::to_string(static_cast<int>(kSpeechWordsPerMin)) + " \"" + safe +
                          "\" 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return false;
  std::string bytes;
  char buf[4096];
  size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0) bytes.append(buf, got);
  if (pclose(p) != 0) return false;
  const std::vector<float> pcm = DecodeWav(bytes);
  if (pcm.empty()) return false;
  speech_.push_back({static_cast<size_t>(std::max(0.0, t) * kRate), pcm});
  return true;
}

void AudioTrack::CutSpeech(double t) {
  const size_t at = static_cast<size_t>(std::max(0.0, t) * kRate);
  for (auto& s : speech_) {
    if (s.start < at && s.start + s.pcm.size() > at) s.pcm.resize(at - s.start);
  }
}

double AudioTrack::duration_s() const {
  size_t n = left_.size();
  for (const auto& s : speech_) n = std::max(n, s.start + s.pcm.size());
  return static_cast<double>(n) / kRate;
}

void AudioTrack::Write(const std::string& path) const {
  std::vector<float> left = left_, right = right_;
  for (const auto& s : speech_) {
    if (left.size() < s.start + s.pcm.size()) {
      left.resize(s.start + s.pcm.size(), 0.0f);
      right.resize(s.start + s.pcm.size(), 0.0f);
    }
    for (size_t i = 0; i < s.pcm.size(); ++i) {
      left[s.start + i] += 0.8f * s.pcm[i];
      right[s.start + i] += 0.8f * s.pcm[i];
    }
  }
  const uint32_t n = static_cast<uint32_t>(left.size());
  std::string data(44 + static_cast<size_t>(n) * 4, '\0');
  auto put32 = [&](size_t at, uint32_t v) { std::memcpy(&data[at], &v, 4); };
  auto put16 = [&](size_t at, uint16_t v) { std::memcpy(&data[at], &v, 2); };
  std::memcpy(&data[0], "RIFF", 4);
  put32(4, 36 + n * 4);
  std::memcpy(&data[8], "WAVEfmt ", 8);
  put32(16, 16);
  put16(20, 1);
  put16(22, 2);
  put32(24, kRate);
  put32(28, kRate * 4);
  put16(32, 4);
  put16(34, 16);
  std::memcpy(&data[36], "data", 4);
  put32(40, n * 4);
  for (uint32_t i = 0; i < n; ++i) {
    const auto l = static_cast<int16_t>(std::clamp(left[i], -1.0f, 1.0f) * 32767);
    const auto r = static_cast<int16_t>(std::clamp(right[i], -1.0f, 1.0f) * 32767);
    put16(44 + 4 * i, static_cast<uint16_t>(l));
    put16(46 + 4 * i, static_cast<uint16_t>(r));
  }
  sensors::WriteFileAtomic(path, data);
}

}  // namespace wayfind::feedback
