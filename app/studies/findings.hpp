// The paper's findings (docs/model.md §5, paper §3), each checked against a study's runs: the
// claim, the numbers that decide it, the rule, and pass / fail / not run. Checks identify each
// run by its scene (number of cells, initial gap, K_b, r_c, area ratio), never by its name.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "render/plots.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

// One run of a study as the report reads it.
struct StudyRun {
  std::string variation;
  std::string status;                          // complete, failed, ... (sweep.json)
  std::string cause;                           // why a failed run stopped (sweep.json)
  double t_stop = NAN;                         // where its record stops, simulated [s]
  std::optional<SceneSpec> spec;               // its scene.resolved.toml
  std::optional<render::RunDiagnostics> diag;  // its diagnostics.h5 (t in ms)
  bool usable() const { return status == "complete" && spec && diag && !diag->t.empty(); }
};

struct Finding {
  enum class Verdict { Pass, Fail, NotRun, WithinSpread };
  std::string id;       // "§3.3 a"
  std::string claim;    // the paper's statement
  std::string numbers;  // the values that decide it
  std::string rule;     // how they decide it, and the tolerance with its reason
  Verdict verdict = Verdict::NotRun;
};
const char* verdictName(Finding::Verdict v);  // "pass", "fail", "not run", "within spread"
std::string formatf(const char* format, double v);  // one number, printf-style

// Every finding of `section` (a study's `findings` key: validation, 3.2, 3.3, 3.4-leading,
// 3.4-trailing, 3.5-leading, 3.5-trailing, 3.6), checked on `runs`. A finding whose runs are
// missing, incomplete or too short is "not run", with the reason in `numbers`; in the shear
// validation, whose question is whether the model reaches a steady angle at all, a run that
// failed fails its finding, with the strain it reached and its cause.
std::vector<Finding> checkFindings(const std::string& section, const std::vector<StudyRun>& runs);

// The same with replicas: `mean` holds each variation's ensemble mean (or its one run), and
// replica set r holds replica r of every replicated variation (the one run of the others). A
// finding's verdict on the mean stands only when every replica set gives the same verdict: its
// margin is then larger than the run-to-run spread. Otherwise it is "within spread", and the
// numbers name the replica sets that disagree. With no replica sets this is checkFindings(mean).
std::vector<Finding> checkFindingsWithReplicas(const std::string& section,
                                               const std::vector<StudyRun>& mean,
                                               const std::vector<std::vector<StudyRun>>& replica_sets);

}  // namespace rbcflow::app
