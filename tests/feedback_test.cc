#include <gtest/gtest.h>

#include <limits>

#include "wayfind/feedback/sound_map.h"

namespace wayfind::feedback {
namespace {

TEST(SoundMap, FollowsTableTwoOfTheNaviPaper) {
  EXPECT_EQ(BeepFor(Side::kFront, 0.2)->frequency_hz, 1500);
  EXPECT_EQ(BeepFor(Side::kFront, 0.5)->frequency_hz, 700);
  EXPECT_EQ(BeepFor(Side::kLeft, 1.2)->frequency_hz, 650);
  EXPECT_EQ(BeepFor(Side::kRight, 1.7)->frequency_hz, 600);
  EXPECT_EQ(BeepFor(Side::kFront, 2.2)->frequency_hz, 550);
  EXPECT_EQ(BeepFor(Side::kFront, 2.7)->frequency_hz, 500);
  EXPECT_EQ(BeepFor(Side::kFront, 3.2)->frequency_hz, 450);
  EXPECT_FALSE(BeepFor(Side::kFront, 3.6).has_value());
  EXPECT_EQ(BeepFor(Side::kLeft, 1.0)->ear, Ear::kLeft);
  EXPECT_EQ(BeepFor(Side::kRight, 1.0)->ear, Ear::kRight);
  EXPECT_EQ(BeepFor(Side::kFront, 1.0)->ear, Ear::kBoth);
  EXPECT_FALSE(BeepFor(Side::kFront, -1).has_value());
  EXPECT_FALSE(BeepFor(Side::kFront, std::numeric_limits<double>::quiet_NaN()).has_value());
}

}  // namespace
}  // namespace wayfind::feedback
