// Stage: density summation, pressure, the viscous normalisation and the shifting gradient.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "solver/model/eos.hpp"
#include "solver/step/cluster_pass.hpp"

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

void Simulation::SlotFields::resize(std::size_t n) {
  for (std::vector<float>* f : {&x, &y, &vx, &vy, &m, &ph, &vol, &mu, &kappa}) f->resize(n);
}

std::size_t Simulation::SlotFields::bytes() const {
  std::size_t b = 0;
  for (const std::vector<float>* f : {&x, &y, &vx, &vy, &m, &ph, &vol, &mu, &kappa})
    b += f->capacity() * sizeof(float);
  return b;
}

// The slots' positions relative to their cluster's reference, in units of h: the pair passes
// then take r_ij in single precision with the error of a distance of a few h, not of the box.
void Simulation::fillSlots() {
  constexpr std::size_t M = ClusterPairs::kM;
  const std::size_t nc = cl_.clusters();
  const std::uint32_t* P = cl_.particle().data();
  const MinImage mi(box_);
  const double ih = kernel_.inv_h;
  slot_.resize(nc * M);
  float* __restrict X = slot_.x.data();
  float* __restrict Y = slot_.y.data();
  const double* XP = p_.x.data()->data();
  const double* R = cl_.ref().data()->data();
  // Padding sits far outside every support, where every kernel term is exactly zero; only the
  // own pair's padding lanes meet (each other) and feed only padding slots. One vector loop over
  // the slots (gathers by particle; padding reads particle 0).
  const std::size_t ns = nc * M;
#pragma omp parallel for simd schedule(static)
  for (std::size_t s = 0; s < ns; ++s) {
    const bool real = P[s] != ClusterPairs::kEmpty;
    const std::size_t i = real ? P[s] : 0, c = s / M;
    const float x = narrow(mi.x(XP[2 * i] - R[2 * c]) * ih);
    const float y = narrow(mi.y(XP[2 * i + 1] - R[2 * c + 1]) * ih);
    X[s] = real ? x : 1e4f;
    Y[s] = real ? y : 1e4f;
  }
}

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
  constexpr std::size_t M = ClusterPairs::kM, L = ClusterPairs::kLanes;
  const std::size_t nf = p_.n_fluid;
  const double ih = kernel_.inv_h, ih2 = ih * ih;
  const float e2 = static_cast<float>(eta2_ * ih2);
  const bool correct = spec_.viscous_correction;
  const std::uint32_t* nbr = nl_.nbr().data();
  const double* X = p_.x.data()->data();
  // The kernel factors of every lane of every cluster pair are kept for the force stage (same
  // positions), in single precision like the kernel terms themselves (cubicSplineTerms).
  // Every lane is written by the pass below.
  resizeKeep(pair_f_, cl_.pairs() * L);
  resizeKeep(pair_g_, cl_.pairs() * L);
  float* PF = pair_f_.data();
  float* PG = pair_g_.data();
  grad_c_.resize(nf);
  sum_w_.resize(nf);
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

  // Fluid pairs over cluster pairs, each once: the sums of w and g q^2 and, when shifting, of
  // f r_ij / h, for both particles (the shifting gradient is odd in r_ij: j takes -f r_ij / h).
  const MinImage mi(box_);
  fillSlots();
  const float *XS = slot_.x.data(), *YS = slot_.y.data();
  const float *OX = cl_.pairOffsetX().data(), *OY = cl_.pairOffsetY().data();
  // A cluster's own pairs count each pair once: lane (b, a) only for a > b.
  alignas(64) float upper[L], ones[L];
  for (std::size_t l = 0; l < L; ++l) upper[l] = l % M > l / M ? 1.0f : 0.0f, ones[l] = 1.0f;
  struct ISide {
    std::size_t own;  // index of the cluster's own pair
    alignas(64) float x[L], y[L];
  };
  auto prepare = [&](std::size_t ci) {
    ISide I;
    I.own = cl_.ownPair(ci);
    rowLanes(XS + M * ci, I.x);
    rowLanes(YS + M * ci, I.y);
    return I;
  };
  // The shifting sums are compiled in only for a scene that shifts (kShift), so that straight
  // channels pay nothing for them.
  auto pass = [&](auto shift_tag) {
    constexpr bool kShift = decltype(shift_tag)::value;
    clusterPass<kShift ? 4 : 2>(
        cl_, acc_, prepare,
        [&](const ISide& I, std::size_t k, std::uint32_t cj, double (*ai)[L], float (*aj)[L]) {
          const float ox = OX[k], oy = OY[k];
          alignas(64) float xj[L], yj[L];
          tileLanes(XS + M * cj, xj);
          tileLanes(YS + M * cj, yj);
          const float* mask = k == I.own ? upper : ones;
          float* pf = PF + L * k;
          float* pg = PG + L * k;
#pragma omp simd
          for (std::size_t l = 0; l < L; ++l) {
            const float dx = I.x[l] - (xj[l] + ox), dy = I.y[l] - (yj[l] + oy);
            const float q2 = dx * dx + dy * dy;
            float w, f, g;
            cubicSplineTerms(q2, e2, w, f, g);
            // In the own pair the lower triangle counts nothing.
            w *= mask[l];
            f *= mask[l];
            g *= mask[l];
            pf[l] = f;
            pg[l] = g;
            const float gq = g * q2;
            ai[0][l] += w;
            ai[1][l] += gq;
            aj[0][l] = w;
            aj[1][l] = gq;
            if constexpr (kShift) {
              ai[2][l] += f * dx;
              ai[3][l] += f * dy;
              aj[2][l] = -f * dx;
              aj[3][l] = -f * dy;
            }
          }
        });
  };
  if (shifting) pass(std::true_type{});
  else pass(std::false_type{});

  // Per particle: the slot's totals, the wall neighbours, then density, pressure, kappa and the
  // shifting gradient.
  // In slot order, like the chunks that wrote the sums (the same thread, mostly, and in order).
  const std::uint32_t* SP = cl_.particle().data();
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < cl_.slots(); ++s) {
    if (SP[s] == ClusterPairs::kEmpty) continue;
    const std::size_t i = SP[s];
    // w(0) = 2/3 is i itself.
    double sum_w = 2.0 / 3.0 + slotTotal(cl_, acc_[0], s), sum_gq = slotTotal(cl_, acc_[1], s);
    double gcx = 0, gcy = 0;
    if (shifting) {
      gcx = d_.h * slotTotal(cl_, acc_[2], s);
      gcy = d_.h * slotTotal(cl_, acc_[3], s);
    }
    const double xi = X[2 * i], yi = X[2 * i + 1];
    // The wall neighbours: their kernel terms a block at a time as one vector loop (the roots
    // and divisions pipelined), then summed in list order.
    for (std::size_t k0 = nl_.wallBegin(i); k0 < nl_.end(i); k0 += kWallBlock) {
      const std::size_t nb = std::min(kWallBlock, nl_.end(i) - k0);
      alignas(64) double bdx[kWallBlock], bdy[kWallBlock], bq2[kWallBlock];
      alignas(64) float bw[kWallBlock], bf[kWallBlock], bg[kWallBlock];
#pragma omp simd
      for (std::size_t b = 0; b < nb; ++b) {
        const std::uint32_t j = nbr[k0 + b];
        const double dx = mi.x(xi - X[2 * j]), dy = mi.y(yi - X[2 * j + 1]);
        bdx[b] = dx;
        bdy[b] = dy;
        bq2[b] = (dx * dx + dy * dy) * ih2;
        cubicSplineTerms(narrow(bq2[b]), e2, bw[b], bf[b], bg[b]);
      }
      for (std::size_t b = 0; b < nb; ++b) {
        sum_w += bw[b];
        sum_gq += bg[b] * bq2[b];
        gcx += bf[b] * bdx[b];
        gcy += bf[b] * bdy[b];
      }
    }
    const double u = mi.x(xi - spec_.stenosis_center);
    const double w = shifting ? shiftWeight(p_.x[i], u) : 0.0;
    grad_c_[i] = w > 0 ? Vec2(w * gc_scale * gcx, w * gc_scale * gcy) : Vec2::Zero();
    const double sw = kernel_.sigma * sum_w, sg = kernel_.sigma * sum_gq;
    sum_w_[i] = sw;
    p_.rho[i] = p_.mass[i] * sw;
    p_.kappa[i] = correct && sg < 0 ? -2.0 * sw / sg : 1.0;
    p_.p[i] = taitPressure(p_.rho[i], p_.rho0[i], p_.eos_b[i]);
  }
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
