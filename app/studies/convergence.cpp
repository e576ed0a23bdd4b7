// rbcflow bench --convergence as a sweep plan (app/studies/convergence.hpp).
#include "app/studies/convergence.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/run/exit_codes.hpp"
#include "app/studies/sweep.hpp"
#include "app/studies/sweep_mpi.hpp"
#include "app/studies/sweep_record.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/diagnostics.hpp"
#include "solver/scene/scene_params.hpp"

namespace rbcflow::app {

namespace fs = std::filesystem;

namespace {

// One row of the table: the cell's DI and x-velocity at end/2 and at end; the largest density
// deviation, area drift and leak count of those two moments.
struct ConvergenceRow {
  double dx = 0;
  int nodes = 0;
  std::size_t particles = 0;
  std::uint64_t steps = 0;
  double wall = 0;
  double di[2] = {0, 0}, u[2] = {0, 0};
  double max_density_deviation = 0, area_drift = 0;
  double leaks = 0;
  std::string failure;  // empty when the run reached the end
};

// The row of a finished run: rows 1 and 2 of its diagnostics are at end/2 and end.
void readRow(ConvergenceRow& r, const fs::path& dir) {
  const RunSeries d = readRunSeries(dir / "diagnostics.h5");
  if (d.t.size() < 3 || d.cells.empty())
    throw std::runtime_error((dir / "diagnostics.h5").string() + ": fewer than 3 rows or no cell");
  const RunSeries::Cell& c = d.cells[0];
  for (int k = 0; k < 2; ++k) {
    r.di[k] = c["di"][k + 1];
    r.u[k] = c["velocity_x"][k + 1];
    r.area_drift = std::max(r.area_drift, std::abs(c["area_drift"][k + 1]));
    r.max_density_deviation = std::max(r.max_density_deviation, d.global.at("max_density_deviation")[k + 1]);
    r.leaks = std::max(r.leaks, d.global.at("leaks")[k + 1]);
  }
  r.particles = readCheckpoint((dir / "checkpoint.h5").string()).kind.size();
}

}  // namespace

int convergenceStudy(const ConvergenceOptions& o) {
  std::unique_ptr<SweepTransport> mpi;
  bool coordinator = true;
  if (!transportForPlan(mpi, coordinator)) return kExitBadInput;
  // The channel is made 50.4 um long and the inlet band 1.2 um wide, so that both are whole
  // numbers of every default spacing (50 um is not a multiple of 0.3 or 0.15 um); the pressure
  // drop stays 512.5 Pa. Rows at end/2 and end.
  const std::string scene = std::string(RBCFLOW_ASSET_DIR) + "/scenes/capillary_one_cell.toml";
  const std::vector<std::string> overrides = {"domain.length=5.04e-5", "drive.band_width=1.2e-6",
                                              "time.end=" + formatNumber(o.end),
                                              "output.interval=" + formatNumber(o.end / 2),
                                              "output.plots=false"};
  SweepPlan plan;
  plan.out = !o.out.empty() ? fs::path(o.out) : fs::path("out") / "convergence";
  plan.studies.push_back({scene, "convergence", "the single-cell capillary against the spacing", ""});
  std::vector<ConvergenceRow> rows(o.dx.size());
  for (std::size_t i = 0; i < o.dx.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "dx_%.4gum", o.dx[i] * 1e6);
    SweepJob j;
    j.study = "convergence";
    j.variation = name;
    j.scene = scene;
    j.overrides = overrides;
    j.dx = o.dx[i];
    j.dir = plan.out / name;
    char prefix[96];
    std::snprintf(prefix, sizeof prefix, "rbcflow bench --convergence: dx = %g m: ", o.dx[i]);
    const std::optional<SceneSpec> spec = prepareSweepJob(j, coordinator, prefix);
    if (!spec) return kExitBadInput;
    rows[i].dx = o.dx[i];
    rows[i].nodes = spec->cells.at(0).nodes;
    plan.jobs.push_back(std::move(j));
  }
  // No checkpoints by wall time: a run's wall seconds are its stepping and its rows.
  SweepOptions so;
  so.out = plan.out.string();
  so.threads = o.threads;
  so.checkpoint_seconds = 0;
  const int code = executeSweep(plan, so, mpi.get());
  if (!coordinator || code == kExitInterrupted) return code;

