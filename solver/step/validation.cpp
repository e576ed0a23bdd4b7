#include "solver/step/validation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "solver/model/analytic.hpp"
#include "solver/step/simulation.hpp"

namespace rbcflow {

namespace {
constexpr double kGap = 1e-3;        // [m]
constexpr double kNu = 1e-6;         // [m^2/s]
constexpr double kRho = 1000.0;      // [kg/m^3]
constexpr double kForce = 2e-4;      // Poiseuille body force [m/s^2]
constexpr double kPlate = 2.5e-5;    // Couette plate speed [m/s]
constexpr double kU0 = 2.5e-5;       // velocity scale of both cases [m/s]
constexpr int kStripLength = 10;     // periodic strip length in particles
}  // namespace

const char* validationCaseName(ValidationCase c) {
  return c == ValidationCase::Poiseuille ? "poiseuille" : "couette";
}

SceneSpec morrisScene(ValidationCase c, int resolution) {
  SceneSpec s;
  s.name = validationCaseName(c);
  s.dx = kGap / resolution;
  s.height = kGap;
  s.length = kStripLength * s.dx;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.bottom = {SideType::Wall, {0, 0}};
  s.top = {SideType::Wall, {c == ValidationCase::Couette ? kPlate : 0.0, 0}};
  s.plasma = {kRho, kNu * kRho};
  s.body_force = {c == ValidationCase::Poiseuille ? kForce : 0.0, 0};
  s.expected_speed = kU0;
  s.end_time = kSteadyTime;
  s.output_interval = kValidationTimes.front();
  return s;
}

void runValidation(ValidationCase c, int resolution,
                   const std::function<void(const ValidationRow&)>& row) {
  const SceneSpec spec = morrisScene(c, resolution);
  Simulation sim(spec);
  const auto t0 = std::chrono::steady_clock::now();

  // Compare every fluid particle's x-velocity with the series solution at its height.
  auto compare = [&](double t, bool steady) {
    const Particles& p = sim.particles();
    const double t_exact = steady ? std::numeric_limits<double>::infinity() : t;
    double err2 = 0, ref2 = 0, linf = 0;
    for (std::size_t i = 0; i < p.n_fluid; ++i) {
      const double y = p.x[i].y();
      const double ue = c == ValidationCase::Poiseuille
                            ? poiseuilleVelocity(y, t_exact, kGap, kNu, kForce)
                            : couetteVelocity(y, t_exact, kGap, kNu, kPlate);
      const double e = p.v[i].x() - ue;
      err2 += e * e;
      ref2 += ue * ue;
      linf = std::max(linf, std::abs(e));
    }
    ValidationRow r;
    r.which = c;
    r.resolution = resolution;
    r.t = t;
    r.steady = steady;
    r.l2_rel = std::sqrt(err2 / ref2);
    r.linf_rel = linf / kU0;
    r.steps = sim.stepCount();
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.failed = sim.failure().has_value();
    row(r);
  };

  for (double t : kValidationTimes) {
    sim.advanceTo(t);
    compare(t, false);
    if (sim.failure()) return;
  }
  sim.advanceTo(kSteadyTime);
  compare(kSteadyTime, true);
}

}  // namespace rbcflow
