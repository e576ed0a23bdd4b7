// rbcflow run --replicas K as a sweep plan (app/studies/replicas.hpp).
#include "app/studies/replicas.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/run/exit_codes.hpp"
#include "app/run/run_output.hpp"
#include "app/studies/ensemble.hpp"
#include "app/studies/sweep.hpp"
#include "app/studies/sweep_mpi.hpp"
#include "render/plots.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

int runReplicas(const ReplicaOptions& o) {
  std::unique_ptr<SweepTransport> mpi;
  bool coordinator = true;
  if (!transportForPlan(mpi, coordinator)) return kExitBadInput;
  // The scene as every replica sees it, but for its seed.
  SweepJob base;
  base.scene = o.scene;
  base.overrides = o.overrides;
  base.dx = o.dx;
  const std::optional<SceneSpec> spec = prepareSweepJob(base, coordinator, "");
  if (!spec) return kExitBadInput;

  // The plan: replica r is the scene with lattice seed (its own) + r, in OUT/replica_<r>.
  SweepPlan plan;
  plan.out = !o.out.empty() ? fs::path(o.out) : fs::path("out") / fs::path(o.scene).stem();
  const std::string stem = fs::path(o.scene).stem().string();
  plan.studies.push_back({o.scene, stem, std::to_string(o.replicas) + " replicas of " + o.scene, ""});
  for (int r = 0; r < o.replicas; ++r) {
    SweepJob j = base;
    j.study = stem;
    j.variation = "replicas";
    j.replica = r;
    j.overrides.push_back(replicaOverride(spec->lattice_seed, r));
    j.dir = replicaDir(plan.out, r);
    if (!prepareSweepJob(j, coordinator, "replica " + std::to_string(r) + ": ")) return kExitBadInput;
    plan.jobs.push_back(std::move(j));
  }
  // A replica folder holding a run that is not this replica's (another scene, or a run that
  // cannot continue) is replaced only when asked, as rbcflow run does.
  if (coordinator && !o.overwrite)
    for (const SweepJob& j : plan.jobs)
      if (folderRunId(j.dir) && inspectRunFolder(j.dir, j).kind == FolderState::Fresh) {
        std::fprintf(stderr, "rbcflow: %s holds the output of another run; use another --out, or "
                     "--overwrite to replace it\n", j.dir.c_str());
        return kExitBadInput;
      }
  SweepOptions so;
  so.out = plan.out.string();
  so.threads = o.threads;
  const int code = executeSweep(plan, so, mpi.get());
  if (!coordinator || code != kExitOk) return code;

  // The ensemble: the sweep wrote it once every replica was complete; the same summary again
  // here, for the plots and the table.
  try {
    std::vector<fs::path> dirs;
    for (const SweepJob& j : plan.jobs) dirs.push_back(j.dir);
    const Ensemble e = writeEnsembleOf(plan.out, dirs);
    // The mean of the replicas with their range as a band.
    if (spec->plots && !spec->cells.empty()) {
      try {
        render::writeDiagnosticsPlots(
            {ensembleMean(e, "mean of " + std::to_string(e.replicas()))}, plan.out);
        std::fprintf(stderr, "rbcflow: plots in %s\n", (plan.out / "plots").c_str());
      } catch (const std::exception& ex) {
        std::fprintf(stderr, "rbcflow: %s\n", ex.what());
      }
    }
    std::fprintf(stderr, "\n  %zu replicas at t = %g ms: mean [min, max]\n  cell  role        "
                 "DI                          u [mm/s]\n", e.replicas(), e.t.empty() ? 0.0 : e.t.back());
    for (std::size_t c = 0; c < e.cells.size() && !e.t.empty(); ++c) {
      const Ensemble::Cell& cell = e.cells[c];
      std::fprintf(stderr, "  %4zu  %-9s %7.4f [%7.4f, %7.4f] %9.4f [%9.4f, %9.4f]\n", c,
                   cell.role.c_str(), cell.di.mean.back(), cell.di.min.back(), cell.di.max.back(),
                   cell.velocity_x.mean.back(), cell.velocity_x.min.back(),
                   cell.velocity_x.max.back());
    }
    std::fprintf(stderr, "rbcflow: ensemble of %zu replicas in %s\n", e.replicas(),
                 (plan.out / "ensemble.h5").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace rbcflow::app
