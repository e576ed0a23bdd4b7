// Small scenes shared by several test files.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::test {

// A small healthy cell (r_c = 1.95 um) in a 10 x 7 um channel between walls at dx = 0.2 um, the
// plasma driven by a body force: fluid, membrane and wall particles all move, and rebuild their
// lists. About 2,000 particles.
inline SceneSpec drivenCell() {
  SceneSpec s;
  s.name = "driven_cell";
  s.dx = 0.2e-6;
  s.length = 10e-6;
  s.height = 7e-6;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.body_force = {2e4, 0};
  s.expected_speed = 0.02;
  s.end_time = 1e-4;
  CellSpec c;
  c.center = {5e-6, 3.5e-6};
  c.radius = 1.95e-6;
  s.cells.push_back(c);
  return s;
}

// A shipped scene (path under assets/) with overrides, at spacing dx with its cells rescaled
// (atResolution), checked like a scene file; a parse or check error fails the calling test.
inline SceneSpec shippedAt(const std::string& scene, const std::vector<std::string>& overrides,
                           double dx) {
  const ParseResult r = parseSceneFile(std::string(RBCFLOW_SOURCE_DIR) + "/assets/" + scene, overrides);
  EXPECT_TRUE(r.errors.empty()) << (r.errors.empty() ? "" : r.errors[0].format());
  const SceneSpec s = atResolution(*r.spec, dx);
  const auto errors = checkScene(s);
  EXPECT_TRUE(errors.empty()) << (errors.empty() ? "" : errors[0].format());
  return s;
}

}  // namespace rbcflow::test
