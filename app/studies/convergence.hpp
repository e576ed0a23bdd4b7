// rbcflow bench --convergence: the shipped single-cell capillary at each spacing (membrane
// rescaled with it, atResolution) as a sweep plan in OUT/dx_<um>um, run by executeSweep like any
// study (resumable; under mpirun over the ranks), then the table of each run's DI and velocity
// at end/2 and end with the differences to the finest run that finished.
#pragma once

#include <string>
#include <vector>

namespace rbcflow::app {

struct ConvergenceOptions {
  std::vector<double> dx = {0.4e-6, 0.3e-6, 0.2e-6, 0.15e-6};  // [m]
  double end = 2e-4;  // [s]; DI and velocity are reported at end/2 and end
  int threads = 0;    // OpenMP threads per run; 0: all cores
  std::string out;    // empty: out/convergence
  bool json = false;  // one JSON object per spacing instead of the table
};
// 0 when every run finished, 3 when one failed, 2 for bad input, 130 interrupted.
int convergenceStudy(const ConvergenceOptions& o);

}  // namespace rbcflow::app
