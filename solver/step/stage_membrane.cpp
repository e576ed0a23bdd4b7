// Stage: the membrane ring forces (paper Eqs. 1-4).
#include "solver/step/simulation.hpp"

#include "solver/model/membrane.hpp"

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Membrane positions of one cell made continuous across periodic boundaries (node 0 as it is).
std::vector<Vec2> Simulation::unwrappedNodes(const Cell& c) const {
  std::vector<Vec2> u(c.count);
  u[0] = p_.x[c.first];
  for (std::size_t k = 1; k < c.count; ++k)
    u[k] = u[k - 1] + box_.separation(p_.x[c.first + k], p_.x[c.first + k - 1]);
  return u;
}

// Ring forces of every cell (paper Eqs. 1-4) as accelerations F/m of its nodes, into ring_a_.
// A bending angle approaching pi, where tan^2(theta/2) diverges, stops the run as a failure of
// that cell.
void Simulation::ringStage() {
  ring_a_.resize(p_.n_membrane);
  std::vector<MembraneForces> result(cells_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    Cell& cell = cells_[c];
    const std::vector<Vec2> u = unwrappedNodes(cell);
    std::vector<Vec2> f(cell.count, Vec2::Zero());
    result[c] = ringForces(u.data(), cell.count, cell.params, f.data());
    cell.energy = result[c].energy;
    for (std::size_t k = 0; k < cell.count; ++k)
      ring_a_[cell.first + k] = f[k] / p_.mass[cell.first + k];
  }
  for (std::size_t c = 0; c < cells_.size() && !failure_; ++c)
    if (result[c].min_one_plus_cos < kMinOnePlusCos) {
      const std::size_t i = cells_[c].first + result[c].sharpest_node;
      failure_ = describe(i, "bending angle approaching pi (tan^2(theta/2) diverges) in cell " +
                                 std::to_string(c) + " at node " +
                                 std::to_string(result[c].sharpest_node));
    }
}

// The ring forces added to the pair terms' accelerations; the last sub-step has already
// evaluated them at these positions.
void Simulation::membraneStage() {
  if (!ring_current_) ringStage();
  ring_current_ = false;
  for (std::size_t i = 0; i < p_.n_membrane; ++i) p_.a[i] += ring_a_[i];
}

// Multiple time stepping of the membrane (r-RESPA, Tuckerman, Berne & Martyna 1992): within one
// step dt of the pair terms, the membrane nodes take nsub velocity-Verlet sub-steps of dt / nsub
// under their ring forces alone. The slow half kicks (pair terms, repulsion) are the step's own;
// the nodes' x(n+1) and v(n+1/2)-with-ring come out of the sub-steps, and ring_a_ holds the ring
// accelerations at x(n+1). Membrane nodes are particles [0, n_membrane); they wrap like any.
void Simulation::substepMembrane(double dt, int nsub) {
  const std::size_t nm = p_.n_membrane;
  const double h = dt / nsub;
  for (int s = 0; s < nsub && !failure_; ++s) {
    for (std::size_t i = 0; i < nm; ++i) {
      p_.v[i] += 0.5 * h * ring_a_[i];
      p_.x[i] += h * p_.v[i];
      box_.wrap(p_.x[i]);
    }
    ringStage();
    for (std::size_t i = 0; i < nm; ++i) p_.v[i] += 0.5 * h * ring_a_[i];
  }
  ring_current_ = !failure_;
}

}  // namespace rbcflow
