// Stage: the momentum equation's pair terms and the drive (paper Eq. 5); and the same terms
// for one particle by brute force, for failure reports.
#include "solver/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "solver/simulation_stages.hpp"

namespace rbcflow {

// The pair law of paper Eq. 5: one neighbour's share of particle i's sums, as coefficients.
// The pressure share is -pressureShare(..) r_ij, the viscous share viscousShare(..) (v_i - v_j)
// / rho_i, with P = p / rho^2, V = m / rho, and F, G the pressure and viscous kernel factors
// (grad_i W_ij = F r_ij; G = r_ij . grad_i W_ij / (r_ij^2 + eta^2)). The vector loops of
// forceStage (in kernel units, F and G from the density stage) and the per-particle reference
// pairAccel (in SI units) both evaluate these, so that they cannot drift apart.
template <class T>
inline T pressureShare(T m_j, T P_i, T P_j, T F) {
  return m_j * (P_i + P_j) * F;
}
template <class T>
inline T viscousShare(T V_j, T mu_i, T mu_j, T kappa_i, T kappa_j, T G) {
  return V_j * (mu_i + mu_j) * T(0.5) * (kappa_i + kappa_j) * G;
}

// Momentum (paper Eq. 5, corrected as in model.md §2):
//   dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
//             + sum_j m_j (mu_i + mu_j) G_ij kappa_ij / (rho_i rho_j) v_ij + f_i,
// G_ij = r_ij . grad_i W_ij / (r_ij^2 + eta^2), kappa_ij = (kappa_i + kappa_j)/2. The pressure
// term takes the Thomas & Couchman gradient (CubicSpline2D::pressureGradFactor) against the
// pairing instability; the viscous term the kernel's own. A wall neighbour j takes the velocity
// extrapolated through the wall surface (Morris et al. 1997): v_j = v_w - (d_j / d_i)(v_i - v_w),
// which makes the wall no-slip at its surface to second order.
inline PairAccel Simulation::pairAccel(std::size_t i, std::uint32_t j, const Vec2& d, double r2) const {
  const std::size_t nf = p_.n_fluid;
  const double r = std::sqrt(r2), f = kernel_.pressureGradFactor(r);
  const double rhoi = p_.rho[i], rhoj = p_.rho[j], mj = p_.mass[j];
  const Vec2& vi = v_eval_[i];
  PairAccel out;
  // Symmetric pressure term.
  out.pressure = -pressureShare(mj, p_.p[i] / (rhoi * rhoi), p_.p[j] / (rhoj * rhoj), f) * d;
  // Morris viscous term, with the mirrored velocity, i's viscosity and i's normalisation for wall
  // neighbours.
  Vec2 vj;
  double muj, kappaj;
  if (j < nf) {
    vj = v_eval_[j];
    muj = p_.mu[j];
    kappaj = p_.kappa[j];
  } else {
    const std::size_t w = j - nf;
    const int side = p_.wall_side[w];
    const Vec2& vw = wall_velocity_[side];
    // The mirror ratio d_j / d_i is capped at 3, its largest value on a flat wall (d_i = dx/2,
    // d_j = 3dx/2): deeper layers under a sloping wall would otherwise multiply the viscous
    // coupling and break the explicit viscous time-step limit.
    const double ratio = std::min(p_.wall_depth[w] / wallDistance(i, side), 3.0);
    vj = vw - ratio * (vi - vw);
    muj = p_.mu[i];
    kappaj = p_.kappa[i];
  }
  const double g = r2 * kernel_.gradFactor(r) / (r2 + eta2_);
  out.viscous = (viscousShare(mj / rhoj, p_.mu[i], muj, p_.kappa[i], kappaj, g) / rhoi) * (vi - vj);
  return out;
}

void Simulation::forceStage() {
  const std::size_t nf = p_.n_fluid, n = p_.size();
  const double ih2 = kernel_.inv_h * kernel_.inv_h, fscale = kernel_.sigma * ih2;
  const double s2 = d_.support * d_.support, e2 = eta2_ * ih2;
  // Drive (model.md §4): the uniform body force on all plasma, or the inlet pressure as a body
  // force on the plasma in the band x < band_width.
  const Vec2 body = driveForce(spec_);
  const bool band = spec_.drive_mode == DriveMode::InletBand;

  // What the pair terms read of a neighbour, one record per particle (a neighbour's fields then
  // share one address): position, velocity, mass, p/rho^2, volume m/rho, viscosity, kappa.
  src_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    src_[i] = {p_.x[i].x(), p_.x[i].y(), v_eval_[i].x(), v_eval_[i].y(), p_.mass[i],
               p_.p[i] / (p_.rho[i] * p_.rho[i]), p_.mass[i] / p_.rho[i], p_.mu[i], p_.kappa[i]};

  constexpr std::size_t B = NeighborList::kBlock;
  const std::uint32_t* nbr = nl_.nbr().data();
  const std::uint32_t* bp = nl_.blockPairs().data();
  const PairSource* S = src_.data();
  const float *PF = pair_f_.data(), *PG = pair_g_.data();
  const MinImage mi(box_);
  // Transport velocity (Adami et al. 2013, docs/model.md): the background-pressure acceleration
  //   a_b,i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij,  p_b = transport_velocity rho0 c0^2,
  // with the pressure term's gradient; it moves plasma and cytoplasm in the drift, not their
  // momentum. Its sums are compiled in only for a scene that uses it (kTransport).
  const double pb_factor = 7.0 * spec_.transport_velocity;  // rho0 c0^2 = 7 B (Tait, gamma 7)
  auto blocks = [&](auto transport_tag) {
    constexpr bool kTransport = decltype(transport_tag)::value;
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < nl_.blocks(); ++b) {
      // Fluid neighbours, vectorised across the particles of the block, with the kernel factors
      // of the density stage. bgx, bgy: the background-pressure sum.
      alignas(64) double xi[B], yi[B], vxi[B], vyi[B], pri[B], mui[B], ki[B], v2i[B];
      alignas(64) double apx[B] = {}, apy[B] = {}, avx[B] = {}, avy[B] = {};
      alignas(64) double bgx[B] = {}, bgy[B] = {};
      for (std::size_t l = 0; l < B; ++l) {
        const PairSource& si = S[std::min(b * B + l, nf - 1)];
        xi[l] = si.x;
        yi[l] = si.y;
        vxi[l] = si.vx;
        vyi[l] = si.vy;
        pri[l] = si.pr;
        mui[l] = si.mu;
        ki[l] = si.kappa;
        v2i[l] = si.vol * si.vol;
      }
      const std::size_t base = nl_.blockBegin(b), rows = nl_.blockLength(b);
      for (std::size_t r = 0; r < rows; ++r) {
#pragma omp simd
        for (std::size_t l = 0; l < B; ++l) {
          const std::size_t k = base + r * B + l;
          const PairSource& sj = S[bp[k]];
          const double dx = mi.x(xi[l] - sj.x), dy = mi.y(yi[l] - sj.y);
          // Symmetric pressure term.
          const double cp = pressureShare(sj.mass, pri[l], sj.pr, double(PF[k]));
          apx[l] -= cp * dx;
          apy[l] -= cp * dy;
          // Morris viscous term with the symmetric normalisation (kappa_i + kappa_j) / 2.
          const double cv = viscousShare(sj.vol, mui[l], sj.mu, ki[l], sj.kappa, double(PG[k]));
          avx[l] += cv * (vxi[l] - sj.vx);
          avy[l] += cv * (vyi[l] - sj.vy);
          if constexpr (kTransport) {
            const double cb = (v2i[l] + sj.vol * sj.vol) * PF[k];
            bgx[l] += cb * dx;
            bgy[l] += cb * dy;
          }
        }
      }
      for (std::size_t l = 0; l < B && b * B + l < nf; ++l) {
        const std::size_t i = b * B + l;
        // Wall neighbours, into the same sums: pairAccel's mirrored velocity, with i's own
        // viscosity and normalisation for the wall. The mirror distance d_i is per side.
        int side_i = -1;
        double inv_di = 0;
        for (std::size_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) {
          const std::uint32_t j = nbr[k];
          const PairSource& sj = S[j];
          const double dx = mi.x(xi[l] - sj.x), dy = mi.y(yi[l] - sj.y);
          const double r2 = dx * dx + dy * dy;
          if (r2 >= s2) continue;
          double w, f, g;
          cubicSplineTerms(r2 * ih2, e2, w, f, g);
          const std::size_t wi = j - nf;
          const int side = p_.wall_side[wi];
          if (side != side_i) {
            side_i = side;
            inv_di = 1.0 / wallDistance(i, side);
          }
          const double ratio = std::min(p_.wall_depth[wi] * inv_di, 3.0);
          const Vec2& vw = wall_velocity_[side];
          const double cp = pressureShare(sj.mass, pri[l], sj.pr, f);
          apx[l] -= cp * dx;
          apy[l] -= cp * dy;
          // v_i - v_j = (1 + ratio) (v_i - v_w). (The factors 2 and 0.5 of i's own viscosity and
          // normalisation taken twice are exact, so this is bitwise the earlier 2 mu_i kappa_i.)
          const double cv = viscousShare(sj.vol, mui[l], mui[l], ki[l], ki[l], g) * (1.0 + ratio);
          avx[l] += cv * (vxi[l] - vw.x());
          avy[l] += cv * (vyi[l] - vw.y());
          if constexpr (kTransport) {
            const double cb = (v2i[l] + sj.vol * sj.vol) * f;
            bgx[l] += cb * dx;
            bgy[l] += cb * dy;
          }
        }
        Vec2 acc = fscale * Vec2(apx[l], apy[l]) + (fscale / p_.rho[i]) * Vec2(avx[l], avy[l]);
        const Vec2 bg = fscale * Vec2(bgx[l], bgy[l]);
        if (p_.kind[i] == Kind::Plasma && (!band || p_.x[i].x() < spec_.band_width)) acc += body;
        p_.a[i] = acc;
        if constexpr (kTransport)
          transport_a_[i] = i < p_.n_membrane
                                ? Vec2::Zero()
                                : Vec2(-(pb_factor * p_.eos_b[i] / p_.mass[i]) * bg);
      }
    }
  };
  if (spec_.transport_velocity > 0) {
    transport_a_.resize(nf);
    blocks(std::true_type{});
  } else {
    blocks(std::false_type{});
  }
}

PairAccel Simulation::forceTerms(std::size_t i) const {
  const double s2 = d_.support * d_.support;
  PairAccel sum{Vec2::Zero(), Vec2::Zero()};
  for (std::uint32_t j = 0; j < p_.size(); ++j) {
    if (j == i) continue;
    const Vec2 d = box_.separation(p_.x[i], p_.x[j]);
    const double r2 = d.squaredNorm();
    if (!(r2 < s2)) continue;
    const PairAccel pa = pairAccel(i, j, d, r2);
    sum.pressure += pa.pressure;
    sum.viscous += pa.viscous;
  }
  return sum;
}

}  // namespace rbcflow
