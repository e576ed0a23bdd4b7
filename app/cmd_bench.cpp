// rbcflow bench: fluid particle-steps per second on a periodic Poiseuille channel at the paper's
// capillary resolution, per thread count, with the time of every stage and the memory use.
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

}  // namespace

int benchCommand(const BenchOptions& o) {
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

    nlohmann::json stages = nlohmann::json::object();
    for (const StageTime& st : sim.stageTimes()) stages[st.name] = st.seconds;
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
                        {"peak_rss_mib", peakMiB()},
                        {"stages", stages}};
    if (o.json) {
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("poiseuille-12800  threads %d  %zu fluid particles  %d steps  %.3f s  "
                  "%.2f M particle-steps/s  (%.1f ns each)  %zu neighbour builds\n",
                  threads, sim.particles().n_fluid, o.steps, wall, rate / 1e6, 1e9 / rate,
                  sim.neighbors().builds() - builds0);
      for (const StageTime& st : sim.stageTimes())
        std::printf("  %-14s %8.4f s  %5.1f %%\n", st.name, st.seconds, 100 * st.seconds / wall);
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
