// RunDriver (app/run/run_driver.hpp): open a run, step it through its output schedule, close it.
#include "app/run/run_driver.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/run/folder_lock.hpp"
#include "app/run/movie.hpp"
#include "app/run/run_output.hpp"
#include "render/plots.hpp"
#include "solver/base/file_io.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_write.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

int exitCode(RunStatus s) {
  switch (s) {
    case RunStatus::Complete: return kExitOk;
    case RunStatus::Interrupted: return kExitInterrupted;
    case RunStatus::Diverged: return kExitNumerical;
    case RunStatus::BadInput: return kExitBadInput;
    case RunStatus::Failed: return kExitFailure;
  }
  return kExitFailure;
}

void printErrors(const std::vector<SceneError>& errors, const std::string& prefix) {
  const std::size_t shown = std::min(errors.size(), kMaxErrorsShown);
  for (std::size_t i = 0; i < shown; ++i)
    std::fprintf(stderr, "%s%s\n", prefix.c_str(), errors[i].format().c_str());
  if (errors.size() > shown)
    std::fprintf(stderr, "%s... and %zu more\n", prefix.c_str(), errors.size() - shown);
}

namespace {

// A parsed scene and its checker's errors together; "N errors in SOURCE" when there are any.
std::optional<SceneSpec> checked(ParseResult r, const std::string& source,
                                 std::vector<SceneError>& errors, std::string& message) {
  errors = r.errors;
  if (r.spec) {
    auto more = checkScene(*r.spec);
    errors.insert(errors.end(), more.begin(), more.end());
  }
  if (errors.empty()) return r.spec;
  message = std::to_string(errors.size()) + " error" + (errors.size() == 1 ? "" : "s") + " in " +
            source;
  return std::nullopt;
}

// The index of the first output row after time t: rows are at k * interval, k = 0, 1, ...
// Computed, then corrected by at most a row each way for rounding; checkScene bounds the rows
// and a restart's t by the end time, so t / interval is at most kMaxRows.
std::uint64_t nextRow(double t, double interval) {
  const double q = std::floor(t / interval);
  std::uint64_t k = q > 0 ? std::uint64_t(std::min(q, 1e15)) + 1 : 1;
  while (k > 1 && double(k - 1) * interval > t) --k;
  while (double(k) * interval <= t) ++k;
  return k;
}

// After the files are closed: the plots of the per-cell diagnostics and the movie, as the scene
// asks; what was written goes to `notes`. With `strict` (a run that completed) an error throws,
// otherwise it becomes a note.
void plotsAndMovie(const fs::path& out, const SceneSpec& spec, bool strict,
                   std::vector<std::string>& notes) {
  try {
    if (spec.plots && !spec.cells.empty()) {
      for (const std::string& note : render::writeRunPlots({out}, out)) notes.push_back(note);
      notes.push_back("plots in " + (out / "plots").string());
    }
    if (spec.render_movie) notes.push_back("movie " + encodeMovie(out, spec.render_fps).string());
  } catch (const std::exception& e) {
    if (strict) throw;
    notes.push_back(e.what());
  }
}

}  // namespace

std::optional<SceneSpec> loadScene(const std::string& path,
                                   const std::vector<std::string>& overrides) {
  std::vector<SceneError> errors;
  std::string message;
  auto spec = checked(parseSceneFile(path, overrides), path, errors, message);
  printErrors(errors);
  if (!spec) std::fprintf(stderr, "rbcflow: %s\n", message.c_str());
  return spec;
}

// The output schedule: row k of the diagnostics is at t = k * interval, every frame_every-th row
// is also a frame; a checkpoint every checkpoint_interval steps and every checkpoint_seconds of
// wall time (the clock read every 64 steps).
struct RunDriver::Schedule {
  double interval = 0;
  std::uint64_t k = 0;          // the next row
  std::uint64_t first_row = 0;  // the first row this run writes (a restart at a row writes it again)
  std::uint64_t every_row = 1;  // rows per frame
  std::uint64_t every_step = 0; // steps per checkpoint (0: none by steps)
  std::uint64_t fingerprint = 0;
  std::uint64_t last_row_step = ~std::uint64_t{0};
};

RunDriver::~RunDriver() = default;

const std::string& RunDriver::tookOverLockOf() const { return lock_->tookOverFrom(); }

