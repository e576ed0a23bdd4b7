// rbcflow bench: fluid particle-steps per second on a periodic Poiseuille channel at the paper's
// capillary resolution, per thread count, with the time of every stage and the memory use; the
// paper's two-cell capillary with the default and the fixed step; and (--convergence) the
// single-cell capillary's DI and velocity against the particle spacing.
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/run_output.hpp"
#include "solver/derived.hpp"
#include "solver/scene_check.hpp"
#include "solver/scene_write.hpp"
#include "solver/simulation.hpp"

namespace rbcflow::app {

namespace {

// 256 x 50 plasma particles at dx = 0.2 um (51.2 x 10 um), driven by the paper's mean pressure
// gradient 512.5 Pa / 50 um as a body force; the viscous limit sets dt.
SceneSpec benchScene(int columns) {
  SceneSpec s;
  s.name = "poiseuille-12800";
  s.dx = 0.2e-6;
  s.length = columns * s.dx;
  s.height = 50 * s.dx;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.bottom = s.top = {SideType::Wall, {0, 0}};
  s.plasma = {1025.0, 1e-3};
  s.body_force = {512.5 / (1025.0 * 50e-6), 0};
  s.expected_speed = 0.1;
  s.end_time = 1.0;
  return s;
}

// The cost of output: the same `frames * every` steps from the same state, once without output,
// once with a frame of files (diagnostics row, .vtp, fields.h5) every `every` steps and once with
// those and a PNG, each frame handed to the writer thread, which writes while the solver steps
// on; the wait for the last write counts. Overheads are (time with) / (time without) - 1, all
// three times from one call, so that a machine's load drifts less between them. The writer's CPU
// time per frame says what the writing itself costs, whatever the scheduling.
nlohmann::json outputOverhead(int threads, int every, int frames) {
  namespace fs = std::filesystem;
  using clock = std::chrono::steady_clock;
  SceneSpec spec = benchScene(256);
  spec.h5_fields = true;
  Simulation sim(spec);
  const DynamicState start = sim.dynamicState();

  auto t0 = clock::now();
  for (int s = 0; s < frames * every; ++s) sim.step();
  const double without = std::chrono::duration<double>(clock::now() - t0).count();

  // One timed run with output into a fresh folder; returns wall time and writer CPU time.
  auto withOutput = [&](bool png) {
    spec.render_frames = png;
    const std::string scene = writeSceneToml(spec);
    const fs::path dir =
        fs::temp_directory_path() / ("rbcflow_bench_output_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    sim.restore(start);
    const auto t0 = clock::now();
    double cpu = 0;
    {
      RunOutput out(dir, spec, scene, std::nullopt);
      const std::uint64_t fp = sceneFingerprint(scene);
      for (int s = 1; s <= frames * every; ++s) {
        sim.step();
        if (s % every == 0) out.frame(takeSnapshot(sim, fp));
      }
      out.close("complete");
      cpu = out.writerCpuSeconds();
    }
    const double wall = std::chrono::duration<double>(clock::now() - t0).count();
    fs::remove_all(dir);
    return std::pair{wall, cpu};
  };
  const auto [files, files_cpu] = withOutput(false);
  const auto [png, png_cpu] = withOutput(true);
  return {{"case", "output"},
          {"threads", threads},
          {"every_steps", every},
          {"frames", frames},
          {"wall_without_s", without},
          {"wall_files_s", files},
          {"wall_with_s", png},
          {"writer_cpu_files_s", files_cpu},
          {"writer_cpu_with_s", png_cpu},
          {"overhead_files", files / without - 1},
          {"overhead", png / without - 1}};
}

double residentMiB() {
  std::ifstream f("/proc/self/statm");
  long pages = 0, resident = 0;
  f >> pages >> resident;
  return resident * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

double peakMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

std::string assetScene(const char* name) {
  return std::string(RBCFLOW_ASSET_DIR) + "/scenes/" + name;
}

// The paper's two-cell capillary (the shipped default scene, dx = 0.2 um) from rest for `steps`
// steps, once with the scene's step control and once with the paper's fixed 1e-9 s, projected
// to the wall time per 0.01 ms and for the paper's 0.4 ms run. From rest the neighbour lists are
// rebuilt less often than in the developed flow, so the projection is a little optimistic.
// A timing's per-stage fields: "stages" (seconds), "stage_ns_per_particle_step" (nanoseconds
// per fluid particle-step, the unit of the speed targets), "pairs_per_particle" (the particle
// pairs the fluid pair passes evaluate per fluid particle, each pair once: 16 per cluster pair,
// the skin, padding and cluster corners included) and "list_pairs_per_particle" (Verlet list
// entries per fluid particle: the membrane and wall neighbours the other stages read).
void addStageFields(nlohmann::json& j, const Simulation& sim, int steps) {
  const double nf = static_cast<double>(sim.particles().n_fluid);
  nlohmann::json stages = nlohmann::json::object(), ns = nlohmann::json::object();
  for (const StageTime& st : sim.stageTimes()) {
    stages[st.name] = st.seconds;
    ns[st.name] = 1e9 * st.seconds / (nf * steps);
  }
  j["stages"] = stages;
  j["stage_ns_per_particle_step"] = ns;
  j["pairs_per_particle"] = double(sim.clusterPairs().pairs() * ClusterPairs::kLanes) / nf;
  j["list_pairs_per_particle"] = double(sim.neighbors().pairs()) / nf;
}

std::vector<nlohmann::json> capillaryTiming(int threads, int steps) {
  std::vector<nlohmann::json> out;
  for (const char* control : {"default", "fixed_1e-9"}) {
    std::vector<std::string> sets;
    if (std::string(control) != "default") sets.push_back("time.dt=1e-9");
    const auto spec = loadScene(assetScene("capillary_two_cells.toml"), sets);
    if (!spec) throw std::runtime_error("the shipped capillary_two_cells.toml does not load");
    Simulation sim(*spec);
    sim.resetStageTimes();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < steps; ++s)
      if (!sim.step()) throw std::runtime_error("capillary bench: " + sim.failure()->message());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double per_10us = wall / sim.time() * 1e-5;
    out.push_back({{"case", "capillary-two-cells"},
                   {"threads", threads},
                   {"dt_control", control},
                   {"particles", sim.particles().size()},
                   {"steps", steps},
                   {"mean_dt_s", sim.time() / steps},
                   {"dt_limit", dtLimitName(sim.nextDtLimit())},
                   {"wall_s", wall},
                   {"wall_s_per_10us", per_10us},
                   {"projected_s_400us", 40 * per_10us}});
    addStageFields(out.back(), sim, steps);
  }
  return out;
}

// One row of the convergence table: the cell's DI and x-velocity at end/2 and at end; the
// largest density deviation, area drift and leak count of those two moments.
struct ConvergenceRow {
  double dx = 0;
  int nodes = 0;
  std::size_t particles = 0;
  std::uint64_t steps = 0;
  double wall = 0;
  double di[2] = {0, 0}, u[2] = {0, 0};
  double max_density_deviation = 0, area_drift = 0;
  std::size_t leaks = 0;
  std::string failure;  // empty when the run reached the end
};

ConvergenceRow convergenceRun(const SceneSpec& spec) {
  ConvergenceRow r;
  r.dx = spec.dx;
  r.nodes = spec.cells.at(0).nodes;
  Simulation sim(spec);
  r.particles = sim.particles().size();
  std::fprintf(stderr, "convergence: dx = %.3g um, %d membrane nodes, %zu particles ...\n",
               spec.dx * 1e6, r.nodes, r.particles);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 2; ++k) {
    if (!sim.advanceTo(spec.end_time * (k + 1) / 2)) {
      r.failure = sim.failure()->message();
      break;
    }
    const CellDiagnostics c = sim.cellDiagnostics().at(0);
    r.di[k] = c.di;
    r.u[k] = c.velocity.x();
    r.area_drift = std::max(r.area_drift, std::abs(c.area_drift));
    r.max_density_deviation =
        std::max(r.max_density_deviation, sim.diagnostics().max_density_deviation);
    r.leaks = std::max(r.leaks, sim.leaks());
  }
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps = sim.stepCount();
  return r;
}

// rbcflow bench --convergence: the shipped single-cell capillary at each spacing, with the
// membrane rescaled by atResolution (nodes with dx, moduli fixed). The channel is made 50.4 um
// long and the inlet band 1.2 um wide, so that both are whole numbers of every default spacing
// (50 um is not a multiple of 0.3 or 0.15 um); the pressure drop stays 512.5 Pa.
int convergenceCommand(const BenchOptions& o) {
  char end[64], interval[64];
  std::snprintf(end, sizeof end, "time.end=%.17g", o.end);
  std::snprintf(interval, sizeof interval, "output.interval=%.17g", o.end / 2);
  const auto base = loadScene(assetScene("capillary_one_cell.toml"),
                              {"domain.length=5.04e-5", "drive.band_width=1.2e-6", end, interval});
  if (!base) return kExitBadInput;
  std::vector<SceneSpec> specs;
  for (double dx : o.dx) {
    specs.push_back(atResolution(*base, dx));
    const auto errors = checkScene(specs.back());
    for (const auto& e : errors)
      std::fprintf(stderr, "rbcflow bench --convergence: dx = %g m: %s\n", dx, e.format().c_str());
    if (!errors.empty()) return kExitBadInput;
  }
  omp_set_num_threads(o.threads.back());
  std::vector<ConvergenceRow> rows;
  for (const SceneSpec& s : specs) rows.push_back(convergenceRun(s));

  // Differences to the finest run that finished.
  const ConvergenceRow* finest = nullptr;
  for (const ConvergenceRow& r : rows)
    if (r.failure.empty() && (!finest || r.dx < finest->dx)) finest = &r;
  const double t1 = o.end / 2 * 1e3, t2 = o.end * 1e3;  // [ms]
  if (!o.json)
    std::printf("single-cell capillary (L = 50.4 um, D = 9.6 um, dP = 512.5 Pa), %d thread%s; "
                "differences to dx = %.3g um\n"
                " dx [um] nodes particles   steps  wall [s]   DI(%.3g ms)   diff  u(%.3g ms) [m/s]"
                "     diff   DI(%.3g ms)   diff  u(%.3g ms) [m/s]     diff  max drho  leaks\n",
                o.threads.back(), o.threads.back() == 1 ? "" : "s", finest ? finest->dx * 1e6 : 0,
                t1, t1, t2, t2);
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
                                          {"leaks", r.leaks}})
                              .dump()
                              .c_str());
    } else {
      std::printf(" %6.3f %5d %9zu %7llu %9.1f %12.4f %+7.4f %16.5f %+8.5f %12.4f %+7.4f %16.5f "
                  "%+8.5f %8.2f%% %6zu\n",
                  r.dx * 1e6, r.nodes, r.particles, (unsigned long long)r.steps, r.wall, r.di[0],
                  diff(r.di, f.di, 0), r.u[0], diff(r.u, f.u, 0), r.di[1],
                  diff(r.di, f.di, 1), r.u[1], diff(r.u, f.u, 1),
                  100 * r.max_density_deviation, r.leaks);
    }
  }
  return failed ? kExitNumerical : kExitOk;
}

}  // namespace

