// Validation against the analytic transient solutions of model.md §6 (Morris et al. 1997).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

enum class ValidationCase { Poiseuille, Couette };
const char* validationCaseName(ValidationCase c);

// One comparison of the SPH velocity profile with the series solution.
struct ValidationRow {
  ValidationCase which = ValidationCase::Poiseuille;
  int resolution = 0;     // particles across the gap
  double t = 0;           // simulated time [s]
  bool steady = false;    // compared with the steady profile at t = steady_time
  double l2_rel = 0;      // ||u - u_exact||_2 / ||u_exact||_2 over all fluid particles
  double linf_rel = 0;    // max |u - u_exact| / u0
  std::uint64_t steps = 0;
  double wall_s = 0;
  bool failed = false;    // the run stopped on a health failure
};

// The times of model.md §6 and the time treated as steady (slowest mode decayed to < 1e-6).
inline const std::vector<double> kValidationTimes = {0.0225, 0.045, 0.1125, 0.225};
constexpr double kSteadyTime = 1.5;

// The Morris et al. set-up (gap 1 mm, nu = 1e-6, rho = 1000, u0 = 2.5e-5 m/s) at `resolution`
// particles across the gap, as a scene; a periodic strip 10 particles long.
SceneSpec morrisScene(ValidationCase c, int resolution);

// Run one case at one resolution; `row` is called as each comparison becomes available.
void runValidation(ValidationCase c, int resolution,
                   const std::function<void(const ValidationRow&)>& row);

}  // namespace rbcflow