std::unique_ptr<RunDriver> RunDriver::open(const RunRequest& o, RunResult& error) {
  error = RunResult{};
  error.status = RunStatus::BadInput;
  auto fail = [&](RunStatus status, std::string message) {
    error.status = status;
    error.message = std::move(message);
    return nullptr;
  };
  std::unique_ptr<RunDriver> run(new RunDriver);
  try {
    // The scene: from its file, or the one stored in the checkpoint being restarted.
    std::optional<Checkpoint> ckpt;
    std::optional<SceneSpec> spec;
    if (!o.restart.empty()) {
      try {
        ckpt = readCheckpoint(o.restart);
      } catch (const std::exception& e) {
        return fail(RunStatus::BadInput, e.what());
      }
      spec = checked(parseSceneString(ckpt->scene, o.restart + " [scene]", o.overrides), o.restart,
                     error.errors, error.message);
    } else {
      spec = checked(parseSceneFile(o.scene, o.overrides), o.scene, error.errors, error.message);
    }
    if (!spec) return nullptr;
    // --dx: the same scene at another spacing, its membranes rescaled with it (atResolution).
    if (o.dx > 0) {
      spec = atResolution(*spec, o.dx);
      error.errors = checkScene(*spec);
      char prefix[64];
      std::snprintf(prefix, sizeof prefix, "--dx %g: ", o.dx);
      error.errors_prefix = prefix;
      if (!error.errors.empty()) return nullptr;
    }
    if (o.frames || o.movie) spec->render_frames = true;
    if (o.movie) spec->render_movie = true;
    if (o.threads > 0) omp_set_num_threads(o.threads);

    // Output folder (a restart continues the checkpoint's folder) and the resolved scene.
    const fs::path out = !o.out.empty()      ? o.out
                         : !o.restart.empty() ? fs::absolute(o.restart).parent_path()
                                              : fs::path("out") / fs::path(o.scene).stem();
    error.out = out;
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec)
      return fail(RunStatus::Failed,
                  out.string() + ": cannot create output folder (" + ec.message() + ")");
    // One writer per folder, before anything in it is read or written.
    try {
      run->lock_ = FolderLock::take(out, "run");
    } catch (const FolderLock::Held& e) {
      return fail(RunStatus::BadInput, e.what());
    }
    const std::string resolved = writeSceneToml(*spec);

    // A run folder belongs to its run: a new run, or a restart of another run, does not replace
    // what a folder holds unless told to.
    const std::string run_id = ckpt && !ckpt->run_id.empty() ? ckpt->run_id : newRunId();
    if (const auto existing = folderRunId(out);
        existing && o.existing == RunRequest::Existing::Refuse) {
      const bool own = ckpt && *existing == ckpt->run_id;
      if (!own) {
        auto id = [](const std::string& s) { return s.empty() ? std::string("(written before run ids)") : s; };
        return fail(RunStatus::BadInput,
                    out.string() + " holds the output of run " + id(*existing) + "; this is " +
                        (ckpt ? "a restart of run " + id(ckpt->run_id) : "the new run " + run_id) +
                        ". Use another --out, or --overwrite to replace it");
      }
    }

    auto sim = std::make_unique<Simulation>(*spec);
    std::optional<RunOutput::Resume> resume;
    if (ckpt) {
      try {
        restoreCheckpoint(*sim, *ckpt, o.restart);
      } catch (const std::exception& e) {
        return fail(RunStatus::BadInput, e.what());
      }
      // A restart runs forward: an end before the checkpoint's time has nothing to run.
      if (spec->end_time < sim->time()) {
        char b[512];
        std::snprintf(b, sizeof b, "%s: time.end = %g s is before the checkpoint's t = %g s; "
                      "--set time.end=... to a later time to run it further", o.restart.c_str(),
                      spec->end_time, sim->time());
        return fail(RunStatus::BadInput, b);
      }
    }
    // Row k of the diagnostics is at t = k * interval. A restart at an output time writes that
    // row again, from the restored state. That is also a run's last row, written at time.end,
    // which k * interval may miss by a rounding error (a run continued to a later end from its
    // final checkpoint).
    auto schedule = std::make_unique<Schedule>();
    schedule->interval = spec->output_interval > 0 ? spec->output_interval : spec->end_time;
    const double t0 = sim->time();
    schedule->k = nextRow(t0 * (1 + 1e-12), schedule->interval);
    const bool at_row = std::abs(double(schedule->k - 1) * schedule->interval - t0) <= 1e-12 * t0;
    schedule->first_row = ckpt && !at_row ? schedule->k : schedule->k - 1;
    schedule->every_row = std::uint64_t(spec->frame_every);
    schedule->every_step = std::uint64_t(spec->checkpoint_interval);
    schedule->fingerprint = sceneFingerprint(resolved);
    if (ckpt)
      resume = RunOutput::Resume{
          sim->stepCount(), sim->time(),
          std::size_t((schedule->first_row + schedule->every_row - 1) / schedule->every_row)};
    run->output_ = std::make_unique<RunOutput>(out, *spec, resolved, resume, run_id);
    // Only now that the folder is known to be this scene's: a state file from an earlier failed
    // run would look like this run's, and the resolved scene is this run's.
    if (o.restart.empty() || !fs::equivalent(o.restart, out / "last_good.h5", ec))
      fs::remove(out / "last_good.h5", ec);
    writeTextAtomically(out / "scene.resolved.toml", "# Run " + run_id + "\n" + resolved);

    run->spec_ = *spec;
    run->out_ = out;
    run->restarted_ = ckpt.has_value();
    run->resolved_ = resolved;
    run->run_id_ = run_id;
    run->checkpoint_seconds_ = o.checkpoint_seconds;
    run->sim_ = std::move(sim);
    run->schedule_ = std::move(schedule);
  } catch (const std::exception& e) {
    return fail(RunStatus::Failed, e.what());
  }
  return run;
}

