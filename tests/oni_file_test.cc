// The .oni reader without OpenNI2: the 16z codec on hand-worked bytes, round trips through an
// encoder written here from the format, recordings written here (NONE and 16zP depth, RGB888
// colour, a recorded field of view), truncated and broken files, and random bytes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/oni_file.h"

namespace wayfind::sensors {
namespace {
namespace fs = std::filesystem;

std::vector<uint16_t> Decode(const std::vector<uint8_t>& in, bool table, size_t cap = 1 << 20) {
  std::vector<uint16_t> out(cap), scratch;
  out.resize(DecodeDepth16z(in.data(), in.size(), table, out.data(), out.size(), scratch));
  return out;
}

// 16z as the format defines it: the first value whole, then per value the difference
// last - current: within +-6 a nibble (pairs packed in a byte; a pair of zero differences
// counted in 0xE1-0xEF run bytes), else a 0xF nibble or 0xFF byte followed by the difference
// + 192 when within +-63, or the value big-endian.
void Encode16z(const uint16_t* v, size_t n, std::vector<uint8_t>& out) {
  auto put16 = [&](uint16_t x) {
    out.push_back(static_cast<uint8_t>(x & 0xFF));
    out.push_back(static_cast<uint8_t>(x >> 8));
  };
  put16(v[0]);
  uint16_t last = v[0];
  bool half = false;  // a high nibble is waiting in `pending`
  uint8_t pending = 0;
  int zeros = 0;
  auto flush_zeros = [&] {
    if (zeros) out.push_back(static_cast<uint8_t>(0xE0 + zeros));
    zeros = 0;
  };
  for (size_t i = 1; i < n; ++i) {
    const int diff = int(last) - int(v[i]);
    if (std::abs(diff) <= 6) {
      if (!half) {
        pending = static_cast<uint8_t>((diff + 6) << 4);
        half = true;
      } else {
        const uint8_t byte = static_cast<uint8_t>(pending + diff + 6);
        half = false;
        if (byte == 0x66) {
          if (++zeros == 15) flush_zeros();
        } else {
          flush_zeros();
          out.push_back(byte);
        }
      }
    } else {
      flush_zeros();
      if (half) {
        out.push_back(static_cast<uint8_t>(pending + 0x0F));
        half = false;
      } else {
        out.push_back(0xFF);
      }
      if (std::abs(diff) <= 63) {
        out.push_back(static_cast<uint8_t>(diff + 192));
      } else {
        out.push_back(static_cast<uint8_t>(v[i] >> 8));
        out.push_back(static_cast<uint8_t>(v[i] & 0xFF));
      }
    }
    last = v[i];
  }
  if (half) out.push_back(static_cast<uint8_t>(pending + 0x0D));
  flush_zeros();
}

// 16zT: the sorted distinct values, then 16z over their indices.
std::vector<uint8_t> Encode16zT(const std::vector<uint16_t>& v) {
  std::vector<uint16_t> table(v);
  std::sort(table.begin(), table.end());
  table.erase(std::unique(table.begin(), table.end()), table.end());
  std::vector<uint8_t> out;
  out.push_back(static_cast<uint8_t>(table.size() & 0xFF));
  out.push_back(static_cast<uint8_t>(table.size() >> 8));
  for (uint16_t t : table) {
    out.push_back(static_cast<uint8_t>(t & 0xFF));
    out.push_back(static_cast<uint8_t>(t >> 8));
  }
  std::vector<uint16_t> idx(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    idx[i] =
        static_cast<uint16_t>(std::lower_bound(table.begin(), table.end(), v[i]) - table.begin());
  Encode16z(idx.data(), idx.size(), out);
  return out;
}

std::vector<uint8_t> Encode16zP(const std::vector<uint16_t>& v) {
  std::vector<uint8_t> out;
  Encode16z(v.data(), v.size(), out);
  return out;
}

// A depth frame with what real ones have: a floor's gradient, sensor steps, holes and edges.
std::vector<uint16_t> SceneFrame(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> step(-2, 2), hole(0, 40);
  std::vector<uint16_t> v(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int d = 900 + 12 * (h - y) + step(rng);
      if (x > w / 2 && x < w / 2 + 30) d = 650;  // an object in front
      if (hole(rng) == 0) d = 0;
      v[static_cast<size_t>(y) * w + x] = static_cast<uint16_t>(d);
    }
  return v;
}

TEST(Oni16z, DecodesHandWorkedBytes) {
  // 1000 whole; -1 and 0 as a nibble pair (0x56); 0 then a jump to 1200 (0x6F + 04 B0,
  // big-endian); a jump to 0 (0xFF 00 00); up 20 as a byte delta (0xFF, -20 + 192 = 0xAC);
  // two pairs of zero differences (0xE2).
  const std::vector<uint8_t> in = {0xE8, 0x03, 0x56, 0x6F, 0x04, 0xB0,
                                   0xFF, 0x00, 0x00, 0xFF, 0xAC, 0xE2};
  const auto out = Decode(in, false);
  const std::vector<uint16_t> want = {1000, 1001, 1001, 1001, 1200, 0, 20, 20, 20, 20, 20};
  EXPECT_EQ(out, want);
  // A trailing 0xD nibble ends an odd count.
  EXPECT_EQ(Decode({0x10, 0x00, 0x7D}, false), (std::vector<uint16_t>{16, 15}));
}

TEST(Oni16z, RoundTripsSceneFramesAndTheRealFrame) {
  std::vector<std::vector<uint16_t>> frames;
  for (uint32_t s = 1; s <= 3; ++s) frames.push_back(SceneFrame(320, 240, s));
  const std::string real = WAYFIND_SHARED_DIR "/data/real/cape_tunnel/depth_0.png";
  if (fs::exists(real)) frames.push_back(ReadDepthPng(real).mm);
  for (const auto& f : frames) {
    EXPECT_EQ(Decode(Encode16zP(f), false, f.size()), f);
    EXPECT_EQ(Decode(Encode16zT(f), true, f.size()), f);
    EXPECT_LT(Encode16zT(f).size(), f.size() * 2 * 6 / 10) << "the code compresses depth";
  }
}

TEST(Oni16z, HostileBytesThrowOrStopNeverOverrun) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 200);
  const auto good = Encode16zT(SceneFrame(64, 48, 9));
  std::vector<uint16_t> out(64 * 48), scratch;
  int threw = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> in;
    if (i % 2) {
      in.resize(len(rng));
      for (auto& b : in) b = static_cast<uint8_t>(byte(rng));
    } else {  // a valid stream, cut or with bytes flipped
      in = good;
      in.resize(std::min(in.size(), static_cast<size_t>(len(rng)) * 10));
      for (int k = 0; k < 3 && !in.empty(); ++k)
        in[static_cast<size_t>(byte(rng)) % in.size()] = static_cast<uint8_t>(byte(rng));
    }
    try {
      const size_t n =
          DecodeDepth16z(in.data(), in.size(), i % 3 != 0, out.data(), out.size(), scratch);
      EXPECT_LE(n, out.size());
    } catch (const std::runtime_error&) {
      ++threw;
    }
  }
  EXPECT_GT(threw, 1000) << "broken input is reported";
}

