// rbcflow sweep: the variations of one or several studies as a list of runs (jobs), handed out
// to workers: one in this process without MPI, one per rank under mpirun (rank 0 also hands them
// out, longest expected first, to whichever rank is free). A run folder's own files say whether
// its run is complete, failed or can continue from its checkpoint, so a sweep that is killed and
// started again continues where it stopped; DIR/sweep.json records every variation.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

struct SweepOptions {
  std::vector<std::string> studies;
  std::string out;  // empty: out/<study stem> for one study, out/sweep for several
  bool check_only = false;
  bool retry_failed = false;             // run failed variations again, from the start
  int threads = 0;                       // OpenMP threads per run; 0: all cores
  std::vector<std::string> overrides;    // --set, after every variation's own
  double dx = 0;                         // > 0: every run at this spacing (atResolution) [m]
  double checkpoint_seconds = 60;        // wall seconds between a run's checkpoints
  double rank_timeout = 600;             // a rank silent this long is lost; its run goes on elsewhere
};

// One run of the sweep.
struct SweepJob {
  std::string study;      // the study file's stem
  std::string variation;  // its name
  std::string scene;      // scene file
  std::vector<std::string> overrides;
  double dx = 0;
  std::filesystem::path dir;  // run folder: DIR/<study>/<variation>[/replica_<r>]
  std::string resolved;       // the resolved scene, less its source comment: what the folder
                              // must hold (sceneIdentity)
  double end_time = 0;        // the resolved scene's time.end [s]
  double cost = 0;            // expected particle-steps (fluid lattice x end time / dt: the
                              // fixed step, or the limit at rest)
  int same_as = -1;           // an earlier job with the same resolved scene: its folder is shared
  int replica = -1;           // its index among its variation's replicas (DIR/<study>/
                              // <variation>/replica_<r>, ensemble.h5 beside them); -1: one run
  // "l2_5", or "l2_5/replica_2" for a replica: what messages and the progress line call it.
  std::string label() const {
    return replica < 0 ? variation : variation + "/replica_" + std::to_string(replica);
  }
};

struct SweepStudy {
  std::string file, stem, title, findings;
};

struct SweepPlan {
  std::filesystem::path out;
  std::vector<SweepStudy> studies;
  std::vector<SweepJob> jobs;
};

// Parse and check job j's scene (its file, overrides and dx), and set its resolved scene and
// expected cost. Errors are printed with `prefix` when `print`; empty optional on bad input.
std::optional<SceneSpec> prepareSweepJob(SweepJob& j, bool print, const std::string& prefix);

// Parse the studies and check every variation (errors printed when `print`, file:line: key:
// reason); the same plan on every rank. Empty optional on bad input.
std::optional<SweepPlan> planSweep(const SweepOptions& o, bool print = true);

// What a run folder holds for `resolved` (a SweepJob's).
// Extendable: a complete run of the job's scene up to an earlier time.end (a study that now
// runs longer), which continues from its final checkpoint.
struct FolderState {
  enum Kind { Fresh, Complete, Failed, Resumable, Extendable } kind = Fresh;
  std::string status;  // the diagnostics' status, or the checkpoint's
  std::uint64_t step = 0;
  double t = 0;
};
FolderState inspectRunFolder(const std::filesystem::path& dir, const SweepJob& job);

// Run one job to its end: from its checkpoint when the folder holds one of its scene, else from
// the start (always from the start with `fresh`). Returns its record for sweep.json: status
// (complete, failed, interrupted), cause, start, wall_seconds, steps, t, cells.
nlohmann::json runSweepJob(const SweepJob& job, const SweepOptions& o, bool fresh,
                           const std::atomic<bool>& stop,
                           const std::function<void(double fraction)>& on_progress);

// The end-of-run numbers of a run folder: steps, t, status and one object per cell (role, di,
// velocity_x, centroid_x, next_distance, dp, area_drift) from its diagnostics' last row.
nlohmann::json summariseRunFolder(const std::filesystem::path& dir);

int sweepCommand(const SweepOptions& o);

// Run a plan (planSweep's, or one built by another command such as bench --sensitivity) with the
// coordinator on rank 0 and workers on the others; `mpi` is null outside mpirun. Returns the
// sweep's exit code (0 all complete, 3 some failed, 130 interrupted).
class SweepTransport;
int executeSweep(const SweepPlan& plan, const SweepOptions& o, SweepTransport* mpi);

// For a command that runs a plan of its own (bench --sensitivity and --convergence, run
// --replicas): this process's transport, null outside mpirun, and whether it is rank 0. False,
// with the reason printed, under a launcher this build cannot serve.
bool transportForPlan(std::unique_ptr<SweepTransport>& mpi, bool& coordinator);

}  // namespace rbcflow::app
