// Google Benchmark: one SPH step of a periodic Poiseuille channel at the paper's resolution
// (dx = 0.2 um, 50 particles across) for growing channel lengths, so that time and memory per
// particle can be compared across sizes; and each pair stage alone (density, forces) and the
// membrane and repulsion stages of the two-cell capillary, timed by the Simulation's own stage
// timers. Items are fluid particle-steps.
#include <benchmark/benchmark.h>

#include <cstring>
#include <string>

#include "solver/scene/scene_parse.hpp"
#include "solver/step/simulation.hpp"

namespace {

rbcflow::SceneSpec channel(int columns) {
  rbcflow::SceneSpec s;
  s.dx = 0.2e-6;
  s.length = columns * s.dx;
  s.height = 50 * s.dx;
  s.left = s.right = {rbcflow::SideType::Periodic, {0, 0}};
  s.plasma = {1025.0, 1e-3};
  s.body_force = {1e4, 0};
  s.expected_speed = 0.1;
  s.end_time = 1.0;
  return s;
}

void BM_Step(benchmark::State& state) {
  rbcflow::Simulation sim(channel(static_cast<int>(state.range(0))));
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sim.particles().n_fluid));
  state.counters["bytes_per_particle"] =
      static_cast<double>(sim.memoryBytes()) / sim.particles().size();
}
BENCHMARK(BM_Step)->Arg(64)->Arg(256)->Arg(1024)->Unit(benchmark::kMicrosecond);

// One stage of a whole step: each iteration steps once and counts only that stage's time
// (manual time from Simulation::stageTimes()).
void stageBenchmark(benchmark::State& state, rbcflow::Simulation& sim, const char* stage) {
  const auto seconds = [&] {
    for (const rbcflow::StageTime& t : sim.stageTimes())
      if (std::strcmp(t.name, stage) == 0) return t.seconds;
    state.SkipWithError((std::string("no stage ") + stage).c_str());
    return 0.0;
  };
  for (auto _ : state) {
    const double before = seconds();
    sim.step();
    state.SetIterationTime(seconds() - before);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sim.particles().n_fluid));
}

// The pair stages on the 12,800-particle channel of `rbcflow bench`.
void BM_ChannelStage(benchmark::State& state, const char* stage) {
  rbcflow::Simulation sim(channel(256));
  stageBenchmark(state, sim, stage);
}
BENCHMARK_CAPTURE(BM_ChannelStage, density, "density")->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ChannelStage, forces, "forces")->UseManualTime()->Unit(benchmark::kMicrosecond);

// Every stage of the default scene (the two-cell capillary), the cells' stages included.
void BM_CapillaryStage(benchmark::State& state, const char* stage) {
  const rbcflow::ParseResult r =
      rbcflow::parseSceneFile(RBCFLOW_SOURCE_DIR "/assets/scenes/capillary_two_cells.toml");
  if (!r.spec) {
    state.SkipWithError("the default scene does not parse");
    return;
  }
  rbcflow::Simulation sim(*r.spec);
  stageBenchmark(state, sim, stage);
}
BENCHMARK_CAPTURE(BM_CapillaryStage, density, "density")->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CapillaryStage, forces, "forces")->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CapillaryStage, membrane, "membrane")->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CapillaryStage, repulsion, "repulsion")->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