int benchCommand(const BenchOptions& o) {
  if (o.convergence) return convergenceCommand(o);
  for (int threads : o.threads) {
    omp_set_num_threads(threads);
    Simulation sim(benchScene(256));
    sim.resetStageTimes();
    const std::size_t builds0 = sim.neighbors().builds();
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < o.steps; ++s) sim.step();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double nf = static_cast<double>(sim.particles().n_fluid);
    const double rate = nf * o.steps / wall;

    nlohmann::json j = {{"case", "poiseuille-12800"},
                        {"threads", threads},
                        {"fluid_particles", sim.particles().n_fluid},
                        {"wall_particles", sim.particles().size() - sim.particles().n_fluid},
                        {"steps", o.steps},
                        {"wall_s", wall},
                        {"particle_steps_per_s", rate},
                        {"ns_per_particle_step", 1e9 / rate},
                        {"neighbor_builds", sim.neighbors().builds() - builds0},
                        {"simulated_s", sim.time()},
                        {"peak_rss_mib", peakMiB()}};
    addStageFields(j, sim, o.steps);
    const double pairs_per_particle = j["pairs_per_particle"];
    if (o.json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("poiseuille-12800  threads %d  %zu fluid particles  %d steps  %.3f s  "
                  "%.2f M particle-steps/s  (%.1f ns each)  %zu neighbour builds\n",
                  threads, sim.particles().n_fluid, o.steps, wall, rate / 1e6, 1e9 / rate,
                  sim.neighbors().builds() - builds0);
      for (const StageTime& st : sim.stageTimes())
        std::printf("  %-14s %8.4f s  %5.1f %%  %6.1f ns/particle-step\n", st.name, st.seconds,
                    100 * st.seconds / wall, 1e9 * st.seconds / (nf * o.steps));
      std::printf("  %.1f pairs per fluid particle in the pair passes (cluster pairs of 4 x 4, "
                  "each pair once)\n",
                  pairs_per_particle);
    }
    std::fflush(stdout);

    if (o.output_every > 0) {
      const nlohmann::json out = outputOverhead(threads, o.output_every, 3);
      if (o.json) std::printf("%s\n", out.dump().c_str());
      else
        std::printf("  output every %d steps on the writer thread: diagnostics, .vtp, fields.h5 "
                    "%+.1f %% run time (writer %.2f s CPU), and PNG frames %+.1f %% (%.2f s CPU)\n",
                    o.output_every, 100 * out["overhead_files"].get<double>(),
                    out["writer_cpu_files_s"].get<double>(), 100 * out["overhead"].get<double>(),
                    out["writer_cpu_with_s"].get<double>());
      std::fflush(stdout);
    }

    if (o.capillary) {
      for (const nlohmann::json& c : capillaryTiming(threads, o.steps)) {
        if (o.json) std::printf("%s\n", c.dump().c_str());
        else
          std::printf("capillary-two-cells  threads %d  dt %s (mean %.3g s, %s)  %d steps  %.3f s:"
                      "  %.1f s per 0.01 ms, 0.4 ms in %.0f s (%.1f min)\n",
                      threads, c["dt_control"].get<std::string>().c_str(),
                      c["mean_dt_s"].get<double>(), c["dt_limit"].get<std::string>().c_str(),
                      o.steps, c["wall_s"].get<double>(), c["wall_s_per_10us"].get<double>(),
                      c["projected_s_400us"].get<double>(),
                      c["projected_s_400us"].get<double>() / 60);
        if (!o.json)
          for (const auto& [name, sec] : c["stages"].items())
            std::printf("  %-14s %8.4f s  %5.1f %%\n", name.c_str(), sec.get<double>(),
                        100 * sec.get<double>() / c["wall_s"].get<double>());
        std::fflush(stdout);
      }
    }
  }

  // Memory at 1x and 4x the particle count: the solver's own arrays (exact) and the resident
  // size the simulation added (approximate: the allocator reuses freed pages).
  nlohmann::json mem = nlohmann::json::array();
  for (int columns : {256, 1024}) {
    const double before = residentMiB();
    Simulation sim(benchScene(columns));
    for (int s = 0; s < 10; ++s) sim.step();
    const double added = residentMiB() - before;
    const double n = static_cast<double>(sim.particles().size());
    mem.push_back({{"particles", sim.particles().size()},
                   {"solver_mib", sim.memoryBytes() / (1024.0 * 1024.0)},
                   {"solver_bytes_per_particle", sim.memoryBytes() / n},
                   {"rss_added_mib", added}});
  }
  if (o.json) {
    std::printf("%s\n", nlohmann::json({{"case", "memory"}, {"sizes", mem},
                                         {"peak_rss_mib", peakMiB()}}).dump().c_str());
  } else {
    for (const auto& m : mem)
      std::printf("memory: %6d particles  solver arrays %.1f MiB (%.0f bytes/particle), "
                  "resident +%.1f MiB\n", m["particles"].get<int>(), m["solver_mib"].get<double>(),
                  m["solver_bytes_per_particle"].get<double>(), m["rss_added_mib"].get<double>());
    std::printf("peak RSS %.1f MiB\n", peakMiB());
  }
  return kExitOk;
}

}  // namespace rbcflow::app
