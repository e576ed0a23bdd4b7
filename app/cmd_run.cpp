// rbcflow run / check / keys: scene files in, a run's output folder out.
#include <omp.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "app/commands.hpp"
#include "app/progress.hpp"
#include "solver/h5_output.hpp"
#include "solver/scene_check.hpp"
#include "solver/scene_parse.hpp"
#include "solver/scene_reference.hpp"
#include "solver/scene_write.hpp"
#include "solver/simulation.hpp"

namespace rbcflow::app {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted.store(true); }

// Parse and check a scene, printing every error; empty optional on bad input.
std::optional<SceneSpec> loadScene(const std::string& path,
                                   const std::vector<std::string>& overrides) {
  ParseResult r = parseSceneFile(path, overrides);
  std::vector<SceneError> errors = r.errors;
  if (r.spec) {
    auto more = checkScene(*r.spec);
    errors.insert(errors.end(), more.begin(), more.end());
    auto unsupported = unsupportedFeatures(*r.spec);
    errors.insert(errors.end(), unsupported.begin(), unsupported.end());
  }
  for (const auto& e : errors) std::fprintf(stderr, "%s\n", e.format().c_str());
  if (!errors.empty()) {
    std::fprintf(stderr, "rbcflow: %zu error%s in %s\n", errors.size(),
                 errors.size() == 1 ? "" : "s", path.c_str());
    return std::nullopt;
  }
  return r.spec;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  const auto part = path.string() + ".part";
  {
    std::ofstream f(part);
    f << text;
    if (!f) throw std::runtime_error(part + ": cannot write");
  }
  std::filesystem::rename(part, path);
}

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
  return kExitOk;
}

int keysCommand() {
  std::cout << sceneReferenceMarkdown();
  return kExitOk;
}

int runCommand(const RunOptions& o) {
  // Ctrl-C from here on stops between steps; before the first step it stops after set-up.
  g_interrupted = false;
  auto previous = std::signal(SIGINT, onSigint);
  auto spec = loadScene(o.scene, o.overrides);
  if (!spec) return kExitBadInput;
  if (o.threads > 0) omp_set_num_threads(o.threads);

  // Output folder and the resolved scene, written before the first step.
  namespace fs = std::filesystem;
  const fs::path out = o.out.empty() ? fs::path("out") / fs::path(o.scene).stem() : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "%s: cannot create output folder (%s)\n", out.c_str(), ec.message().c_str());
    return kExitFailure;
  }
  // A state file from an earlier failed run in this folder would look like this run's.
  fs::remove(out / "last_good.h5", ec);
  const std::string resolved = writeSceneToml(*spec);
  writeText(out / "scene.resolved.toml", resolved);
  DiagnosticsFile diag((out / "diagnostics.h5").string(), resolved);

  Simulation sim(*spec);
  std::fprintf(stderr, "rbcflow: %s: %zu fluid + %zu wall particles, h = %g m, c0 = %g m/s\n",
               o.scene.c_str(), sim.particles().n_fluid,
               sim.particles().size() - sim.particles().n_fluid, sim.derived().h, sim.derived().c0);
  // One diagnostics row per step at most (a failure on an output step must not repeat it).
  std::uint64_t last_row = ~std::uint64_t{0};
  auto appendRow = [&] {
    if (sim.stepCount() == last_row) return;
    diag.append(sim.diagnostics(), sim.cellDiagnostics());
    last_row = sim.stepCount();
  };
  appendRow();

  // Step to each output time; Ctrl-C stops between steps with every file closed and valid.
  Progress progress(spec->end_time);
  const double interval = spec->output_interval > 0 ? spec->output_interval : spec->end_time;
  std::uint64_t k = 1;
  bool ok = true;
  while (sim.time() < spec->end_time && ok && !g_interrupted) {
    const double t_out = std::min(spec->end_time, k * interval);
    while (sim.time() < t_out && !g_interrupted) {
      if (!(ok = sim.stepToward(t_out))) break;
      progress.update(sim.time(), sim.stepCount());
    }
    if (sim.time() >= t_out) {
      appendRow();
      ++k;
    }
  }
  std::signal(SIGINT, previous);
  progress.finish(sim.time(), sim.stepCount());

  // Report how the run ended.
  if (!ok) {
    const Failure& f = *sim.failure();
    appendRow();
    diag.close("diverged: " + f.message());
    writeSavedState((out / "last_good.h5").string(), sim, "last good state before: " + f.message());
    std::fprintf(stderr, "rbcflow: numerical failure: %s\n  last good state (step %llu, t = %g s) "
                 "saved in %s\n", f.message().c_str(),
                 static_cast<unsigned long long>(sim.lastGood().step), sim.lastGood().t,
                 (out / "last_good.h5").c_str());
    return kExitNumerical;
  }
  if (g_interrupted) {
    appendRow();
    diag.close("interrupted at t = " + std::to_string(sim.time()) + " s");
    std::fprintf(stderr, "rbcflow: interrupted at t = %g s; %s is closed and valid\n", sim.time(),
                 (out / "diagnostics.h5").c_str());
    return kExitInterrupted;
  }
  diag.close("complete");
  const GlobalDiagnostics g = sim.diagnostics();
  printCellSummary(sim);
  std::fprintf(stderr, "rbcflow: done, t = %g s in %llu steps; flow rate %g m^2/s, max |rho/rho0-1| "
               "%.3g; output in %s\n", g.t, static_cast<unsigned long long>(g.step), g.flow_rate,
               g.max_density_deviation, out.c_str());
  return kExitOk;
}

}  // namespace rbcflow::app
