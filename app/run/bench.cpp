// The speed bench (app/run/bench.hpp): fluid particle-steps per second on a periodic Poiseuille channel at the paper's
// capillary resolution, per thread count, with the time of every stage and the memory use; the
// paper's two-cell capillary with the default and the fixed step. (--convergence and
// --sensitivity are studies: app/studies/convergence.hpp, sensitivity.hpp.)
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/run/bench.hpp"
#include "app/run/exit_codes.hpp"
#include "app/run/run_driver.hpp"
#include "app/run/run_output.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_write.hpp"
#include "solver/step/simulation.hpp"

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

}  // namespace

int runBench(const BenchOptions& o) {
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
