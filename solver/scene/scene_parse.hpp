// Scene parsing: TOML text -> typed SceneSpec, driven by the parameter table (scene_params).
// Every problem is collected as a SceneError (unknown keys with a "did you mean", wrong types,
// out-of-range values, missing required keys); nothing is printed. The semantic checks that need
// the whole scene (scene_check) run afterwards, on a spec that parsed cleanly.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

struct ParseResult {
  std::optional<SceneSpec> spec;   // set only when there are no errors
  std::vector<SceneError> errors;  // file errors in line order, then --set and missing keys
  bool ok() const { return spec.has_value() && errors.empty(); }
};

// Parse a scene file. `overrides` are "key.path=value" strings (rbcflow run --set): the value is
// read as a TOML value (1e-3, true, [1, 0], "wall"), or as a string when it is not valid TOML
// (wall). They replace or add keys, creating sections as needed, before any value is checked.
ParseResult parseSceneFile(const std::string& path, const std::vector<std::string>& overrides = {});

// The same for scene text already in memory; `source_name` is used as the file in errors and
// as spec.source_file.
ParseResult parseSceneString(const std::string& text, const std::string& source_name,
                             const std::vector<std::string>& overrides = {});

}  // namespace rbcflow