RunResult RunDriver::ended(RunStatus status) {
  RunResult r;
  r.status = status;
  r.out = out_;
  r.steps = sim_->stepCount();
  r.t = sim_->time();
  r.global = sim_->diagnostics();
  r.cells = sim_->cellDiagnostics();
  return r;
}

RunResult RunDriver::advance(const std::atomic<bool>& stop, const OnStep& on_step) {
  Simulation& sim = *sim_;
  RunOutput& output = *output_;
  Schedule& s = *schedule_;
  try {
    auto emit = [&](std::uint64_t k) {
      if (sim.stepCount() == s.last_row_step) return;  // a failure on an output step must not repeat it
      s.last_row_step = sim.stepCount();
      if (k % s.every_row == 0) output.frame(takeSnapshot(sim, s.fingerprint));
      else output.row(sim.diagnostics(), sim.cellDiagnostics());
    };
    if (s.first_row < s.k) emit(s.first_row);

    // Step to each output time; a stop request ends the run between steps with every file
    // closed and valid. A later restart from any checkpoint is bitwise.
    using Clock = std::chrono::steady_clock;
    Clock::time_point last_checkpoint = Clock::now();
    bool ok = true;
    while (sim.time() < spec_.end_time && ok && !stop) {
      // The last row is at the end time, also when k * interval misses it by a rounding error.
      const double t_k = double(s.k) * s.interval;
      const double t_out = t_k >= spec_.end_time * (1 - 1e-12) ? spec_.end_time : t_k;
      while (sim.time() < t_out && !stop) {
        if (!(ok = sim.stepToward(t_out))) break;
        if (s.every_step > 0 && sim.stepCount() % s.every_step == 0)
          output.checkpoint(makeCheckpoint(sim, resolved_, "periodic"));
        if (on_step) on_step(sim.time(), sim.stepCount());
        if ((sim.stepCount() & 63) == 0 && checkpoint_seconds_ > 0) {
          const Clock::time_point now = Clock::now();
          if (std::chrono::duration<double>(now - last_checkpoint).count() >= checkpoint_seconds_) {
            output.checkpoint(makeCheckpoint(sim, resolved_, "periodic"));
            last_checkpoint = now;
          }
        }
      }
      if (sim.time() >= t_out) emit(s.k++);
    }

    // How the run ended; the last state is a checkpoint in every case.
    if (!ok) {
      const Failure& f = *sim.failure();
      emit(s.k);
      output.checkpoint({resolved_, "diverged: " + f.message(), sim.lastGood(), sim.particles().kind,
                         run_id_},
                        "last_good.h5");
      output.close("diverged: " + f.message());
      RunResult r = ended(RunStatus::Diverged);
      r.failure = f;
      r.message = f.message();
      r.last_good_step = sim.lastGood().step;
      r.last_good_t = sim.lastGood().t;
      plotsAndMovie(out_, spec_, false, r.notes);
      return r;
    }
    if (stop) {
      emit(s.k);
      output.checkpoint(makeCheckpoint(sim, resolved_, "interrupted"));
      output.close("interrupted at t = " + std::to_string(sim.time()) + " s");
      RunResult r = ended(RunStatus::Interrupted);
      plotsAndMovie(out_, spec_, false, r.notes);
      return r;
    }
    output.checkpoint(makeCheckpoint(sim, resolved_, "final"));
    output.close("complete");
    RunResult r = ended(RunStatus::Complete);
    if (!output.glDescription().empty())
      r.notes.push_back("frames drawn with OpenGL " + output.glDescription());
    // The run is complete and its files closed; plots or a movie the scene asked for and that
    // cannot be made fail the run, with the notes so far.
    try {
      plotsAndMovie(out_, spec_, true, r.notes);
    } catch (const std::exception& e) {
      r.status = RunStatus::Failed;
      r.message = e.what();
    }
    return r;
  } catch (const std::exception& e) {
    RunResult r = ended(RunStatus::Failed);
    r.message = e.what();
    return r;
  }
}

}  // namespace rbcflow::app
