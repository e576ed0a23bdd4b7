// Stage: wall pressure; and the wall geometry the other stages read.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "solver/model/eos.hpp"

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Kernel-weighted mean pressure of the neighbours j >= lo of particle i that are fluid
// (j < n_fluid): the pressure of a particle that takes it from the fluid around it (Adami et al.
// 2012). Empty when no such neighbour is within the support.
std::optional<double> Simulation::fluidPressureAround(std::size_t i, std::size_t lo) const {
  const std::size_t nf = p_.n_fluid;
  const double s2 = d_.support * d_.support;
  const auto& nbr = nl_.nbr();
  const Vec2 xi = p_.x[i];
  double sum_w = 0, sum_pw = 0;
  for (std::uint32_t k = nl_.begin(i); k < nl_.end(i); ++k) {
    const std::uint32_t j = nbr[k];
    if (j < lo || j >= nf) continue;
    const double r2 = box_.separation(xi, p_.x[j]).squaredNorm();
    if (r2 >= s2) continue;
    const double w = kernel_.w(std::sqrt(r2));
    sum_w += w;
    sum_pw += p_.p[j] * w;
  }
  if (!(sum_w > 0)) return std::nullopt;
  return sum_pw / sum_w;
}

// Wall pressure as the kernel-weighted average of the neighbouring fluid pressure (Adami et al.
// 2012 without the hydrostatic term: our body forces drive the flow, they are not balanced by a
// pressure gradient). The wall density follows from the inverse Tait law.
void Simulation::wallPressureStage() {
  const std::size_t nf = p_.n_fluid, n = p_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t i = nf; i < n; ++i) {
    p_.p[i] = fluidPressureAround(i, 0).value_or(0.0);
    p_.rho[i] = taitDensity(p_.p[i], p_.rho0[i], p_.eos_b[i]);
  }
}

// Distance of particle i from the surface of wall `side`, floored at half a spacing (where the
// first fluid row starts) so the extrapolated wall velocity stays bounded.
double Simulation::wallDistance(std::size_t i, int side) const {
  return std::max(signedWallDistance(spec_, p_.x[i], side), 0.5 * spec_.dx);
}

// The constriction of the scene's walls at x (derived.hpp).
double Simulation::wallRise(double x) const { return rbcflow::wallRise(spec_, x); }

// True when x is more than half a spacing inside a wall (past the first wall layer).
bool Simulation::insideWall(const Vec2& x) const {
  const double tol = -0.5 * spec_.dx;
  auto behind = [&](int side) { return signedWallDistance(spec_, x, side) < tol; };
  if (!box_.periodic[0] && (behind(kLeft) || behind(kRight))) return true;
  return !box_.periodic[1] && (behind(kBottom) || behind(kTop));
}

}  // namespace rbcflow
