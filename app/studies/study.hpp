// Studies: one scene plus a list of named variations (scene-key overrides), so that a parameter
// sweep of the paper is one small file instead of many copies of a scene (assets/studies/).
#pragma once

#include <string>
#include <vector>

#include "solver/scene/scene_error.hpp"

namespace rbcflow {

struct Variation {
  std::string name;                    // also the output sub-folder
  std::string scene;                   // scene file, resolved against the study's folder
  std::vector<std::string> overrides;  // key.path=value, as for rbcflow run --set: the study's
                                       // top-level set, then the variation's own
  int replicas = 1;                    // runs that differ only by domain.lattice_seed
};

struct Study {
  std::string title;
  std::string findings;  // which of the paper's findings `rbcflow report` checks ("" none)
  std::vector<Variation> variations;
};

struct StudyResult {
  Study study;
  std::vector<SceneError> errors;
  bool ok() const { return errors.empty(); }
};

// Reads a study file:
//   title = "..."                         (optional)
//   scene = "../scenes/x.toml"            (default scene of every variation)
//   findings = "3.3"                      (optional: the paper's section whose findings
//                                          `rbcflow report` checks: validation, 3.2 ... 3.6)
//   replicas = 4                          (optional, 1 to kMaxReplicas: every variation as K
//                                          runs differing only by domain.lattice_seed)
//   set = ["time.end=7e-4", ...]          (optional: overrides of every variation, before its own)
//   [[variation]]
//   name = "kb_x50"                       (letters, digits, '_', '-', '.')
//   scene = "..."                         (optional, overrides the default)
//   set = ["cells[1].bending_stiffness=2.5e-8", ...]   (optional)
//   replicas = 4                          (optional: this variation's, instead of the study's)
// Errors name the file, line, column and key. Scene errors are not checked here.
StudyResult parseStudyFile(const std::string& path);

// The most replicas of one variation (or of rbcflow run --replicas).
constexpr int kMaxReplicas = 100;

// The values of a study's `findings` key: the paper's sections whose findings the report knows
// (3.2 also checks §3.1: one against two cells).
const std::vector<std::string>& findingsSections();
bool isFindingsSection(const std::string& s);
std::string findingsSectionList();  // "\"validation\", \"3.2\", ..." for messages

}  // namespace rbcflow
