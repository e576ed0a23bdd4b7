// rbcflow sweep: every variation of a study (assets/studies/*.toml), checked or run.
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "solver/study.hpp"

namespace rbcflow::app {

int sweepCommand(const SweepOptions& o) {
  const StudyResult r = parseStudyFile(o.study);
  for (const auto& e : r.errors) std::fprintf(stderr, "%s\n", e.format().c_str());
  if (!r.ok()) return kExitBadInput;

  // Check every variation first, so that a bad one is found before hours of running.
  int bad = 0;
  for (const Variation& v : r.study.variations) {
    std::fprintf(stderr, "%s: ", v.name.c_str());
    if (checkCommand(v.scene, v.overrides) != kExitOk) ++bad;
  }
  if (bad) {
    std::fprintf(stderr, "rbcflow sweep: %d of %zu variations of %s are invalid\n", bad,
                 r.study.variations.size(), o.study.c_str());
    return kExitBadInput;
  }
  if (o.check_only) return kExitOk;

  // Run them one after the other into OUT/<variation name>.
  namespace fs = std::filesystem;
  const fs::path out = o.out.empty() ? fs::path("out") / fs::path(o.study).stem() : fs::path(o.out);
  int worst = kExitOk;
  for (const Variation& v : r.study.variations) {
    std::fprintf(stderr, "rbcflow sweep: %s\n", v.name.c_str());
    RunOptions run;
    run.scene = v.scene;
    run.out = (out / v.name).string();
    run.overrides = v.overrides;
    run.threads = o.threads;
    const int code = runCommand(run);
    if (code == kExitInterrupted) return code;
    if (code != kExitOk) worst = code;
  }
  return worst;
}

}  // namespace rbcflow::app
