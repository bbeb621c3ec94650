#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "wayfind/sensors/frames.h"
#include "wayfind/sensors/image_io.h"
#include "wayfind/sensors/jy901.h"
#include "wayfind/sensors/recording.h"
#include "wayfind/sensors/safe_io.h"

namespace wayfind::sensors {
namespace {

TEST(Intrinsics, KinectModelsMatchTheirFieldOfView) {
  const auto k1 = Intrinsics::KinectV1();
  EXPECT_EQ(k1.width, 640);
  // Square pixels, as the real IR camera calibrates (fx 575.9, fy 576.4): 58 x 45 deg.
  EXPECT_EQ(k1.fx, k1.fy);
  EXPECT_NEAR(k1.fx, 576.0, 1.0);
  EXPECT_NEAR(2 * std::atan(0.5 * k1.width / k1.fx) * 180 / M_PI, 58.1, 0.1);
  const auto k2 = Intrinsics::KinectV2();
  EXPECT_EQ(k2.width, 512);
  EXPECT_EQ(k2.height, 424);
  EXPECT_TRUE(k2.Validate().empty());
  Intrinsics bad;
  bad.fx = -1;
  EXPECT_FALSE(bad.Validate().empty());
}

// A wide-angle lens with barrel distortion, about what OpenCV calibrates on a webcam.
Intrinsics BarrelLens() {
  Intrinsics k = Intrinsics::KinectV1();
  k.k1 = -0.28;
  k.k2 = 0.09;
  k.p1 = 0.0012;
  k.p2 = -0.0008;
  return k;
}

TEST(Intrinsics, UndistortInvertsDistortAcrossTheImage) {
  const Intrinsics k = BarrelLens();
  ASSERT_TRUE(k.Validate().empty()) << k.Validate();
  double worst = 0, moved = 0;
  for (int v = 0; v < k.height; v += 16) {
    for (int u = 0; u < k.width; u += 16) {
      const Eigen::Vector2d d((u - k.cx) / k.fx, (v - k.cy) / k.fy);
      const Eigen::Vector2d x = k.Undistort(d);
      worst = std::max(worst, (k.Distort(x) - d).norm() * k.fx);  // pixels
      moved = std::max(moved, (x - d).norm() * k.fx);
    }
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(moved, 20.0) << "the corners move by tens of pixels under this lens";
  // A pinhole's ray is the plain one.
  const Intrinsics p = Intrinsics::KinectV1();
  EXPECT_FALSE(p.distorted());
  EXPECT_EQ(p.PixelRay(0, 0), Eigen::Vector2d(-p.cx / p.fx, -p.cy / p.fy));
}

TEST(Intrinsics, ALensThatFoldsTheImageIsRejected) {
  Intrinsics k = Intrinsics::KinectV1();
  k.k1 = -1.2;  // r (1 + k1 r^2) stops rising at r = 0.53, inside the 0.69 corner radius
  EXPECT_NE(k.Validate().find("folds"), std::string::npos) << k.Validate();
  k.k1 = std::nan("");
  EXPECT_NE(k.Validate().find("finite"), std::string::npos);
  k.k1 = 0;
  k.p1 = 0.5;
  EXPECT_NE(k.Validate().find("out of range"), std::string::npos);
}

TEST(Intrinsics, CameraYamlCarriesTheDistortion) {
  const Intrinsics k = BarrelLens();
  const auto path = std::filesystem::temp_directory_path() / "wayfind_distorted_camera.yaml";
  WriteFileAtomic(path.string(), CameraYamlText("test lens", k, 1000, {}, ""));
  const Intrinsics r = ReadCameraYaml(path.string());
  EXPECT_EQ(r.k1, k.k1);
  EXPECT_EQ(r.k2, k.k2);
  EXPECT_EQ(r.p1, k.p1);
  EXPECT_EQ(r.p2, k.p2);
  // Values with YAML syntax are quoted (a device description with ": " once broke parsers).
  const std::string quoted = CameraYamlText(
      "c", k, 1000, {{"source", "Dummy, field of view not reported: Kinect v1 assumed"}}, "");
  EXPECT_NE(quoted.find("source: \"Dummy, field of view not reported: Kinect v1 assumed\"\n"),
            std::string::npos)
      << quoted;
  // A pinhole's file has no distortion lines, and reads back as a pinhole.
  const std::string pin = CameraYamlText("pinhole", Intrinsics::KinectV1(), 1000, {}, "");
  EXPECT_EQ(pin.find("k1"), std::string::npos);
  // A size beyond int's range is refused with its line (the fuzzer's first finding).
  try {
    ParseCameraYaml("width: 640\nheight: 290555555555555\nfx: 576\nfy: 576\ncx: 319.5\ncy: 239.5\n",
                    "huge.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("huge.yaml:2: height must be a whole number"),
              std::string::npos)
        << e.what();
  }
  // A folding lens is refused with the file's name.
  WriteFileAtomic(path.string(),
                  "width: 640\nheight: 480\nfx: 576\nfy: 576\ncx: 319.5\n"
                  "cy: 239.5\nk1: -1.2\n");
  try {
    ReadCameraYaml(path.string());
    ADD_FAILURE() << "accepted a folding lens";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(ImageIo, InterlacedPngReadsAsThePlainOne) {
  const std::string dir = std::string(WAYFIND_FIXTURES) + "/hostile/";
  const DepthImage plain = ReadDepthPng(dir + "plain16.png");
  const DepthImage inter = ReadDepthPng(dir + "interlaced16.png");
  ASSERT_EQ(plain.width, 40);
  EXPECT_EQ(plain.mm, inter.mm);
  EXPECT_EQ(inter.at(39, 29), 1000 + 7 * 39 + 50 * 29);
}

TEST(ImageIo, AHugeDeclaredSizeIsRefusedBeforeDecoding) {
  // 74 bytes declaring 30000 x 30000: refused from the header, nothing allocated.
  try {
    ReadDepthPng(std::string(WAYFIND_FIXTURES) + "/hostile/huge_header.png");
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("30000x30000"), std::string::npos) << e.what();
  }
}

TEST(SafeIo, APlantedSymlinkIsNeverFollowedAndFailuresLeaveNoTemporary) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "wayfind_safe_io";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path victim = dir / "victim.txt";
  WriteFileAtomic(victim.string(), "precious\n");
  // The names a careless writer would use, each a symlink to the victim.
  for (const char* n : {"out.txt.tmp", "out.png.tmp"}) fs::create_symlink(victim, dir / n);
  WriteFileAtomic((dir / "out.txt").string(), "new\n");
  DepthImage d;
  d.Resize(4, 3);
  WriteDepthPng((dir / "out.png").string(), d);
  std::ifstream in(victim);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "precious\n");
  EXPECT_TRUE(fs::is_symlink(dir / "out.txt.tmp"));
  // A write that fails half-way (the target is a folder) leaves no temporary behind.
  fs::create_directories(dir / "taken");
  EXPECT_THROW(WriteFileAtomic((dir / "taken").string(), "x"), std::runtime_error);
  int temporaries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    temporaries += e.path().filename().string().find(".tmp.") != std::string::npos;
  }
  EXPECT_EQ(temporaries, 0);
  fs::remove_all(dir);
}

TEST(SafeIo, ContainedPathRefusesEveryWayOut) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "wayfind_contained";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  fs::create_symlink("/etc", dir / "sub" / "link");
  EXPECT_EQ(ContainedPath(dir, "sub/a.obj", "mesh"), fs::weakly_canonical(dir / "sub/a.obj"));
  for (const char* bad : {"/etc/passwd", "../x.obj", "sub/../../x", "sub/link/passwd", ""}) {
    EXPECT_THROW(ContainedPath(dir, bad, "mesh"), std::runtime_error) << bad;
  }
  EXPECT_EQ(Printable("a\x1b[31mb"), "a\\x1b[31mb");
  fs::remove_all(dir);
}

