#include <gtest/gtest.h>

#include <cmath>

#include "wayfind/stack/preprocess.h"

namespace wayfind::stack {
namespace {

TEST(Preprocess, PlaneAtKnownDistanceBackProjects) {
  sensors::Intrinsics k = sensors::Intrinsics::KinectV1();
  sensors::DepthImage d;
  d.Resize(k.width, k.height);
  for (auto& v : d.mm) v = 2000;
  d.at(10, 10) = 0;    // no reading
  d.at(20, 10) = 100;  // too near
  OrganizedCloud cloud;
  DepthToCloud(d, k, {}, cloud);
  EXPECT_EQ(cloud.width, 640);
  EXPECT_EQ(cloud.valid, 640 * 480 - 2);
  EXPECT_TRUE(std::isnan(cloud.points_C[10 * 640 + 10].z()));
  const auto& p = cloud.points_C[0];  // top-left pixel: x left (negative), y up (negative)
  EXPECT_NEAR(p.z(), 2.0f, 1e-6);
  EXPECT_NEAR(p.x(), -k.cx * 2.0 / k.fx, 1e-5);
  EXPECT_NEAR(p.y(), -k.cy * 2.0 / k.fy, 1e-5);
}

TEST(Preprocess, DownsampleKeepsGeometry) {
  sensors::Intrinsics k = sensors::Intrinsics::KinectV1();
  sensors::DepthImage d;
  d.Resize(k.width, k.height);
  for (auto& v : d.mm) v = 1500;
  OrganizedCloud full, half;
  DepthToCloud(d, k, {}, full);
  PreprocessParams p;
  p.downsample = 5;
  DepthToCloud(d, k, p, half);
  EXPECT_EQ(half.width, 128);
  EXPECT_EQ(half.height, 96);
  // Cell (u, v) is pixel (5u, 5v) of the full image.
  const auto& a = half.points_C[3 * 128 + 7];
  const auto& b = full.points_C[15 * 640 + 35];
  EXPECT_NEAR((a - b).norm(), 0.0f, 1e-6);
  // And reprojects with the downsampled intrinsics to roughly the same cell.
  const double u = half.intrinsics.fx * a.x() / a.z() + half.intrinsics.cx;
  EXPECT_NEAR(u, 7.0, 0.5);
}

TEST(Preprocess, ADistortedLensIsUndistortedIntoAFlatFloor) {
  // The depth a barrel lens delivers of a floor 1.2 m below a camera pitched 30 deg down:
  // pixel (u, v) sees along its undistorted ray. Back-projected with the lens, every point lies
  // on the floor; taken for a pinhole, the floor bends by centimetres at the edges.
  sensors::Intrinsics k = sensors::Intrinsics::KinectV1();
  k.k1 = -0.28;
  k.k2 = 0.09;
  k.p1 = 0.0012;
  k.p2 = -0.0008;
  const double h = 1.2, pitch = 30 * M_PI / 180;
  // Floor normal in C (y down, z forward), pointing up: n . p = -h on the floor.
  const Eigen::Vector3d n(0, -std::cos(pitch), -std::sin(pitch));
  sensors::DepthImage d;
  d.Resize(k.width, k.height);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector2d r = k.PixelRay(u, v);
      const double dn = n.dot(Eigen::Vector3d(r.x(), r.y(), 1));
      const double z = dn < -0.05 ? -h / dn : 0;  // z = depth, as the camera reports it
      d.at(u, v) = z > 0 && z < 8 ? static_cast<uint16_t>(std::lround(z * 1000)) : 0;
    }
  }
  auto worst_off_floor = [&](const sensors::Intrinsics& kk) {
    OrganizedCloud c;
    DepthToCloud(d, kk, {}, c);
    double worst = 0;
    for (const auto& p : c.points_C) {
      if (std::isfinite(p.z()) && p.z() < 4) {
        worst = std::max(worst, std::abs(n.dot(p.cast<double>()) + h));
      }
    }
    return worst;
  };
  EXPECT_LT(worst_off_floor(k), 0.004) << "within the millimetre quantisation";
  sensors::Intrinsics pinhole = k;
  pinhole.k1 = pinhole.k2 = pinhole.p1 = pinhole.p2 = 0;
  EXPECT_GT(worst_off_floor(pinhole), 0.05);
}

TEST(Preprocess, MismatchedImageIsRejected) {
  sensors::DepthImage d;
  d.Resize(10, 10);
  OrganizedCloud c;
  EXPECT_THROW(DepthToCloud(d, sensors::Intrinsics::KinectV1(), {}, c), std::invalid_argument);
}

}  // namespace
}  // namespace wayfind::stack
