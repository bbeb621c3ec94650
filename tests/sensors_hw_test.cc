// Real-hardware adapters without the hardware: OpenNI2 through its Dummy device and OniFile
// driver, the JY-901 over a pseudo-terminal and a byte file, the TUM recorder round trip.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "wayfind/sensors/jy901_serial.h"
#include "wayfind/sensors/oni_file.h"
#include "wayfind/sensors/openni2.h"
#include "wayfind/sensors/recording.h"

namespace wayfind::sensors {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("wayfind_hw_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<uint8_t> Packet(uint8_t type, double a, double b, double c, double scale) {
  const int16_t w[4] = {static_cast<int16_t>(std::lround(a / scale * 32768)),
                        static_cast<int16_t>(std::lround(b / scale * 32768)),
                        static_cast<int16_t>(std::lround(c / scale * 32768)), 0};
  return EncodeJy901Packet(type, w);
}

// One attitude message as the sensor sends it: acceleration, rate, angles.
std::vector<uint8_t> Message(double roll_deg, double pitch_deg, double yaw_deg) {
  std::vector<uint8_t> out;
  for (const auto& p : {Packet(0x51, 0, 0, 1, 16), Packet(0x52, 0, 0, 10, 2000),
                        Packet(0x53, roll_deg, pitch_deg, yaw_deg, 180)})
    out.insert(out.end(), p.begin(), p.end());
  return out;
}

TEST(OpenNi2, WithoutTheBackendEveryEntryPointSaysSo) {
  if (OpenNi2Built()) GTEST_SKIP() << "this build has OpenNI2";
  EXPECT_TRUE(ListOpenNi2Devices().empty());
  try {
    OpenOpenNi2({});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("built without OpenNI2"), std::string::npos) << e.what();
  }
}

TEST(OpenNi2, DummyDeviceDeliversTimedMillimetreFrames) {
  if (!OpenNi2Built()) GTEST_SKIP() << "built without OpenNI2";
  OpenNi2Options o;
  o.uri = "Dummy";
  auto src = OpenOpenNi2(o);
  const Intrinsics k = src->intrinsics();
  EXPECT_EQ(k.Validate(), "");
  RgbdFrame f;
  TimestampNs last = -1;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(src->Read(f, 1.0), ReadStatus::kFrame) << "frame " << i;
    EXPECT_EQ(f.depth.width, k.width);
    EXPECT_EQ(f.depth.height, k.height);
    EXPECT_EQ(f.sequence, static_cast<uint64_t>(i));
    if (last >= 0) {
      EXPECT_NEAR(static_cast<double>(f.stamp_ns - last), 33e6, 5e6);  // 30 Hz device clock
    }
    last = f.stamp_ns;
    size_t readings = 0;
    for (auto v : f.depth.mm) readings += v > 0;
    EXPECT_GT(readings, 0u);
    EXPECT_EQ(f.depth.at(0, 0), 2000) << "the Dummy driver's first pixel is 2 m";
    ASSERT_FALSE(f.color.empty());
    EXPECT_EQ(f.color.width, f.depth.width);
  }
  EXPECT_NE(src->description().find("Dummy"), std::string::npos);
}

