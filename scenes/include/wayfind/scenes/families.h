// Procedural scene families: scene and scenario files drawn from a seeded generator, for
// measuring the stack on places it was never tuned on.
//
// Every scene is built along the world frame W's +x (REP-103: x forward, y left, z up,
// metres) from segments (corridors, halls, stairs, ramps, drop-offs, junctions, doorways,
// clutter); the walker starts near x = 0.5 and its waypoints avoid every obstacle and hole.
// The i-th sequence of a family depends only on (family, seed, i): one family, seed and count
// always give the same bytes, and a larger count only appends sequences.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace wayfind::scenes {

struct GeneratedSequence {
  std::string name;  // "<family>_s<seed>_<index>", also the scenario's name
  std::string family;
  std::string scene_yaml;     // a scene file
  std::string scenario_yaml;  // a scenario naming the scene as "scenes/<name>.yaml"
  std::string summary;        // one line: what was drawn
};

/// stairs, ramps, dropoffs, clutter, junctions, mixed.
const std::vector<std::string>& FamilyNames();

/// The `index`-th sequence of `family` for `seed`. Throws std::invalid_argument for an
/// unknown family.
GeneratedSequence GenerateSequence(std::string_view family, uint64_t seed, int index);

}  // namespace wayfind::scenes
