// The resolved scene: every key of the parameter table with its value (defaults filled in), as
// TOML that re-parses to the same SceneSpec bit for bit. Written beside every output so that a run
// can be repeated exactly.
#pragma once

#include <string>

#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

// One [section] per table section in table order, one "key = value  # [unit] doc" line per key;
// numbers in their shortest round-trip form (1e-06, never 9.9999999999999995e-07).
std::string writeSceneToml(const SceneSpec& s);

}  // namespace rbcflow
