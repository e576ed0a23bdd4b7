// Stage: density summation, pressure, the viscous normalisation and the shifting gradient.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "solver/eos.hpp"

#include "solver/simulation_stages.hpp"

namespace rbcflow {

// Number-density summation rho_i = m_i sum_j W_ij (Hu & Adams form; includes i itself and the
// walls), the Tait pressure, and the normalisation kappa_i of the Morris viscous sum:
// kappa_i = -2 / tr(sum_j V_j G_ij r_ij r_ij), which is 1 on a continuum and removes the
// lattice error of model.md §6. V_j is taken as V_i = 1/sigma_i. Also the concentration
// gradient grad C_i = dx^2 sum_j grad_i W_ij of the particle shifting (docs/model.md), over every
// neighbour: zero on a full lattice, pointing towards crowded neighbours, times a weight that
// keeps it only where the lattice rows must merge and split, across a stenosis' constriction,
// and not next to a cell: there the gap the repulsion keeps open is part of the equilibrium,
// and shifting the fluid that sees it pushes that fluid into the membrane.
void Simulation::densityStage() {
  constexpr std::size_t B = NeighborList::kBlock;
  const std::size_t nf = p_.n_fluid;
  const double ih2 = kernel_.inv_h * kernel_.inv_h;
  const float e2 = static_cast<float>(eta2_ * ih2);
  const bool correct = spec_.viscous_correction;
  const std::uint32_t* nbr = nl_.nbr().data();
  const std::uint32_t* bp = nl_.blockPairs().data();
  const double* X = p_.x.data()->data();
  // The kernel factors of every fluid pair are kept for the force stage (same positions), in
  // single precision like the kernel terms themselves (cubicSplineTerms).
  if (pair_f_.size() != nl_.blockPairs().size()) {
    pair_f_ = std::vector<float>(nl_.blockPairs().size());  // exact size, see NeighborList
    pair_g_ = std::vector<float>(nl_.blockPairs().size());
  }
  float* PF = pair_f_.data();
  float* PG = pair_g_.data();
  grad_c_.resize(nf);
  const double gc_scale = kernel_.sigma * ih2 * spec_.dx * spec_.dx;
  // The shifting's weight: 1 across the constriction and a support either side of it, 0 beyond
  // two supports; 0 within two supports of a cell's bounding box (unwrapped around its first
  // node) and 1 beyond three. Between, it rises smoothly (3s^2 - 2s^3), so that no particle
  // shifted towards its sparse side meets an unshifted wall of fluid at a sharp edge.
  const bool shifting = spec_.stenosis_throat > 0 && spec_.particle_shifting > 0;
  const double half_zone = 0.5 * spec_.stenosis_length + d_.support;
  std::vector<std::pair<Vec2, Vec2>> cell_boxes;
  if (shifting)
    for (const Cell& c : cells_) {
      const std::vector<Vec2> u = unwrappedNodes(c);
      Vec2 lo = u[0], hi = u[0];
      for (const Vec2& q : u) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      cell_boxes.emplace_back(lo, hi);
    }
  auto rise = [](double s) {
    s = std::clamp(s, 0.0, 1.0);
    return s * s * (3.0 - 2.0 * s);
  };
  auto shiftWeight = [&](const Vec2& x, double u) {
    double w = 1.0 - rise((std::abs(u) - half_zone) / d_.support);
    for (const auto& [lo, hi] : cell_boxes) {
      if (w == 0) break;
      // Distance from the box, on the periodic image of x nearest to the box's centre.
      const Vec2 c = 0.5 * (lo + hi), q = c + box_.separation(x, c);
      const Vec2 out = (lo - q).cwiseMax(q - hi).cwiseMax(Vec2::Zero());
      w *= rise((out.norm() - 2 * d_.support) / d_.support);
    }
    return w;
  };
  const MinImage mi(box_);
  // The shifting sums are compiled in only for a scene that shifts (kShift), so that straight
  // channels pay nothing for them.
  auto blocks = [&](auto shift_tag) {
    constexpr bool kShift = decltype(shift_tag)::value;
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < nl_.blocks(); ++b) {
      // Fluid neighbours, vectorised across the particles of the block; w(0) = 2/3 is i itself.
      // gcx, gcy: the shifting gradient's sum.
      alignas(64) double xi[B], yi[B], sum_w[B], sum_gr2[B];
      alignas(64) double gcx[B] = {}, gcy[B] = {};
      for (std::size_t l = 0; l < B; ++l) {
        const std::size_t i = std::min(b * B + l, nf - 1);
        xi[l] = X[2 * i];
        yi[l] = X[2 * i + 1];
        sum_w[l] = 2.0 / 3.0;
        sum_gr2[l] = 0;
      }
      const std::size_t base = nl_.blockBegin(b), rows = nl_.blockLength(b);
      for (std::size_t r = 0; r < rows; ++r) {
#pragma omp simd
        for (std::size_t l = 0; l < B; ++l) {
          const std::size_t k = base + r * B + l;
          const std::uint32_t j = bp[k];
          const double dx = mi.x(xi[l] - X[2 * j]), dy = mi.y(yi[l] - X[2 * j + 1]);
          const double r2 = dx * dx + dy * dy;
          float w, f, g;
          cubicSplineTerms(static_cast<float>(r2 * ih2), e2, w, f, g);
          PF[k] = f;
          PG[k] = g;
          // Padding rows list i itself; a product, since GCC does not vectorise a select here.
          sum_w[l] += w * (r2 > 0 ? 1.0f : 0.0f);
          sum_gr2[l] += g * r2;
          if constexpr (kShift) {
            gcx[l] += f * dx;
            gcy[l] += f * dy;
          }
        }
      }
      for (std::size_t l = 0; l < B && b * B + l < nf; ++l) {
        const std::size_t i = b * B + l;
        // Wall neighbours.
        for (std::size_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) {
          const std::uint32_t j = nbr[k];
          const double dx = mi.x(xi[l] - X[2 * j]), dy = mi.y(yi[l] - X[2 * j + 1]);
          const double r2 = dx * dx + dy * dy;
          float w, f, g;
          cubicSplineTerms(static_cast<float>(r2 * ih2), e2, w, f, g);
          sum_w[l] += w;
          sum_gr2[l] += g * r2;
          if constexpr (kShift) {
            gcx[l] += f * dx;
            gcy[l] += f * dy;
          }
        }
        const double u = mi.x(xi[l] - spec_.stenosis_center);
        const double w = kShift ? shiftWeight(p_.x[i], u) : 0.0;
        grad_c_[i] = w > 0 ? Vec2(w * gc_scale * gcx[l], w * gc_scale * gcy[l]) : Vec2::Zero();
        const double sw = kernel_.sigma * sum_w[l], sg = kernel_.sigma * ih2 * sum_gr2[l];
        p_.rho[i] = p_.mass[i] * sw;
        p_.kappa[i] = correct && sg < 0 ? -2.0 * sw / sg : 1.0;
        p_.p[i] = taitPressure(p_.rho[i], p_.rho0[i], p_.eos_b[i]);
      }
    }
  };
  if (shifting) blocks(std::true_type{});
  else blocks(std::false_type{});
  // sph.density = "membrane_from_fluid": a membrane node takes the pressure of the plasma and
  // cytoplasm around it, as a wall particle does, and the Tait density of that pressure. Its
  // summed number density, which counts the ring's own nodes along a line and the gaps the
  // repulsion keeps open, then no longer sets a pressure of its own (docs/model.md).
  if (spec_.density_mode == DensityMode::MembraneFromFluid)
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < p_.n_membrane; ++i)
      if (const std::optional<double> pf = fluidPressureAround(i, p_.n_membrane)) {
        p_.p[i] = *pf;
        p_.rho[i] = taitDensity(*pf, p_.rho0[i], p_.eos_b[i]);
      }
}

}  // namespace rbcflow