  // Each run's row, from its record and its files.
  std::map<std::string, SweepRecord::Variation> records;
  try {
    records = variationsByName(plan.out / "sweep.json");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: %s\n", e.what());
    return kExitFailure;
  }
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SweepRecord::Variation& v = records[plan.jobs[i].variation];
    rows[i].steps = v.steps.value_or(0);
    rows[i].wall = v.wall_seconds.value_or(0);
    if (v.status != "complete") {
      rows[i].failure = v.cause.empty() ? (v.status.empty() ? "not run" : v.status) : v.cause;
      continue;
    }
    try {
      readRow(rows[i], plan.jobs[i].dir);
    } catch (const std::exception& e) {
      rows[i].failure = e.what();
    }
  }

  // Differences to the finest run that finished.
  const ConvergenceRow* finest = nullptr;
  for (const ConvergenceRow& r : rows)
    if (r.failure.empty() && (!finest || r.dx < finest->dx)) finest = &r;
  const double t1 = o.end / 2 * 1e3, t2 = o.end * 1e3;  // [ms]
  if (!o.json)
    std::printf("single-cell capillary (L = 50.4 um, D = 9.6 um, dP = 512.5 Pa), %s thread%s per "
                "run, runs in %s; differences to dx = %.3g um\n"
                " dx [um] nodes particles   steps  wall [s]   DI(%.3g ms)   diff  u(%.3g ms) [m/s]"
                "     diff   DI(%.3g ms)   diff  u(%.3g ms) [m/s]     diff  max drho  leaks\n",
                o.threads > 0 ? std::to_string(o.threads).c_str() : "all", o.threads == 1 ? "" : "s",
                plan.out.c_str(), finest ? finest->dx * 1e6 : 0, t1, t1, t2, t2);
  bool failed = false;
  for (const ConvergenceRow& r : rows) {
    if (!r.failure.empty()) {
      failed = true;
      if (o.json)
        std::printf("%s\n", nlohmann::json({{"case", "convergence"}, {"dx", r.dx},
                                            {"failure", r.failure}}).dump().c_str());
      else
        std::printf(" %6.3f  failed: %s\n", r.dx * 1e6, r.failure.c_str());
      continue;
    }
    // r finished, so there is a finest run.
    const ConvergenceRow& f = *finest;
    auto diff = [](const double* v, const double* w, int k) { return v[k] - w[k]; };
    if (o.json) {
      std::printf("%s\n", nlohmann::json({{"case", "convergence"},
                                          {"dx", r.dx},
                                          {"nodes", r.nodes},
                                          {"particles", r.particles},
                                          {"steps", r.steps},
                                          {"wall_s", r.wall},
                                          {"t", {o.end / 2, o.end}},
                                          {"di", {r.di[0], r.di[1]}},
                                          {"velocity", {r.u[0], r.u[1]}},
                                          {"di_diff", {diff(r.di, f.di, 0), diff(r.di, f.di, 1)}},
                                          {"velocity_diff", {diff(r.u, f.u, 0), diff(r.u, f.u, 1)}},
                                          {"max_density_deviation", r.max_density_deviation},
                                          {"area_drift", r.area_drift},
                                          {"leaks", std::size_t(r.leaks)}})
                              .dump()
                              .c_str());
    } else {
      std::printf(" %6.3f %5d %9zu %7llu %9.1f %12.4f %+7.4f %16.5f %+8.5f %12.4f %+7.4f %16.5f "
                  "%+8.5f %8.2f%% %6zu\n",
                  r.dx * 1e6, r.nodes, r.particles, (unsigned long long)r.steps, r.wall, r.di[0],
                  diff(r.di, f.di, 0), r.u[0], diff(r.u, f.u, 0), r.di[1],
                  diff(r.di, f.di, 1), r.u[1], diff(r.u, f.u, 1),
                  100 * r.max_density_deviation, std::size_t(r.leaks));
    }
  }
  return failed || code != kExitOk ? kExitNumerical : kExitOk;
}

}  // namespace rbcflow::app
