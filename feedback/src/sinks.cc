#include "wayfind/feedback/sinks.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "wayfind/feedback/audio_out.h"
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

void AudioTrack::AddBeep(double t, const Beep& b) {
  beeps_.push_back({static_cast<int64_t>(std::max(0.0, t) * kRate), b});
}

bool AudioTrack::espeak_found() { return EspeakFound(); }

bool AudioTrack::AddSpeech(double t, const std::string& text) {
  std::vector<float> pcm = SpeechSamples(text);
  if (pcm.empty()) return false;
  speech_.push_back({static_cast<int64_t>(std::max(0.0, t) * kRate), std::move(pcm)});
  return true;
}

void AudioTrack::CutSpeech(double t) {
  const auto at = static_cast<int64_t>(std::max(0.0, t) * kRate);
  for (auto& s : speech_) {
    if (s.start < at && s.start + static_cast<int64_t>(s.pcm.size()) > at)
      s.pcm.resize(at - s.start);
  }
}

double AudioTrack::duration_s() const {
  int64_t n = 0;
  for (const auto& b : beeps_)
    n = std::max(n, b.first + static_cast<int64_t>(kBeepSeconds * kRate));
  for (const auto& s : speech_) n = std::max(n, s.start + static_cast<int64_t>(s.pcm.size()));
  return static_cast<double>(n) / kRate;
}

void AudioTrack::Write(const std::string& path) const {
  // Through the live output's mixer and limiter, sound by sound in time order, so the track
  // never clips and the mixer holds only what is sounding.
  const auto n = static_cast<int64_t>(std::ceil(duration_s() * kRate));
  std::string data = WavHeader(static_cast<uint32_t>(n));
  data.resize(44 + static_cast<size_t>(n) * 4);
  auto* out = reinterpret_cast<int16_t*>(&data[44]);
  std::vector<std::pair<int64_t, int>> order;  // (start, index: beeps >= 0, speech < 0)
  for (size_t i = 0; i < beeps_.size(); ++i) order.push_back({beeps_[i].first, int(i)});
  for (size_t i = 0; i < speech_.size(); ++i) order.push_back({speech_[i].start, -1 - int(i)});
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  StreamMixer mix;
  for (const auto& [start, i] : order) {
    mix.Render(start - mix.position(), out + 2 * mix.position());
    if (i >= 0) {
      mix.AddBeep(start, beeps_[i].second);
    } else {
      mix.AddSpeech(start, speech_[-1 - i].pcm);
    }
  }
  mix.Render(n - mix.position(), out + 2 * mix.position());
  sensors::WriteFileAtomic(path, data);
}

}  // namespace wayfind::feedback
