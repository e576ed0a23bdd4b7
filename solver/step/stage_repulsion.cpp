// Stage: the Lennard-Jones repulsion (paper Eq. 8).
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Lennard-Jones repulsion per unit mass (paper Eq. 8):
//   F_ij = D [(r0/r)^12 - (r0/r)^4] r_ij / r^2 for r < r0,
// between fluid and membrane particles, between membranes of different cells, and between
// membranes and walls, and between fluid and walls. Membrane nodes come first in every (sorted)
// neighbour list and walls last, so a fluid particle only looks at the two ends of its list.
void Simulation::repulsionStage() {
  const std::size_t nm = p_.n_membrane, nf = p_.n_fluid;
  const double r02 = repulsion_r0_ * repulsion_r0_, dd = repulsion_d_;
  const auto& nbr = nl_.nbr();
  auto lj = [&](std::size_t i, std::uint32_t j) -> Vec2 {
    const Vec2 d = box_.separation(p_.x[i], p_.x[j]);
    const double r2 = d.squaredNorm();
    if (r2 >= r02 || r2 <= 0) return Vec2::Zero();
    const double s2 = r02 / r2, s4 = s2 * s2, s12 = s4 * s4 * s4;
    return (dd * (s12 - s4) / r2) * d;
  };
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < nf; ++i) {
    Vec2 acc = Vec2::Zero();
    if (i < nm) {
      // A membrane node: every neighbour except the nodes of its own ring.
      for (std::uint32_t k = nl_.begin(i); k < nl_.end(i); ++k) {
        const std::uint32_t j = nbr[k];
        if (j < nm && p_.cell[j] == p_.cell[i]) continue;
        acc += lj(i, j);
      }
    } else {
      // Plasma and cytoplasm: the membrane nodes at the head of the list, and the wall particles
      // at its tail (fluid-wall repulsion is our addition: it keeps a strongly driven fluid from
      // entering the wall, which the leak counter demands; it is zero at the initial spacing).
      for (std::uint32_t k = nl_.begin(i); k < nl_.end(i) && nbr[k] < nm; ++k) acc += lj(i, nbr[k]);
      for (std::uint32_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) acc += lj(i, nbr[k]);
    }
    p_.a[i] += acc;
  }
}

}  // namespace rbcflow
