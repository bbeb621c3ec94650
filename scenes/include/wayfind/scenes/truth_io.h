// truth.json, the analytic truth of a scene as a dataset holds it: written by `wayfind
// dataset`, read by `wayfind eval`. One schema, both directions here. Points and directions
// in the scene's world frame W (x forward, y left, z up; REP-103), metres.
#pragma once

#include <string>

#include "wayfind/scenes/scene.h"

namespace wayfind::scenes {

/// The JSON text of `truth` (two-space indented, newline-terminated), with the scene's people
/// under "people" (path, speed, start, mode, size: where each is at any time follows).
std::string TruthJsonText(const std::string& scene_name, const SceneTruth& truth,
                          const std::vector<Mover>& people = {});
/// Reads a truth.json; throws std::runtime_error naming the file and the bad field. The people
/// go to `people` when given.
SceneTruth ReadTruthJson(const std::string& path, std::vector<Mover>* people = nullptr);

}  // namespace wayfind::scenes
