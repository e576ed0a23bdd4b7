// rbcflow bench: the speed of the solver, fluid particle-steps per second on a periodic
// Poiseuille channel at the paper's capillary resolution per thread count, with the time of every
// stage, the memory use and the cost of output; and the paper's two-cell capillary with the
// default and the fixed step. Printed as a table, or one JSON object per case.
#pragma once

#include <vector>

namespace rbcflow::app {

struct BenchOptions {
  bool json = false;
  int steps = 1000;
  std::vector<int> threads = {1, 2};
  int output_every = 1000;  // steps between frames in the output-cost case; 0 = skip it
  bool capillary = true;    // also time the two-cell capillary (default and fixed dt)
};
// Run the cases and print them; 0, or 3 when a timed run fails.
int runBench(const BenchOptions& o);

}  // namespace rbcflow::app