TEST(OpenNi2, RecordsAnOniFileAndPlaysItBackOrSaysWhy) {
  if (!OpenNi2Built()) GTEST_SKIP() << "built without OpenNI2";
  const fs::path dir = TempDir("oni");
  const std::string oni = (dir / "dummy.oni").string();
  std::vector<std::vector<uint16_t>> live;  // the frames the device delivered
  {
    OpenNi2Options o;
    o.uri = "Dummy";
    o.color = false;
    o.record_oni = oni;
    auto src = OpenOpenNi2(o);
    RgbdFrame f;
    for (int i = 0; i < 12; ++i) {
      ASSERT_EQ(src->Read(f, 1.0), ReadStatus::kFrame);
      live.push_back(f.depth.mm);
    }
    EXPECT_FALSE(fs::exists(oni)) << "the recording keeps a temporary name until closed";
  }
  ASSERT_TRUE(fs::exists(oni));
  EXPECT_FALSE(fs::exists(oni + ".tmp.oni"));
  std::ifstream in(oni, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic, 4), "NI10");
  // The recorder keeps the device's frames: most of those read (it may miss the first), and
  // on a loaded machine also frames the device made while the reader was late (Read takes
  // the newest).
  const int n = OniFrameCount(oni);
  EXPECT_GE(n, 10);
  EXPECT_LE(n, 40);
  // Our reader plays the recorder's 16zT frames: the frames that were read come in order
  // among them, and the stamps step by whole frame times of 33 ms.
  {
    const OniInfo info = ReadOniInfo(oni);
    ASSERT_NE(info.depth(), nullptr);
    EXPECT_EQ(info.depth()->codec, "16zT");
    EXPECT_EQ(info.depth()->frames, n);
    auto ours = OpenOniFile({oni, true, false});
    RgbdFrame f;
    size_t next = 0;
    int played = 0, matched = 0;
    int64_t last = -1;
    while (ours->Next(f)) {
      EXPECT_EQ(f.depth.width, 320);
      for (size_t k = next; k < live.size(); ++k) {
        if (live[k] == f.depth.mm) {
          ++matched;
          next = k + 1;
          break;
        }
      }
      if (last >= 0) {
        const double frames = static_cast<double>(f.stamp_ns - last) / 33.333e6;
        EXPECT_GE(frames, 0.85);
        EXPECT_NEAR(frames, std::round(frames), 0.15) << "frame " << played;
      }
      last = f.stamp_ns;
      ++played;
    }
    EXPECT_EQ(played, n);
    EXPECT_GE(matched, static_cast<int>(live.size()) - 2) << "of the frames read, in order";
  }
  // The OpenNI2 source given a recording plays it through our reader (Debian's OniFile
  // driver delivers no frame and can crash on close): every recorded frame, at its pace.
  OpenNi2Options p;
  p.uri = oni;
  auto play = OpenOpenNi2(p);
  const auto t0 = std::chrono::steady_clock::now();
  RgbdFrame f;
  int got = 0;
  while (play->Next(f)) {
    EXPECT_EQ(f.depth.width, 320);
    ++got;
  }
  EXPECT_EQ(got, n);
  p.record_oni = (dir / "again.oni").string();
  EXPECT_THROW(OpenOpenNi2(p), std::runtime_error);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  fs::remove_all(dir);
}

TEST(OpenNi2, OurReaderDecodesTheRecordersJpegColour) {
  if (!OpenNi2Built()) GTEST_SKIP() << "built without OpenNI2";
  const fs::path dir = TempDir("oni_colour");
  const std::string oni = (dir / "colour.oni").string();
  std::vector<std::vector<uint8_t>> live;
  {
    OpenNi2Options o;
    o.uri = "Dummy";
    o.record_oni = oni;
    auto src = OpenOpenNi2(o);
    RgbdFrame f;
    for (int i = 0; i < 8; ++i) {
      ASSERT_EQ(src->Read(f, 1.0), ReadStatus::kFrame);
      if (!f.color.empty()) live.push_back(f.color.rgb);
    }
  }
  ASSERT_FALSE(live.empty());
  const OniInfo info = ReadOniInfo(oni);
  ASSERT_NE(info.color(), nullptr);
  EXPECT_EQ(info.color()->codec, "JPEG");
  auto ours = OpenOniFile({oni, true, false});
  RgbdFrame f;
  int with_colour = 0;
  while (ours->Next(f)) {
    if (f.color.empty()) continue;
    ++with_colour;
    ASSERT_EQ(f.color.rgb.size(), live[0].size());
    double best = 1e9;  // JPEG is lossy: the nearest live frame, mean absolute difference
    for (const auto& l : live) {
      double sum = 0;
      for (size_t i = 0; i < l.size(); ++i) sum += std::abs(int(l[i]) - int(f.color.rgb[i]));
      best = std::min(best, sum / static_cast<double>(l.size()));
    }
    EXPECT_LT(best, 6.0);
  }
  EXPECT_GE(with_colour, 5);
  fs::remove_all(dir);
}

TEST(OpenNi2, MissingRecordingAndMissingDeviceAreNamed) {
  if (!OpenNi2Built()) GTEST_SKIP() << "built without OpenNI2";
  OpenNi2Options o;
  o.uri = "/nonexistent/walk.oni";
  EXPECT_THROW(
      {
        try {
          OpenOpenNi2(o);
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("/nonexistent/walk.oni"), std::string::npos);
          throw;
        }
      },
      std::runtime_error);
  if (!ListOpenNi2Devices().empty()) GTEST_SKIP() << "a camera is connected";
  o.uri = "openni";
  try {
    OpenOpenNi2(o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no OpenNI2 camera found"), std::string::npos);
  }
}