// An .oni written the way the container defines it (see oni_file.h).
class OniWriter {
 public:
  explicit OniWriter(bool legacy = false) : legacy_(legacy) {
    out_.insert(out_.end(), {'N', 'I', '1', '0', 1, 0, uint8_t(legacy ? 0 : 1), 0, 0, 0, 0, 0});
    Put64(0);
    Put32(2);
  }
  void Node(uint32_t id, const std::string& name, uint32_t type, const char codec[4]) {
    Begin(0x0D, id);
    String(name);
    Put32(type);
    out_.insert(out_.end(), codec, codec + 4);
    Put32(0);
    Put64(0);
    Put64(0);
    Put64(0);
    End(0);
  }
  void Prop(uint32_t id, uint32_t type, const std::string& name, const void* v, uint32_t n) {
    Begin(type, id);
    String(name);
    Put32(n);
    const auto* b = static_cast<const uint8_t*>(v);
    out_.insert(out_.end(), b, b + n);
    End(0);
  }
  void Mode(uint32_t id, uint32_t w, uint32_t h, uint32_t fps, uint64_t format) {
    const uint32_t m[3] = {w, h, fps};
    Prop(id, 6, "xnMapOutputMode", m, 12);
    Prop(id, 3, "oniPixelFormat", &format, 8);
  }
  void Data(uint32_t id, uint64_t ts_us, uint32_t frame_no, const std::vector<uint8_t>& p) {
    Begin(0x0A, id);
    Put64(ts_us);
    Put32(frame_no);
    End(static_cast<uint32_t>(p.size()));
    out_.insert(out_.end(), p.begin(), p.end());
  }
  void Finish() {
    Begin(0x0B, 0);
    End(0);
  }
  std::vector<uint8_t>& bytes() { return out_; }
  void Save(const fs::path& p, size_t keep = std::string::npos) const {
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(out_.data()),
            static_cast<std::streamsize>(std::min(keep, out_.size())));
  }

 private:
  void Put32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void Put64(uint64_t v) {
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void String(const std::string& s) {
    Put32(static_cast<uint32_t>(s.size() + 1));
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }
  void Begin(uint32_t type, uint32_t node) {
    start_ = out_.size();
    Put32(0x0052494E);
    Put32(type);
    Put32(node);
    Put32(0);  // fields size, set in End
    Put32(0);  // payload size
    if (legacy_) {
      Put32(0);
    } else {
      Put64(0);
    }
  }
  void End(uint32_t payload) {
    const uint32_t fields = static_cast<uint32_t>(out_.size() - start_);
    std::memcpy(out_.data() + start_ + 12, &fields, 4);
    std::memcpy(out_.data() + start_ + 16, &payload, 4);
  }
  bool legacy_;
  std::vector<uint8_t> out_;
  size_t start_ = 0;
};

