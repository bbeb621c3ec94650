// Label ids: the per-pixel classes of recorded label images (docs/labels.md), of the
// simulator's surfaces (scenes::SurfaceClass) and of the stack's report (stack::Label). One
// definition here, since labels are a recorded-data format both sides read and write.
#pragma once

#include <cstdint>

namespace wayfind::sensors {

enum class LabelId : uint8_t {
  kUnknown = 0,  // the stack: no class; the simulator: no surface (background)
  kBackground = 0,
  kFloor = 1,
  kWall = 2,
  kCeiling = 3,
  kRamp = 4,
  kStairTread = 5,
  kStairRiser = 6,
  kObstacle = 7,
  kBump = 8,
  kDoor = 9,    // truth only: door frames (the stack calls them wall)
  kRough = 10,  // truth only: rough ground beside a smooth path (the stack calls it floor)
  kOther = 11,  // the stack only: a plane of no navigational class (a table top, a panel)
};

/// A truth id as the stack's classes see it: door frames are walls, rough ground is floor.
constexpr LabelId AsStackLabel(LabelId truth) {
  return truth == LabelId::kDoor    ? LabelId::kWall
         : truth == LabelId::kRough ? LabelId::kFloor
                                    : truth;
}

}  // namespace wayfind::sensors
