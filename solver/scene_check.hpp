// Semantic checks of a scene: what the parameter table's per-key ranges cannot see, such as
// boundary pairs, the lattice fitting the domain, resolution and the time-step limits. They run
// after parsing and before anything is built; each error points at the offending key through
// SceneSpec::positions and SceneSpec::source_file.
#pragma once

#include <vector>

#include "solver/scene_error.hpp"
#include "solver/scene_spec.hpp"

namespace rbcflow {

// Every problem found; empty when the scene can be built. The per-key ranges of the table are
// checked first (a spec edited in code or by the GUI skipped the parser), and the semantic checks
// run only when those pass.
std::vector<SceneError> checkScene(const SceneSpec& s);

}  // namespace rbcflow