fs::path Temp(const std::string& name) {
  return fs::temp_directory_path() / ("wayfind_oni_" + std::to_string(::getpid()) + name);
}

std::vector<uint8_t> Raw16(const std::vector<uint16_t>& v) {
  std::vector<uint8_t> b(v.size() * 2);
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// Three depth frames at 30 Hz (codec as given, 100 um for NONE), colour RGB888 recorded after
// the depth of the same instant, a field of view of 70 x 55 deg.
OniWriter Recording(const char* codec, bool legacy = false) {
  OniWriter w(legacy);
  w.Node(1, "Depth", 2, codec);
  const bool raw = std::string(codec) == "NONE";
  w.Mode(1, 32, 24, 30, raw ? 101 : 100);
  const double fov[2] = {70 * M_PI / 180, 55 * M_PI / 180};
  w.Prop(1, 6, "xnFOV", fov, 16);
  w.Node(2, "Image", 3, "NONE");
  w.Mode(2, 16, 12, 30, 200);
  for (uint32_t i = 0; i < 3; ++i) {
    auto d = SceneFrame(32, 24, 100 + i);
    if (raw) {
      for (auto& x : d) x = static_cast<uint16_t>(x * 10);
      w.Data(1, 1000000 + 33333ull * i, i + 1, Raw16(d));
    } else {
      w.Data(1, 1000000 + 33333ull * i, i + 1, Encode16zP(d));
    }
    std::vector<uint8_t> rgb(16 * 12 * 3, static_cast<uint8_t>(10 * i + 1));
    w.Data(2, 1000000 + 33333ull * i, i + 1, rgb);
  }
  w.Finish();
  return w;
}

TEST(OniFile, PlaysItsFramesColourAndFieldOfView) {
  for (const char* codec : {"16zP", "NONE"}) {
    SCOPED_TRACE(codec);
    const fs::path p = Temp(std::string(codec) + ".oni");
    Recording(codec).Save(p);
    const OniInfo info = ReadOniInfo(p.string());
    ASSERT_NE(info.depth(), nullptr);
    EXPECT_EQ(info.depth()->frames, 3);
    EXPECT_EQ(info.depth()->codec, codec);
    EXPECT_EQ(info.color()->width, 16);
    auto src = OpenOniFile({p.string(), true, false});
    EXPECT_NEAR(src->intrinsics().fx, 16 / std::tan(35 * M_PI / 180), 1e-6);
    RgbdFrame f;
    for (uint32_t i = 0; i < 3; ++i) {
      ASSERT_TRUE(src->Next(f));
      EXPECT_EQ(f.depth.mm, SceneFrame(32, 24, 100 + i));
      EXPECT_EQ(f.stamp_ns, static_cast<int64_t>(33333000ull * i));
      ASSERT_EQ(f.color.width, 32) << "colour on the depth grid";
      EXPECT_EQ(f.color.rgb[0], 10 * i + 1) << "paired with the colour of its instant";
    }
    EXPECT_FALSE(src->Next(f));
    EXPECT_EQ(src->description().find("assumed"), std::string::npos);
    fs::remove(p);
  }
}

TEST(OniFile, PacedPlaybackTakesTheRecordedTime) {
  const fs::path p = Temp("paced.oni");
  Recording("16zP").Save(p);
  auto src = OpenOniFile({p.string(), false, true});
  RgbdFrame f;
  const auto t0 = std::chrono::steady_clock::now();
  int n = 0;
  while (src->Next(f)) {
    EXPECT_TRUE(f.color.empty()) << "colour was not asked for";
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.066);
  fs::remove(p);
}

TEST(OniFile, ADamagedTimeStampNeitherStallsNorOverflows) {
  OniWriter w;
  w.Node(1, "Depth", 2, "16zP");
  w.Mode(1, 32, 24, 30, 100);
  const uint64_t stamps[] = {1000, 34333, 0xFFFFFFFFFFFF0000ull, 67666, 101000};
  for (uint32_t i = 0; i < 5; ++i)
    w.Data(1, stamps[i], i + 1, Encode16zP(SceneFrame(32, 24, 100 + i)));
  w.Finish();
  const fs::path p = Temp("stamps.oni");
  w.Save(p);
  auto src = OpenOniFile({p.string(), false, true});
  RgbdFrame f;
  std::vector<int64_t> got;
  const auto t0 = std::chrono::steady_clock::now();
  while (src->Next(f)) got.push_back(f.stamp_ns);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[2], got[1]) << "the damaged stamp is held at the previous one";
  EXPECT_EQ(got[4], 100000000);
  fs::remove(p);
}

