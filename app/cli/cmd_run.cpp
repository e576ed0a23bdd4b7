// rbcflow run: a scene or a checkpoint in, a run's output folder out (app/run/run_driver.hpp),
// with a progress line and a summary; --replicas runs a plan (app/studies/replicas.hpp).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/cli/commands.hpp"
#include "app/cli/progress.hpp"
#include "app/run/run_driver.hpp"
#include "app/studies/replicas.hpp"
#include "solver/step/simulation.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted.store(true); }

// SIGINT, SIGTERM and SIGHUP stop a run between two steps, files closed; the previous handlers
// come back when the run returns.
struct StopSignals {
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};
  void (*previous[3])(int) = {};
  StopSignals() {
    for (int i = 0; i < 3; ++i) previous[i] = std::signal(kSignals[i], onSigint);
  }
  ~StopSignals() {
    for (int i = 0; i < 3; ++i) std::signal(kSignals[i], previous[i]);
  }
};

}  // namespace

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

int runCommand(const RunOptions& o) {
  // --replicas: a plan of runs that differ only by their lattice seed (app/studies/replicas.hpp).
  if (o.replicas > 1) {
    ReplicaOptions r{o.scene, o.overrides, o.out, o.dx, o.threads, o.replicas, o.overwrite};
    if (o.frames || o.movie) r.overrides.push_back("render.frames=true");
    if (o.movie) r.overrides.push_back("render.movie=true");
    return runReplicas(r);
  }
  // Ctrl-C (or SIGTERM, SIGHUP) from here on stops between steps; before the first step it
  // stops after set-up.
  g_interrupted = false;
  const StopSignals signals;
  RunRequest request;
  request.scene = o.scene;
  request.restart = o.restart;
  request.overrides = o.overrides;
  request.out = o.out;
  request.dx = o.dx;
  request.frames = o.frames;
  request.movie = o.movie;
  request.threads = o.threads;
  request.existing = o.overwrite ? RunRequest::Existing::Replace : RunRequest::Existing::Refuse;
  RunResult r;
  const std::unique_ptr<RunDriver> run = RunDriver::open(request, r);
  if (!run) {
    printErrors(r.errors, r.errors_prefix);
    if (!r.message.empty())
      std::fprintf(stderr, "rbcflow: %s%s\n", r.status == RunStatus::Failed ? "error: " : "",
                   r.message.c_str());
    return exitCode(r.status);
  }
  if (!run->tookOverLockOf().empty())
    std::fprintf(stderr, "rbcflow: took over the folder's lock of %s (no longer running)\n",
                 run->tookOverLockOf().c_str());
  const Simulation& sim = run->simulation();
  std::fprintf(stderr, "rbcflow: %s: %zu fluid + %zu wall particles, h = %g m, c0 = %g m/s%s\n",
               run->restarted() ? o.restart.c_str() : o.scene.c_str(), sim.particles().n_fluid,
               sim.particles().size() - sim.particles().n_fluid, sim.derived().h, sim.derived().c0,
               run->restarted() ? (", restarted at t = " + std::to_string(sim.time()) + " s").c_str() : "");

  Progress progress(run->spec().end_time, sim.time(), sim.stepCount());
  r = run->advance(g_interrupted, [&](double t, std::uint64_t step) { progress.update(t, step); });
  progress.finish(sim.time(), sim.stepCount());
  const fs::path& out = r.out;
  // Which notes come before the end-of-run lines: the plots and the movie, as the scene asked.
  for (const std::string& note : r.notes) std::fprintf(stderr, "rbcflow: %s\n", note.c_str());
  switch (r.status) {
    case RunStatus::Diverged:
      std::fprintf(stderr, "rbcflow: numerical failure: %s\n  last good state (step %llu, t = %g s) "
                   "saved in %s (rbcflow run --restart continues from it)\n", r.message.c_str(),
                   static_cast<unsigned long long>(r.last_good_step), r.last_good_t,
                   (out / "last_good.h5").c_str());
      break;
    case RunStatus::Interrupted:
      std::fprintf(stderr, "rbcflow: interrupted at t = %g s; %s is closed and valid; "
                   "rbcflow run --restart %s continues\n", r.t,
                   (out / "diagnostics.h5").c_str(), (out / "checkpoint.h5").c_str());
      break;
    case RunStatus::Complete:
      printCellSummary(sim);
      std::fprintf(stderr, "rbcflow: done, t = %g s in %llu steps; flow rate %g m^2/s, max "
                   "|rho/rho0-1| %.3g; output in %s\n", r.global.t,
                   static_cast<unsigned long long>(r.global.step), r.global.flow_rate,
                   r.global.max_density_deviation, out.c_str());
      break;
    default:
      std::fprintf(stderr, "rbcflow: error: %s\n", r.message.c_str());
  }
  return exitCode(r.status);
}

}  // namespace rbcflow::app
