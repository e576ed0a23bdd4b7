// RunDriver: one run of a scene (or of a checkpoint) into its output folder, the one way every
// caller runs the solver: `rbcflow run`, the sweep's workers, the sensitivity bench. It opens the
// run (scene, folder, policy for a folder that holds another run), advances it to its end or to
// a stop request, and returns a typed result; it prints nothing, the caller says what it wants.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/run/exit_codes.hpp"
#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_spec.hpp"
#include "solver/step/simulation.hpp"

namespace rbcflow::app {

// How a run ended, or why it could not start.
enum class RunStatus {
  Complete,     // reached time.end
  Interrupted,  // stopped on request between two steps, files closed, checkpoint written
  Diverged,     // the health watchdog stopped it; last good state in last_good.h5
  BadInput,     // the scene, the checkpoint, the folder or an option is wrong (nothing ran)
  Failed,       // an I/O or other runtime error
};
// The process exit code of each status (app/run/exit_codes.hpp).
int exitCode(RunStatus s);

struct RunRequest {
  std::string scene;    // scene file; empty with `restart`
  std::string restart;  // checkpoint to continue from (its scene is used)
  std::vector<std::string> overrides;  // --set, after the scene's (or the checkpoint's) own
  std::filesystem::path out;  // empty: out/<scene file stem>, or the checkpoint's folder
  double dx = 0;              // > 0: the scene at this spacing, cells rescaled (atResolution) [m]
  bool frames = false;        // render PNG frames (render.frames)
  bool movie = false;         // and encode movie.mp4 (render.movie)
  double checkpoint_seconds = 0;  // > 0: also a checkpoint every this many wall seconds
  int threads = 0;                // > 0: OpenMP threads of the process from now on
  // A folder that holds another run's output: refused (BadInput, naming both runs), or replaced.
  enum class Existing { Refuse, Replace } existing = Existing::Refuse;
};

struct RunResult {
  RunStatus status = RunStatus::Failed;
  std::string message;               // why it failed or could not start, one line
  std::vector<SceneError> errors;    // BadInput: the scene's errors (file, line, key, reason)
  std::string errors_prefix;         // printed before each of them ("--dx 2e-07: ")
  std::filesystem::path out;         // the run folder
  std::optional<Failure> failure;    // Diverged: which cell, which term, when
  std::uint64_t last_good_step = 0;  // Diverged: the state saved in last_good.h5
  double last_good_t = 0;
  std::uint64_t steps = 0;  // step count and time at the end
  double t = 0;
  GlobalDiagnostics global;            // the last diagnostics
  std::vector<CellDiagnostics> cells;  // each cell's, at the end
  std::vector<std::string> notes;      // plots and movie written (or why not), frames' GL backend
};

class RunDriver {
 public:
  // Open the run: parse and check the scene (or read the checkpoint), create the folder, apply
  // the folder policy, build the simulation and open the output files. On bad input or an error
  // it returns null and fills `error`.
  static std::unique_ptr<RunDriver> open(const RunRequest& request, RunResult& error);
  ~RunDriver();

  // Called after every step with the simulated time and the step count.
  using OnStep = std::function<void(double t, std::uint64_t step)>;
  // Step to time.end, writing the output schedule's rows, frames and checkpoints; stops between
  // two steps once `stop` is true. Call once.
  RunResult advance(const std::atomic<bool>& stop, const OnStep& on_step = {});

  const SceneSpec& spec() const { return spec_; }
  const Simulation& simulation() const { return *sim_; }
  const std::filesystem::path& out() const { return out_; }
  bool restarted() const { return restarted_; }
  // The holder of the folder's lock this run took over (a process gone without releasing it),
  // or "".
  const std::string& tookOverLockOf() const;

 private:
  RunDriver() = default;
  struct Schedule;
  RunResult ended(RunStatus status);

  SceneSpec spec_;
  std::filesystem::path out_;
  bool restarted_ = false;
  std::string resolved_, run_id_;
  double checkpoint_seconds_ = 0;
  std::unique_ptr<class FolderLock> lock_;  // held from open() to the driver's end
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<class RunOutput> output_;
  std::unique_ptr<Schedule> schedule_;
};

// The scene errors, at most kMaxErrorsShown of them, then "... and N more", on stderr.
constexpr std::size_t kMaxErrorsShown = 50;
void printErrors(const std::vector<SceneError>& errors, const std::string& prefix = "");

// A scene file with --set overrides, parsed and checked; every error is printed (file, line, key)
// and nothing returned.
std::optional<SceneSpec> loadScene(const std::string& path,
                                   const std::vector<std::string>& overrides);

}  // namespace rbcflow::app
