// rbcflow run / check / keys: scene files in, a run's output folder out.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/commands.hpp"
#include "app/ensemble.hpp"
#include "app/progress.hpp"
#include "app/movie.hpp"
#include "app/run_output.hpp"
#include "render/plots.hpp"
#include "solver/checkpoint.hpp"
#include "solver/derived.hpp"
#include "solver/file_io.hpp"
#include "solver/scene_check.hpp"
#include "solver/scene_parse.hpp"
#include "solver/scene_reference.hpp"
#include "solver/scene_write.hpp"
#include "solver/simulation.hpp"

namespace rbcflow::app {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted.store(true); }

// SIGINT, SIGTERM and SIGHUP stop a run between two steps, files closed; the previous handlers
// come back when the run returns. A caller that owns the signals passes its own stop flag.
struct StopSignals {
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  void (*previous[3])(int) = {};
  bool installed = false;
  explicit StopSignals(bool install) : installed(install) {
    if (!installed) return;
    for (int i = 0; i < 3; ++i) previous[i] = std::signal(kSignals[i], onSigint);
  }
  ~StopSignals() {
    if (installed)
      for (int i = 0; i < 3; ++i) std::signal(kSignals[i], previous[i]);
  }
};

}  // namespace

void printErrors(const std::vector<SceneError>& errors, const std::string& prefix) {
  const std::size_t shown = std::min(errors.size(), kMaxErrorsShown);
  for (std::size_t i = 0; i < shown; ++i)
    std::fprintf(stderr, "%s%s\n", prefix.c_str(), errors[i].format().c_str());
  if (errors.size() > shown)
    std::fprintf(stderr, "%s... and %zu more\n", prefix.c_str(), errors.size() - shown);
}

namespace {

// Check a parsed scene, printing its errors; empty optional on bad input.
std::optional<SceneSpec> checked(ParseResult r, const std::string& source) {
  std::vector<SceneError> errors = r.errors;
  if (r.spec) {
    auto more = checkScene(*r.spec);
    errors.insert(errors.end(), more.begin(), more.end());
  }
  printErrors(errors);
  if (!errors.empty()) {
    std::fprintf(stderr, "rbcflow: %zu error%s in %s\n", errors.size(),
                 errors.size() == 1 ? "" : "s", source.c_str());
    return std::nullopt;
  }
  return r.spec;
}


}  // namespace

std::optional<SceneSpec> loadScene(const std::string& path,
                                   const std::vector<std::string>& overrides) {
  return checked(parseSceneFile(path, overrides), path);
}

namespace {

// The per-cell summary at the end of a run: where each cell is and how it has deformed.
void printCellSummary(const Simulation& sim) {
  const auto cells = sim.cellDiagnostics();
  if (cells.empty()) return;
  std::fprintf(stderr, "\n  cell   x [um]   y [um]      DI   u [m/s]   incl [deg]   area drift   "
               "next [um]\n");
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const CellDiagnostics& d = cells[c];
    std::fprintf(stderr, "  %4zu %8.3f %8.3f %7.4f %9.5f %12.2f %11.2e %11.3f\n", c,
                 d.centroid.x() * 1e6, d.centroid.y() * 1e6, d.di, d.velocity.x(), d.inclination,
                 d.area_drift, d.next_distance * 1e6);
  }
  std::fprintf(stderr, "  leaks: %zu\n\n", sim.diagnostics().leaks);
}

}  // namespace

int checkCommand(const std::string& scene, const std::vector<std::string>& overrides) {
  auto spec = loadScene(scene, overrides);
  if (!spec) return kExitBadInput;
  const Derived d = derive(*spec);
  std::printf("%s: ok  (%d x %d fluid lattice, h = %g m, c0 = %g m/s, dt limit %g s [%s])\n",
              scene.c_str(), d.nx, d.ny, d.h, d.c0, d.limits.smallest(),
              dtLimitName(d.limits.binding()));
  // Every step limit at rest, so that one can see how far the others are from the binding one.
  auto g4 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return std::string(b);
  };
  std::string limits;
  const std::pair<DtLimit, double> all[] = {{DtLimit::Acoustic, d.limits.acoustic},
                                            {DtLimit::Viscous, d.limits.viscous},
                                            {DtLimit::BodyForce, d.limits.body_force},
                                            {DtLimit::Membrane, d.limits.membrane}};
  for (const auto& [which, value] : all)
    if (std::isfinite(value)) limits += std::string(limits.empty() ? "" : ", ") + dtLimitName(which) + " " + g4(value);
  // The membrane's limit binds each of its sub-steps (time.membrane_substeps).
  const int nsub = membraneSubsteps(*spec, d.limits, spec->dt > 0 ? spec->dt : d.limits.smallest());
  if (!spec->cells.empty() && nsub > 1) limits += " (x " + std::to_string(nsub) + " sub-steps)";
  std::printf("  dt limits at rest [s]: %s%s\n", limits.c_str(),
              spec->dt > 0 ? ("; time.dt = " + g4(spec->dt) + " fixed").c_str() : "");
  return kExitOk;
}

