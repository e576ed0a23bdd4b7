// Stage: the health check, and the report of a failure.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Watchdog: non-finite values, fluid outside the domain, density deviation past the threshold.
bool Simulation::healthStage() {
  const std::size_t nf = p_.n_fluid;
  for (std::size_t i = 0; i < nf; ++i) {
    const Vec2& x = p_.x[i];
    if (!x.allFinite() || !p_.v[i].allFinite() || !p_.a[i].allFinite() ||
        !std::isfinite(p_.rho[i]) || !std::isfinite(p_.p[i])) {
      failure_ = describe(i, "non-finite state");
      return false;
    }
    // A particle crossing more than h/2 per step means the integration has become unstable.
    if (p_.v[i].norm() * last_dt_ > 0.5 * d_.h) {
      failure_ = describe(i, "moved more than h/2 in one step");
      return false;
    }
    // Inside a wall: past the surface by more than half a spacing, i.e. beyond the first layer
    // of wall particles (the surface itself is not a hard boundary in SPH).
    if (insideWall(x)) {
      failure_ = describe(i, "entered a wall");
      return false;
    }
    // Plasma and cytoplasm only: a membrane node's number density counts both sides of the
    // membrane and the neighbouring nodes, so it is not a fluid density (see docs/model.md).
    if (i >= p_.n_membrane &&
        std::abs(p_.rho[i] / p_.rho0[i] - 1.0) > spec_.max_density_deviation) {
      failure_ = describe(i, "density deviation");
      return false;
    }
  }
  // Wall particles carry a density and a pressure too: a state with a non-finite one is not good.
  for (std::size_t i = nf; i < p_.size(); ++i)
    if (!std::isfinite(p_.rho[i]) || !std::isfinite(p_.p[i])) {
      failure_ = describe(i, "non-finite state");
      return false;
    }
  return true;
}

// Evaluate each force term on particle i alone, to name the largest in a failure report.
Failure Simulation::describe(std::size_t i, const std::string& reason) const {
  Failure f;
  f.reason = reason;
  f.kind = p_.kind[i];
  f.index = i;
  f.x = p_.x[i];
  f.step = step_;
  f.t = t_;
  // Brute force over all particles: after a blow-up the neighbour lists may be stale.
  const PairAccel fluid_terms = forceTerms(i);
  const Vec2 &pres = fluid_terms.pressure, &visc = fluid_terms.viscous;
  const bool driven = p_.kind[i] == Kind::Plasma &&
                      (spec_.drive_mode == DriveMode::Uniform || p_.x[i].x() < spec_.band_width);
  const Vec2 body = driven ? driveForce(spec_) : Vec2::Zero();
  // A non-finite term counts as the largest.
  auto size = [](const Vec2& a) { return a.allFinite() ? a.norm() : HUGE_VAL; };
  const std::pair<const char*, double> terms[] = {
      {"pressure", size(pres)}, {"viscous", size(visc)}, {"body_force", size(body)}};
  const auto* best = std::max_element(std::begin(terms), std::end(terms),
                                      [](auto& a, auto& b) { return a.second < b.second; });
  f.largest_term = best->first;
  f.largest_term_value = best->second;
  // The usual cure for each kind of failure, with this scene's values.
  std::ostringstream cure;
  if (reason == "density deviation" || reason == "entered a wall")
    cure << "a stiffer fluid, sph.sound_speed_factor above its " << spec_.sound_speed_factor
         << " (c0 = " << d_.c0 << " m/s), or a smaller time.cfl";
  else
    cure << "a smaller time.cfl (now " << spec_.cfl << ")"
         << (spec_.dt > 0 ? " or time.dt" : "") << ", or a smaller dx";
  f.remedy = cure.str();
  return f;
}

}  // namespace rbcflow
