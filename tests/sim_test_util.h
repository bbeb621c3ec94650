// Helpers shared by the simulator tests.
#pragma once

#include <string>

#include "wayfind/scenes/scene.h"

namespace wayfind::testing {

inline scenes::Scene SceneFromYaml(const std::string& yaml) {
  return scenes::LoadSceneFromString(yaml, "test.yaml", ".");
}

/// A large wall whose front face is the plane x = distance (facing -x), floor-less.
inline scenes::Scene WallAt(double distance) {
  return SceneFromYaml("elements:\n  - type: wall\n    position: [" +
                       std::to_string(distance + 0.05) +
                       ", -20, -10]\n    yaw_deg: 90\n    length: 40\n    height: 40\n"
                       "    thickness: 0.1\n");
}

}  // namespace wayfind::testing
