// Google Benchmark: one SPH step of a periodic Poiseuille channel at the paper's resolution
// (dx = 0.2 um, 50 particles across) for growing channel lengths, so that time and memory per
// particle can be compared across sizes. Items are fluid particle-steps.
#include <benchmark/benchmark.h>

#include "solver/simulation.hpp"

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

}  // namespace

BENCHMARK_MAIN();