TEST(Tilt, FromStaticAccelerometer) {
  const double roll = 0.2, pitch = -0.35;
  const Eigen::Matrix3d R_WS = RotationFromRpy(roll, pitch, 1.0);
  const Eigen::Vector3d f_S = R_WS.transpose() * Eigen::Vector3d(0, 0, 9.81);
  const auto t = TiltFromAccel(f_S);
  EXPECT_NEAR(t[0], roll, 1e-12);
  EXPECT_NEAR(t[1], pitch, 1e-12);
  const auto rpy = RpyFromRotation(R_WS);
  EXPECT_NEAR(rpy[0], roll, 1e-12);
  EXPECT_NEAR(rpy[1], pitch, 1e-12);
  EXPECT_NEAR(rpy[2], 1.0, 1e-12);
}

TEST(ImageIo, DepthAndColorRoundTrip) {
  const auto dir = std::filesystem::temp_directory_path() / "wayfind_png";
  std::filesystem::create_directories(dir);
  DepthImage d;
  d.Resize(7, 5);
  for (size_t i = 0; i < d.mm.size(); ++i) d.mm[i] = static_cast<uint16_t>(i * 997);
  WriteDepthPng((dir / "d.png").string(), d);
  const DepthImage r = ReadDepthPng((dir / "d.png").string());
  EXPECT_EQ(r.width, 7);
  EXPECT_EQ(r.mm, d.mm);
  EXPECT_FALSE(std::filesystem::exists(dir / "d.png.tmp"));
  ColorImage c;
  c.Resize(3, 2);
  for (size_t i = 0; i < c.rgb.size(); ++i) c.rgb[i] = static_cast<uint8_t>(i * 40);
  WriteColorPng((dir / "c.png").string(), c);
  EXPECT_EQ(ReadColorPng((dir / "c.png").string()).rgb, c.rgb);
  EXPECT_THROW(ReadDepthPng((dir / "c.png").string()), std::runtime_error);  // 8-bit RGB
  EXPECT_THROW(ReadDepthPng((dir / "missing.png").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(DepthFormat, RawKinectDisparityBecomesMillimetresByTheObstaclePapersFormula) {
  DepthImage d;
  d.Resize(7, 1);
  d.mm = {0, 600, 1000, 1083, 1084, 1500, 2047};
  DisparityToMillimetres(d);
  // z = 1 / (-0.0030711016 d + 3.3309495161) m.
  EXPECT_EQ(d.mm[0], 300) << "the nearest a Kinect v1 reads";
  EXPECT_EQ(d.mm[1], 672);
  EXPECT_EQ(d.mm[2], 3848);
  EXPECT_EQ(d.mm[3], 0) << "202 m: past what millimetres in 16 bits hold";
  EXPECT_EQ(d.mm[4], 0) << "at the formula's pole";
  EXPECT_EQ(d.mm[5], 0) << "past it";
  EXPECT_EQ(d.mm[6], 0) << "2047: no reading";
  EXPECT_EQ(DepthFormatFromName("disparity11"), DepthFormat::kDisparity11);
  EXPECT_THROW(DepthFormatFromName("mm"), std::invalid_argument);
}

TEST(ImageIo, ReadsTheRealFrames) {
  const std::string root = WAYFIND_SHARED_DIR "/data/real/";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no ../shared beside the checkout";
  const DepthImage d = ReadDepthPng(root + "cape_tunnel/depth_0.png");
  EXPECT_EQ(d.width, 640);
  EXPECT_EQ(d.height, 480);
  size_t valid = 0;
  for (auto v : d.mm) valid += v > 0;
  EXPECT_GT(valid, d.mm.size() * 8 / 10);  // README: 85% valid
}

std::vector<uint8_t> AnglePacket(double r, double p, double y) {
  const int16_t w[4] = {static_cast<int16_t>(std::lround(r / 180 * 32768)),
                        static_cast<int16_t>(std::lround(p / 180 * 32768)),
                        static_cast<int16_t>(std::lround(y / 180 * 32768)), 2500};
  return EncodeJy901Packet(0x53, w);
}

TEST(Jy901, DecodesAnglesAccelAndRate) {
  Jy901Parser parser;
  std::vector<uint8_t> bytes;
  const int16_t acc[4] = {0, 0, 2048, 0};  // 1 g on z
  const int16_t gyr[4] = {1638, 0, 0, 0};  // 100 deg/s about x
  for (auto b : EncodeJy901Packet(0x51, acc)) bytes.push_back(b);
  for (auto b : EncodeJy901Packet(0x52, gyr)) bytes.push_back(b);
  for (auto b : AnglePacket(10.0, -20.0, 170.0)) bytes.push_back(b);
  std::vector<ImuSample> out;
  parser.Feed(bytes, 42, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].stamp_ns, 42);
  EXPECT_NEAR(out[0].accel_mps2.z(), 9.80665, 1e-3);
  EXPECT_NEAR(out[0].gyro_radps.x() * 180 / M_PI, 100.0, 0.1);
  ASSERT_TRUE(out[0].rpy_rad.has_value());
  EXPECT_NEAR((*out[0].rpy_rad)[0] * 180 / M_PI, 10.0, 0.01);
  EXPECT_NEAR((*out[0].rpy_rad)[1] * 180 / M_PI, -20.0, 0.01);
  EXPECT_NEAR((*out[0].rpy_rad)[2] * 180 / M_PI, 170.0, 0.01);
}

TEST(Jy901, ResynchronisesAfterGarbageAndDropsBadChecksums) {
  Jy901Parser parser;
  std::vector<uint8_t> bytes = {0x00, 0x55, 0x13, 0x55};  // garbage, with false headers
  auto good = AnglePacket(1, 2, 3);
  auto bad = AnglePacket(4, 5, 6);
  bad[10] ^= 0xff;
  bytes.insert(bytes.end(), bad.begin(), bad.end());
  bytes.insert(bytes.end(), good.begin(), good.end());
  std::vector<ImuSample> out;
  // Feed one byte at a time: the parser keeps its state across calls.
  for (auto b : bytes) parser.Feed(std::span<const uint8_t>(&b, 1), 0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR((*out[0].rpy_rad)[2] * 180 / M_PI, 3.0, 0.01);
  EXPECT_GE(parser.checksum_errors(), 1u);
}

TEST(Jy901, RandomisedInputNeverYieldsAnAngleOutOfRange) {
  std::mt19937_64 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255), len(1, 64), kind(0, 3);
  Jy901Parser parser;
  std::vector<ImuSample> out;
  size_t samples = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> chunk;
    if (kind(rng) == 0) {
      const int16_t w[4] = {static_cast<int16_t>(byte(rng) << 8 | byte(rng)),
                            static_cast<int16_t>(byte(rng) << 8 | byte(rng)),
                            static_cast<int16_t>(byte(rng) << 8 | byte(rng)), 0};
      chunk = EncodeJy901Packet(static_cast<uint8_t>(0x51 + byte(rng) % 3), w);
    } else {
      chunk.resize(len(rng));
      for (auto& b : chunk) b = static_cast<uint8_t>(byte(rng) < 40 ? 0x55 : byte(rng));
    }
    parser.Feed(chunk, i, out);
    for (const auto& s : out) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_GE((*s.rpy_rad)[k], -M_PI);
        ASSERT_LE((*s.rpy_rad)[k], M_PI);
      }
    }
    samples += out.size();
    out.clear();
  }
  EXPECT_GT(samples, 1000u);
}

}  // namespace
}  // namespace wayfind::sensors
