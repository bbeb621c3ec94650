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

TEST(Preprocess, MismatchedImageIsRejected) {
  sensors::DepthImage d;
  d.Resize(10, 10);
  OrganizedCloud c;
  EXPECT_THROW(DepthToCloud(d, sensors::Intrinsics::KinectV1(), {}, c), std::invalid_argument);
}

}  // namespace
}  // namespace wayfind::stack