int keysCommand() {
  std::cout << sceneReferenceMarkdown();
  return kExitOk;
}

// After the files are closed: the plots of the per-cell diagnostics and the movie, as the scene
// asks. Their errors are reported; `strict` makes them an exception (a run that completed).
void plotsAndMovie(const std::filesystem::path& out, const SceneSpec& spec, bool strict) {
  try {
    if (spec.plots && !spec.cells.empty()) {
      for (const std::string& note : render::writeRunPlots({out}, out))
        std::fprintf(stderr, "rbcflow: %s\n", note.c_str());
      std::fprintf(stderr, "rbcflow: plots in %s\n", (out / "plots").c_str());
    }
    if (spec.render_movie)
      std::fprintf(stderr, "rbcflow: movie %s\n", encodeMovie(out, spec.render_fps).c_str());
  } catch (const std::exception& e) {
    if (strict) throw;
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
  }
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

// rbcflow run --replicas K: replica r is the scene with lattice seed (its own) + r, run into
// OUT/replica_<r> one after the other; then OUT/ensemble.h5, plots of their mean and range in OUT/plots,
// and each cell's spread at the end. A replica that fails or is interrupted ends the command
// with its exit code; the ensemble is written only when all are complete.
int runReplicas(const RunOptions& o) {
  namespace fs = std::filesystem;
  const std::optional<SceneSpec> spec = loadScene(o.scene, o.overrides);
  if (!spec) return kExitBadInput;
  const fs::path out = !o.out.empty() ? fs::path(o.out) : fs::path("out") / fs::path(o.scene).stem();
  std::vector<fs::path> dirs;
  for (int r = 0; r < o.replicas; ++r) {
    RunOptions one = o;
    one.replicas = 1;
    one.out = replicaDir(out, r).string();
    one.overrides.push_back(replicaOverride(spec->lattice_seed, r));
    if (!o.quiet)
      std::fprintf(stderr, "rbcflow: replica %d of %d (%s) into %s\n", r + 1, o.replicas,
                   one.overrides.back().c_str(), one.out.c_str());
    const int code = runCommand(one);
    if (code != kExitOk) return code;
    dirs.push_back(one.out);
  }
  try {
    const Ensemble e = writeEnsembleOf(out, dirs);
    // The mean of the replicas with their range as a band.
    if (spec->plots && !spec->cells.empty()) {
      try {
        render::writeDiagnosticsPlots(
            {ensembleMean(e, "mean of " + std::to_string(e.replicas()))}, out);
        if (!o.quiet) std::fprintf(stderr, "rbcflow: plots in %s\n", (out / "plots").c_str());
      } catch (const std::exception& ex) {
        std::fprintf(stderr, "rbcflow: %s\n", ex.what());
      }
    }
    if (o.quiet) return kExitOk;
    std::fprintf(stderr, "\n  %zu replicas at t = %g ms: mean [min, max]\n  cell  role        "
                 "DI                          u [mm/s]\n", e.replicas(), e.t.empty() ? 0.0 : e.t.back());
    for (std::size_t c = 0; c < e.cells.size(); ++c) {
      const Ensemble::Cell& cell = e.cells[c];
      if (e.t.empty()) break;
      std::fprintf(stderr, "  %4zu  %-9s %7.4f [%7.4f, %7.4f] %9.4f [%9.4f, %9.4f]\n", c,
                   cell.role.c_str(), cell.di.mean.back(), cell.di.min.back(), cell.di.max.back(),
                   cell.velocity_x.mean.back(), cell.velocity_x.min.back(),
                   cell.velocity_x.max.back());
    }
    std::fprintf(stderr, "rbcflow: ensemble of %zu replicas in %s\n", e.replicas(),
                 (out / "ensemble.h5").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
    return kExitFailure;
  }
  return kExitOk;
}

int runCommand(const RunOptions& o) {
  if (o.replicas > 1) return runReplicas(o);
  // Ctrl-C (or SIGTERM, SIGHUP) from here on stops between steps; before the first step it
  // stops after set-up.
  g_interrupted = false;
  const StopSignals signals(o.stop == nullptr);
  const std::atomic<bool>& interrupted = o.stop ? *o.stop : g_interrupted;

  // The scene: from its file, or the one stored in the checkpoint being restarted.
  std::optional<Checkpoint> ckpt;
  std::optional<SceneSpec> spec;
  if (!o.restart.empty()) {
    try {
      ckpt = readCheckpoint(o.restart);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rbcflow: %s\n", e.what());
      return kExitBadInput;
    }
    spec = checked(parseSceneString(ckpt->scene, o.restart + " [scene]", o.overrides), o.restart);
  } else {
    spec = loadScene(o.scene, o.overrides);
  }
  if (!spec) return kExitBadInput;
  // --dx: the same scene at another spacing, its membranes rescaled with it (atResolution).
  if (o.dx > 0) {
    spec = atResolution(*spec, o.dx);
    const auto errors = checkScene(*spec);
    for (const auto& e : errors) std::fprintf(stderr, "--dx %g: %s\n", o.dx, e.format().c_str());
    if (!errors.empty()) return kExitBadInput;
  }
  if (o.frames || o.movie) spec->render_frames = true;
  if (o.movie) spec->render_movie = true;
  if (o.threads > 0) omp_set_num_threads(o.threads);

  // Output folder (a restart continues the checkpoint's folder) and the resolved scene.
  namespace fs = std::filesystem;
  const fs::path out = !o.out.empty()      ? fs::path(o.out)
                       : !o.restart.empty() ? fs::absolute(o.restart).parent_path()
                                            : fs::path("out") / fs::path(o.scene).stem();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "%s: cannot create output folder (%s)\n", out.c_str(), ec.message().c_str());
    return kExitFailure;
  }
  const std::string resolved = writeSceneToml(*spec);

  // A run folder belongs to its run: a new run, or a restart of another run, does not replace
  // what a folder holds unless told to.
  const std::string run_id = ckpt && !ckpt->run_id.empty() ? ckpt->run_id : newRunId();
  if (const auto existing = folderRunId(out); existing && !o.overwrite) {
    const bool own = ckpt && *existing == ckpt->run_id;
    if (!own) {
      std::fprintf(stderr, "rbcflow: %s holds the output of run %s; this is %s %s. Use another "
                   "--out, or --overwrite to replace it\n", out.c_str(),
                   existing->empty() ? "(written before run ids)" : existing->c_str(),
                   ckpt ? "a restart of run" : "the new run",
                   ckpt ? (ckpt->run_id.empty() ? "(written before run ids)" : ckpt->run_id.c_str())
                        : run_id.c_str());
      return kExitBadInput;
    }
  }

  Simulation sim(*spec);
  std::optional<RunOutput::Resume> resume;
  if (ckpt) {
    try {
      restoreCheckpoint(sim, *ckpt, o.restart);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rbcflow: %s\n", e.what());
      return kExitBadInput;
    }
    // A restart runs forward: an end before the checkpoint's time has nothing to run.
    if (spec->end_time < sim.time()) {
      std::fprintf(stderr, "rbcflow: %s: time.end = %g s is before the checkpoint's t = %g s; "
                   "--set time.end=... to a later time to run it further\n", o.restart.c_str(),
                   spec->end_time, sim.time());
      return kExitBadInput;
    }
  }
  // Row k of the diagnostics is at t = k * interval; every frame_every-th row is also a frame.
  // A restart at an output time writes that row again, from the restored state. That is also a
  // run's last row, written at time.end, which k * interval may miss by a rounding error (a run
  // continued to a later end from its final checkpoint).
  const double interval = spec->output_interval > 0 ? spec->output_interval : spec->end_time;
  const double t0 = sim.time();
  std::uint64_t k = nextRow(t0 * (1 + 1e-12), interval);
  const bool at_row = std::abs(double(k - 1) * interval - t0) <= 1e-12 * t0;
  const std::uint64_t first_row = ckpt && !at_row ? k : k - 1;
  const std::uint64_t every_row = std::uint64_t(spec->frame_every);
  if (ckpt) resume = RunOutput::Resume{sim.stepCount(), sim.time(),
                                       std::size_t((first_row + every_row - 1) / every_row)};
  RunOutput output(out, *spec, resolved, resume, run_id);
  // Only now that the folder is known to be this scene's: a state file from an earlier failed
  // run would look like this run's, and the resolved scene is this run's.
  if (o.restart.empty() || !fs::equivalent(o.restart, out / "last_good.h5", ec))
    fs::remove(out / "last_good.h5", ec);
  writeTextAtomically(out / "scene.resolved.toml", "# Run " + run_id + "\n" + resolved);
  const std::uint64_t fingerprint = sceneFingerprint(resolved);
  if (!o.quiet) std::fprintf(stderr, "rbcflow: %s: %zu fluid + %zu wall particles, h = %g m, c0 = %g m/s%s\n",
               ckpt ? o.restart.c_str() : o.scene.c_str(), sim.particles().n_fluid,
               sim.particles().size() - sim.particles().n_fluid, sim.derived().h, sim.derived().c0,
               ckpt ? (", restarted at t = " + std::to_string(sim.time()) + " s").c_str() : "");

  std::uint64_t last_row = ~std::uint64_t{0};
  auto emit = [&](std::uint64_t k) {
    if (sim.stepCount() == last_row) return;  // a failure on an output step must not repeat it
    last_row = sim.stepCount();
    if (k % every_row == 0) output.frame(takeSnapshot(sim, fingerprint));
    else output.row(sim.diagnostics(), sim.cellDiagnostics());
  };
  if (first_row < k) emit(first_row);

  // Step to each output time; Ctrl-C stops between steps with every file closed and valid.
  // Besides every checkpoint_interval steps, a checkpoint is written every checkpoint_seconds of
  // wall time (the clock is read every 64 steps); a later restart from either is bitwise.
  std::optional<Progress> progress;
  if (!o.quiet) progress.emplace(spec->end_time, sim.time(), sim.stepCount());
  using Clock = std::chrono::steady_clock;
  const double t_start = sim.time();
  Clock::time_point last_checkpoint = Clock::now(), last_report = Clock::now();
  const std::uint64_t every = std::uint64_t(spec->checkpoint_interval);
  bool ok = true;
  while (sim.time() < spec->end_time && ok && !interrupted) {
    // The last row is at the end time, also when k * interval misses it by a rounding error.
    const double t_k = double(k) * interval;
    const double t_out = t_k >= spec->end_time * (1 - 1e-12) ? spec->end_time : t_k;
    while (sim.time() < t_out && !interrupted) {
      if (!(ok = sim.stepToward(t_out))) break;
      if (every > 0 && sim.stepCount() % every == 0)
        output.checkpoint(makeCheckpoint(sim, resolved, "periodic"));
      if (progress) progress->update(sim.time(), sim.stepCount());
      if ((sim.stepCount() & 63) == 0 && (o.checkpoint_seconds > 0 || o.on_progress)) {
        const Clock::time_point now = Clock::now();
        if (o.checkpoint_seconds > 0 &&
            std::chrono::duration<double>(now - last_checkpoint).count() >= o.checkpoint_seconds) {
          output.checkpoint(makeCheckpoint(sim, resolved, "periodic"));
          last_checkpoint = now;
        }
        if (o.on_progress && now - last_report >= std::chrono::seconds(1)) {
          o.on_progress((sim.time() - t_start) / (spec->end_time - t_start), sim.stepCount());
          last_report = now;
        }
      }
    }
    if (sim.time() >= t_out) emit(k++);
  }
  if (progress) progress->finish(sim.time(), sim.stepCount());

  // Report how the run ended; the last state is a checkpoint in every case.
  if (!ok) {
    const Failure& f = *sim.failure();
    emit(k);
    output.checkpoint({resolved, "diverged: " + f.message(), sim.lastGood(), sim.particles().kind, run_id},
                      "last_good.h5");
    output.close("diverged: " + f.message());
    plotsAndMovie(out, *spec, false);
    std::fprintf(stderr, "rbcflow: numerical failure: %s\n  last good state (step %llu, t = %g s) "
                 "saved in %s (rbcflow run --restart continues from it)\n", f.message().c_str(),
                 static_cast<unsigned long long>(sim.lastGood().step), sim.lastGood().t,
                 (out / "last_good.h5").c_str());
    return kExitNumerical;
  }
  if (interrupted) {
    emit(k);
    output.checkpoint(makeCheckpoint(sim, resolved, "interrupted"));
    output.close("interrupted at t = " + std::to_string(sim.time()) + " s");
    plotsAndMovie(out, *spec, false);
    if (!o.quiet) std::fprintf(stderr, "rbcflow: interrupted at t = %g s; %s is closed and valid; "
                 "rbcflow run --restart %s continues\n", sim.time(),
                 (out / "diagnostics.h5").c_str(), (out / "checkpoint.h5").c_str());
    return kExitInterrupted;
  }
  output.checkpoint(makeCheckpoint(sim, resolved, "final"));
  output.close("complete");
  if (!output.glDescription().empty() && !o.quiet)
    std::fprintf(stderr, "rbcflow: frames drawn with OpenGL %s\n", output.glDescription().c_str());
  plotsAndMovie(out, *spec, true);
  const GlobalDiagnostics g = sim.diagnostics();
  if (o.quiet) return kExitOk;
  printCellSummary(sim);
  std::fprintf(stderr, "rbcflow: done, t = %g s in %llu steps; flow rate %g m^2/s, max |rho/rho0-1| "
               "%.3g; output in %s\n", g.t, static_cast<unsigned long long>(g.step), g.flow_rate,
               g.max_density_deviation, out.c_str());
  return kExitOk;
}

}  // namespace rbcflow::app
