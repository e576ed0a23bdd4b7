// rbcflow bench: the speed bench (app/run/bench.hpp); --sensitivity and --convergence are
// studies (app/studies/sensitivity.hpp, convergence.hpp), dispatched by main.cpp.
#include "app/cli/commands.hpp"

namespace rbcflow::app {

int benchCommand(const BenchOptions& o) { return runBench(o); }

}  // namespace rbcflow::app