TEST(Jy901Serial, ReadsAPseudoTerminalAtItsBaudRateAndResynchronises) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  Jy901Serial imu(name, 115200);
  EXPECT_TRUE(imu.is_tty());
  std::vector<uint8_t> bytes = {0x55, 0x53, 0x01, 0x99};  // a torn packet first
  for (int i = 0; i < 5; ++i) {
    auto m = Message(10.0 * i, -5.0, 170.0);
    bytes.insert(bytes.end(), m.begin(), m.end());
  }
  auto bad = Message(99, 99, 99);
  bad.back() ^= 0x5a;  // bad checksum on the angle packet
  bytes.insert(bytes.end(), bad.begin(), bad.end());
  ASSERT_EQ(::write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  for (int i = 0; i < 5; ++i) {
    auto s = imu.NextFor(2.0);
    ASSERT_TRUE(s.has_value()) << "sample " << i;
    ASSERT_TRUE(s->rpy_rad.has_value());
    EXPECT_NEAR((*s->rpy_rad)[0] * 180 / M_PI, 10.0 * i, 0.01);
    EXPECT_NEAR((*s->rpy_rad)[1] * 180 / M_PI, -5.0, 0.01);
    EXPECT_NEAR((*s->rpy_rad)[2] * 180 / M_PI, 170.0, 0.01);
    EXPECT_NEAR(s->accel_mps2.z(), 9.80665, 0.01);
    EXPECT_NEAR(s->gyro_radps.z(), 10 * M_PI / 180, 1e-3);
  }
  EXPECT_FALSE(imu.NextFor(0.1).has_value()) << "the corrupted message yields nothing";
  EXPECT_FALSE(imu.ended());
  EXPECT_GE(imu.parser().checksum_errors(), 1u);
  ::close(master);  // the sensor is unplugged
  EXPECT_FALSE(imu.NextFor(0.5).has_value());
  ::close(slave);
}

TEST(Jy901Serial, ReadsAByteFileToTheEnd) {
  const fs::path dir = TempDir("jy");
  const std::string path = (dir / "jy901.bin").string();
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 100; ++i) {
      auto m = Message(0, 1, i);
      out.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(m.size()));
    }
  }
  Jy901Serial imu(path);
  EXPECT_FALSE(imu.is_tty());
  int n = 0;
  while (auto s = imu.Next()) {
    EXPECT_NEAR((*s->rpy_rad)[2] * 180 / M_PI, n, 0.01);
    ++n;
  }
  EXPECT_EQ(n, 100);
  EXPECT_TRUE(imu.ended());
  fs::remove_all(dir);
}

TEST(Jy901Serial, BadPathAndBadBaudAreClearErrors) {
  try {
    Jy901Serial imu("/dev/ttyNOPE0");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/ttyNOPE0"), std::string::npos);
  }
  EXPECT_THROW(Jy901Serial("/dev/null", 12345), std::runtime_error);
}

TEST(TumWriter, WhatIsRecordedReadsBackAsASequence) {
  const fs::path dir = TempDir("tum");
  Intrinsics k = Intrinsics::FromFov(8, 6, 57, 43);
  {
    TumWriter w(dir.string(), k, "test");
    for (int i = 0; i < 3; ++i) {
      RgbdFrame f;
      f.stamp_ns = 1000000000LL + i * 33333333LL;
      f.intrinsics = k;
      f.depth.Resize(8, 6);
      for (size_t j = 0; j < f.depth.mm.size(); ++j)
        f.depth.mm[j] = static_cast<uint16_t>(500 + j + i);
      if (i != 1) {
        f.color.Resize(8, 6);
        f.color.rgb[0] = static_cast<uint8_t>(10 * i);
      }
      w.AddFrame(f);
      ImuSample s;
      s.stamp_ns = f.stamp_ns;
      s.accel_mps2 = {0, 0, 9.81};
      s.rpy_rad = Eigen::Vector3d(0.1, 0.2 * i, 0.3);
      w.AddImu(s);
    }
    EXPECT_FALSE(fs::exists(dir / "associations.txt")) << "named only when closed";
    w.Close();
    EXPECT_EQ(w.frames(), 3u);
  }
  TumSequence seq(dir.string());
  ASSERT_EQ(seq.size(), 3u);
  RgbdFrame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(seq.Next(f));
    EXPECT_EQ(f.stamp_ns, 1000000000LL + i * 33333000LL);  // microsecond stamps
    EXPECT_EQ(f.depth.at(3, 2), 500 + 2 * 8 + 3 + i);
    EXPECT_EQ(f.color.empty(), i == 1);
  }
  ASSERT_EQ(seq.imu_samples().size(), 3u);
  EXPECT_NEAR((*seq.imu_samples()[2].rpy_rad)[1], 0.4, 1e-9);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace wayfind::sensors