TEST(OniFile, ReadsTheLegacyHeader) {
  const fs::path p = Temp("legacy.oni");
  Recording("16zP", true).Save(p);
  const OniInfo info = ReadOniInfo(p.string());
  EXPECT_TRUE(info.legacy_header);
  auto src = OpenOniFile({p.string(), true, false});
  RgbdFrame f;
  ASSERT_TRUE(src->Next(f));
  EXPECT_EQ(f.depth.mm, SceneFrame(32, 24, 100));
  fs::remove(p);
}

TEST(OniFile, ACutRecordingPlaysItsWholeFrames) {
  const fs::path p = Temp("cut.oni");
  OniWriter w = Recording("16zP");
  // Cut inside the third depth frame, as a recorder killed mid-write leaves it: before the
  // end record (28 bytes) and the last colour record (40 + 576).
  const size_t cut = w.bytes().size() - 28 - (40 + 16 * 12 * 3) - 10;
  w.Save(p, cut);
  auto src = OpenOniFile({p.string(), true, false});
  RgbdFrame f;
  int n = 0;
  while (src->Next(f)) ++n;
  EXPECT_EQ(n, 2);
  fs::remove(p);
}

TEST(OniFile, BrokenFilesSayWhatAndWhere) {
  auto message = [](const fs::path& p) {
    try {
      auto src = OpenOniFile({p.string(), true, false});
      RgbdFrame f;
      while (src->Next(f)) {
      }
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const fs::path p = Temp("broken.oni");
  EXPECT_NE(message(p).find("no such recording"), std::string::npos);
  {
    std::ofstream f(p);
    f << "P5 not a recording";
  }
  EXPECT_NE(message(p).find("not an .oni recording"), std::string::npos);
  OniWriter w = Recording("16zP");
  w.bytes()[24 + 74] ^= 0x55;  // the second record's magic (the first has 74 bytes)
  w.Save(p);
  EXPECT_NE(message(p).find("no record at byte 98"), std::string::npos) << message(p);
  w = Recording("16zP");
  w.bytes()[24 + 74 + 12] = 0xFF;  // its fields size: 255 bytes, past the next record
  w.bytes()[24 + 74 + 15] = 0x7F;
  w.Save(p);
  EXPECT_NE(message(p).find("broken record at byte 98"), std::string::npos) << message(p);
  OniWriter nodepth;
  nodepth.Node(2, "Image", 3, "NONE");
  nodepth.Finish();
  nodepth.Save(p);
  EXPECT_NE(message(p).find("no depth stream"), std::string::npos);
  OniWriter jpeg2k;
  jpeg2k.Node(1, "Depth", 2, "J2K_");
  jpeg2k.Finish();
  jpeg2k.Save(p);
  EXPECT_NE(message(p).find("not supported"), std::string::npos);
  // A frame whose 16z data holds fewer pixels than its mode.
  OniWriter shortf;
  shortf.Node(1, "Depth", 2, "16zP");
  shortf.Mode(1, 32, 24, 30, 100);
  shortf.Data(1, 0, 1, Encode16zP(std::vector<uint16_t>(100, 1000)));
  shortf.Finish();
  shortf.Save(p);
  EXPECT_NE(message(p).find("100 of 768 depth pixels"), std::string::npos) << message(p);
  fs::remove(p);
}

TEST(OniFile, RandomDamageNeverCrashes) {
  std::mt19937 rng(11);
  const std::vector<uint8_t> good = Recording("16zP").bytes();
  const fs::path p = Temp("fuzz.oni");
  std::uniform_int_distribution<size_t> at(0, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> b = good;
    for (int k = 0; k < 1 + i % 4; ++k) b[at(rng)] = static_cast<uint8_t>(byte(rng));
    if (i % 5 == 0) b.resize(at(rng));
    {
      std::ofstream f(p, std::ios::binary);
      f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    }
    try {
      auto src = OpenOniFile({p.string(), true, false});
      RgbdFrame f;
      int n = 0;
      while (src->Next(f) && n < 10) ++n;
    } catch (const std::runtime_error&) {
    }
  }
  fs::remove(p);
}

}  // namespace
}  // namespace wayfind::sensors
