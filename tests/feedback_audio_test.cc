// Sound: the stream mixer, the WAV and ALSA outputs of a live session, run's audio track.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "wayfind/feedback/audio_out.h"
#include "wayfind/feedback/sinks.h"

namespace wayfind::feedback {
namespace {

namespace fs = std::filesystem;

constexpr int kCeil = static_cast<int>(0.89 * 32767) + 1;

struct Wav {
  int channels = 0, rate = 0, bits = 0;
  std::vector<int16_t> pcm;  // interleaved
  int64_t frames() const { return channels ? static_cast<int64_t>(pcm.size()) / channels : 0; }
};

Wav ReadWav(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Wav w;
  if (b.size() < 44 || b.compare(0, 4, "RIFF") != 0 || b.compare(8, 4, "WAVE") != 0) return w;
  size_t pos = 12;
  while (pos + 8 <= b.size()) {
    uint32_t len;
    std::memcpy(&len, &b[pos + 4], 4);
    const std::string id = b.substr(pos, 4);
    pos += 8;
    if (id == "fmt ") {
      uint16_t ch, bits;
      uint32_t rate;
      std::memcpy(&ch, &b[pos + 2], 2);
      std::memcpy(&rate, &b[pos + 4], 4);
      std::memcpy(&bits, &b[pos + 14], 2);
      w.channels = ch;
      w.rate = static_cast<int>(rate);
      w.bits = bits;
    } else if (id == "data") {
      const size_t n = std::min<size_t>(len, b.size() - pos) / 2;
      w.pcm.resize(n);
      std::memcpy(w.pcm.data(), &b[pos], n * 2);
      break;
    }
    pos += len;
  }
  return w;
}

// Largest |sample| of channel c over frames [from, to).
int Peak(const Wav& w, int c, double from_s, double to_s) {
  int p = 0;
  const int64_t a = std::max<int64_t>(0, std::llround(from_s * w.rate));
  const int64_t b = std::min<int64_t>(w.frames(), std::llround(to_s * w.rate));
  for (int64_t i = a; i < b; ++i) p = std::max(p, std::abs(int(w.pcm[i * w.channels + c])));
  return p;
}

// First frame at or after `from` where channel c exceeds `level`; -1 if none.
int64_t Onset(const Wav& w, int c, int64_t from, int level = 300) {
  for (int64_t i = from; i < w.frames(); ++i)
    if (std::abs(int(w.pcm[i * w.channels + c])) > level) return i;
  return -1;
}

std::string TempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("wayfind_audio_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

GuideOutput Beeps(std::vector<Beep> b) {
  GuideOutput o;
  o.beeps = std::move(b);
  return o;
}

GuideOutput Says(const std::string& text, bool cut = false) {
  GuideOutput o;
  o.speech.push_back({0, Priority::kWarning, MessageKind::kStairs, text, Action::kNone, {}});
  o.cut_speech = cut;
  return o;
}

TEST(StreamMixer, ABeepSoundsInItsEarFromItsSample) {
  StreamMixer m;
  m.AddBeep(1000, {880, Ear::kLeft});
  std::vector<int16_t> pcm(2 * 6000);
  m.Render(6000, pcm.data());
  int peak_l = 0, peak_r = 0;
  int64_t onset = -1;
  for (int i = 0; i < 6000; ++i) {
    peak_l = std::max(peak_l, std::abs(int(pcm[2 * i])));
    peak_r = std::max(peak_r, std::abs(int(pcm[2 * i + 1])));
    if (onset < 0 && pcm[2 * i] != 0) onset = i;
  }
  EXPECT_GE(onset, 1000);
  EXPECT_LE(onset, 1010);
  EXPECT_EQ(peak_r, 0);
  EXPECT_NEAR(peak_l, kBeepLevel * 32767, 0.03 * 32767);
  EXPECT_EQ(m.remaining(), 0);
}

TEST(StreamMixer, RenderingInPiecesGivesTheSameStream) {
  auto fill = [](StreamMixer& m) {
    m.AddBeep(100, {440, Ear::kBoth});
    m.AddBeep(2000, {1760, Ear::kRight});
    m.AddSpeech(500, std::vector<float>(3000, 0.5f));
  };
  StreamMixer a, b;
  fill(a);
  fill(b);
  std::vector<int16_t> one(2 * 8000), pieces(2 * 8000);
  a.Render(8000, one.data());
  for (int at = 0; at < 8000; at += 7) b.Render(std::min(7, 8000 - at), pieces.data() + 2 * at);
  EXPECT_EQ(one, pieces);
}

TEST(StreamMixer, ASumOfVoicesNeverClipsAndTheLevelComesBack) {
  StreamMixer m;
  m.AddSpeech(0, std::vector<float>(4000, 1.0f));  // full scale
  for (int i = 0; i < 4; ++i) m.AddBeep(0, {440.0 + 100 * i, Ear::kBoth});
  m.AddBeep(6000, {880, Ear::kRight});  // alone, 0.1 s after the loud part
  std::vector<int16_t> pcm(2 * 10000);
  m.Render(10000, pcm.data());
  int peak = 0, beep_peak = 0;
  for (int i = 0; i < 10000; ++i) {
    peak = std::max({peak, std::abs(int(pcm[2 * i])), std::abs(int(pcm[2 * i + 1]))});
    if (i >= 6000) beep_peak = std::max(beep_peak, std::abs(int(pcm[2 * i + 1])));
  }
  EXPECT_LE(peak, kCeil);
  EXPECT_GT(peak, 0.85 * 32767);  // limited, not attenuated for good
  EXPECT_NEAR(beep_peak, kBeepLevel * 32767, 0.03 * 32767);
}

TEST(StreamMixer, OneVoiceASentenceWaitsForTheOneBeingSaidUnlessItIsCut) {
  StreamMixer m;
  m.AddSpeech(0, std::vector<float>(1000, 0.5f));
  m.AddSpeech(200, std::vector<float>(1000, 0.5f));  // waits: 0..999, then 1000..1999
  EXPECT_EQ(m.remaining(), 2000);
  StreamMixer c;
  c.AddSpeech(0, std::vector<float>(1000, 0.5f));
  c.CutSpeech(200);
  c.AddSpeech(200, std::vector<float>(1000, 0.5f));
  EXPECT_EQ(c.remaining(), 1200);
  std::vector<int16_t> pcm(2 * 1200);
  c.Render(1200, pcm.data());
  for (int i = 0; i < 1200; ++i) ASSERT_EQ(pcm[2 * i], pcm[2 * i + 1]);  // no second voice on top
  EXPECT_NEAR(pcm[2 * 600], 0.5 * kSpeechLevel * 32767, 2);
}

TEST(AudioOut, AWavFileTakesEachSoundAtItsTimeInItsEars) {
  const std::string path = TempPath("session.wav");
  {
    AudioOut out(path);
    ASSERT_TRUE(out.ok()) << out.status();
    out.Deliver(10.0, GuideOutput{});  // the session's first moment is the file's start
    out.Deliver(10.5, Beeps({{1200, Ear::kRight}}));
    out.Deliver(10.8, Beeps({{600, Ear::kLeft}, {600, Ear::kBoth}}));
    out.Close();
    EXPECT_FALSE(fs::exists(path + ".part"));
  }
  const Wav w = ReadWav(path);
  ASSERT_EQ(w.channels, 2);
  EXPECT_EQ(w.rate, 22050);
  EXPECT_EQ(w.bits, 16);
  // The right-ear beep at 0.5 s (within a few ms), with the left ear silent.
  const int64_t on = Onset(w, 1, 0);
  EXPECT_NEAR(on / 22050.0, 0.5, 0.005);
  EXPECT_EQ(Peak(w, 0, 0.0, 0.75), 0);
  // Then both ears at 0.8 s, the left one twice as loud (two beeps), none clipped.
  EXPECT_NEAR(Onset(w, 0, 0) / 22050.0, 0.8, 0.005);
  EXPECT_NEAR(Peak(w, 0, 0.8, 0.95), 2 * kBeepLevel * 32767, 0.05 * 32767);
  EXPECT_NEAR(Peak(w, 1, 0.8, 0.95), kBeepLevel * 32767, 0.03 * 32767);
  EXPECT_EQ(w.frames(), std::llround(0.8 * 22050) + int64_t(BeepSamples(600).size()));
  fs::remove(path);
}

TEST(AudioOut, ADangerCutsTheSentenceBeingSaidAndSpeaksAlone) {
  if (!EspeakFound()) GTEST_SKIP() << "espeak-ng is not installed (apt-get install espeak-ng)";
  const std::string path = TempPath("speech.wav");
  const std::string danger = "Danger, drop-off less than 1 metre. Stop.";
  AudioOut out(path);
  out.Deliver(0.0, Says("Stairs going down, 5 steps, 2 metres."));
  out.Deliver(0.7, Says(danger, /*cut=*/true));
  out.Close();
  const Wav w = ReadWav(path);
  ASSERT_EQ(w.channels, 2);
  // Speech in both ears from the start; the danger starts where the first sentence was cut,
  // so the file ends with it: 0.7 s plus the danger's own length.
  EXPECT_LT(Onset(w, 0, 0), std::llround(0.3 * 22050));
  EXPECT_LT(Onset(w, 1, 0), std::llround(0.3 * 22050));
  EXPECT_EQ(w.frames(), std::llround(0.7 * 22050) + int64_t(SpeechSamples(danger).size()));
  EXPECT_LE(std::max(Peak(w, 0, 0, 1e9), Peak(w, 1, 0, 1e9)), kCeil);
  fs::remove(path);
}

TEST(AudioOut, AFileThatCannotBeWrittenIsAnError) {
  EXPECT_THROW(AudioOut("/nonexistent-dir/x.wav"), std::runtime_error);
}

TEST(AudioOut, NoSuchDeviceIsSaidAndTheSessionGoesOn) {
  AudioOut out("wayfind_no_such_device");
  EXPECT_TRUE(out.enabled());
  EXPECT_FALSE(out.ok());
  EXPECT_NE(out.status().find("no sound"), std::string::npos) << out.status();
  EXPECT_NE(out.status().find("wayfind_no_such_device"), std::string::npos) << out.status();
  out.Deliver(0.0, Beeps({{880, Ear::kLeft}}));
  out.Close();
  EXPECT_EQ(out.frames_written(), 0);
  AudioOut none("none");
  EXPECT_FALSE(none.enabled());
  EXPECT_TRUE(none.ok());
}

// The device path end to end: ALSA's file plugin (alsa.conf's pcm.file) writes what the
// device is sent to a WAV file. Its null slave is not paced by a clock, so only what reaches
// each ear is checked, not when.
TEST(AudioOut, ADeviceGetsTheBeepsInTheirEars) {
  const std::string path = TempPath("device.wav");
  {
    AudioOut out("file:'" + path + "',wav");
    if (!out.ok()) GTEST_SKIP() << "ALSA's file plugin is not available: " << out.status();
    out.Deliver(0.0, Beeps({{1000, Ear::kRight}}));
    // The second beep once the device has taken 0.3 s more (however fast or slow it goes).
    const int64_t w0 = out.frames_written();
    for (int i = 0; i < 500 && out.frames_written() < w0 + 0.3 * 22050; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    out.Deliver(0.2, Beeps({{500, Ear::kLeft}}));
    out.Close();
    EXPECT_TRUE(out.ok()) << out.status();
    EXPECT_GT(out.frames_written(), 0);
  }
  const Wav w = ReadWav(path);
  ASSERT_EQ(w.channels, 2);
  EXPECT_EQ(w.rate, 22050);
  int64_t right_alone = 0, left_alone = 0;
  for (int64_t i = 0; i < w.frames(); ++i) {
    const int l = std::abs(int(w.pcm[2 * i])), r = std::abs(int(w.pcm[2 * i + 1]));
    right_alone += r > 300 && l == 0;
    left_alone += l > 300 && r == 0;
  }
  EXPECT_GT(right_alone, 1000) << "the right-ear beep";
  EXPECT_GT(left_alone, 1000) << "the left-ear beep";
  EXPECT_LE(std::max(Peak(w, 0, 0, 1e9), Peak(w, 1, 0, 1e9)), kCeil);
  fs::remove(path);
}

TEST(AudioTrack, ARunsTrackNeverClips) {
  AudioTrack track;
  for (int i = 0; i < 5; ++i) track.AddBeep(0.1, {400.0 + 150 * i, Ear::kBoth});
  track.AddBeep(1.0, {800, Ear::kLeft});
  const std::string path = TempPath("track.wav");
  track.Write(path);
  const Wav w = ReadWav(path);
  ASSERT_EQ(w.channels, 2);
  EXPECT_LE(std::max(Peak(w, 0, 0, 1e9), Peak(w, 1, 0, 1e9)), kCeil);
  EXPECT_NEAR(Peak(w, 0, 1.0, 1.2), kBeepLevel * 32767, 0.03 * 32767);
  EXPECT_EQ(Peak(w, 1, 0.5, 1.2), 0);
  EXPECT_NEAR(w.frames() / 22050.0, 1.12, 0.002);
  fs::remove(path);
}

}  // namespace
}  // namespace wayfind::feedback
