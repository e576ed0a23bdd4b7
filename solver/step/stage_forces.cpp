// Stage: the momentum equation's pair terms and the drive (paper Eq. 5); and the same terms
// for one particle by brute force, for failure reports.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "solver/step/cluster_pass.hpp"
#include "solver/step/simulation_stages.hpp"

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
  constexpr std::size_t M = ClusterPairs::kM, L = ClusterPairs::kLanes;
  const std::size_t nf = p_.n_fluid, n = p_.size();
  const double ih2 = kernel_.inv_h * kernel_.inv_h, fscale = kernel_.sigma * ih2;
  const double s2 = d_.support * d_.support, e2 = eta2_ * ih2;
  // Drive (model.md §4): the uniform body force on all plasma, or the inlet pressure as a body
  // force on the plasma in the band x < band_width.
  const Vec2 body = driveForce(spec_);
  const bool band = spec_.drive_mode == DriveMode::InletBand;

  // What the wall pairs read of a particle: position, velocity, mass, p/rho^2, volume m/rho,
  // viscosity, kappa; one record per wall particle (a neighbour's fields then share one
  // address), and the fluid particle's own when it has wall neighbours.
  auto source = [&](std::size_t i) {
    return PairSource{p_.x[i].x(), p_.x[i].y(), v_eval_[i].x(), v_eval_[i].y(), p_.mass[i],
                      p_.p[i] / (p_.rho[i] * p_.rho[i]), p_.mass[i] / p_.rho[i], p_.mu[i],
                      p_.kappa[i]};
  };
  src_.resize(n - nf);
#pragma omp parallel for schedule(static)
  for (std::size_t i = nf; i < n; ++i) src_[i - nf] = source(i);

  // The slots' fields for the cluster pairs (positions are the density stage's), scaled so
  // that the pair's share is a force, the same number with opposite signs for i and j (Newton's
  // third law, exactly: momentum is conserved to round-off in double), and of order one in
  // single precision at any spacing. With m_ref = rho_ref dx^2, V_ref = dx^2, p_ref = rho_ref c0^2
  // and S = m_ref^2 h p_ref / rho_ref^2 the shares are
  //   m_i m_j (P_i + P_j) F r_ij = S mt_i mt_j (pt_i + pt_j) F r_ij / h,
  //   V_i V_j (mu_i + mu_j)/2 (kappa_i + kappa_j) G v_ij = S vt_i vt_j (mut_i + mut_j)/2 (...) G v_ij,
  // mt = m/m_ref, vt = V/V_ref, pt = (p/p_ref)(rho_ref/rho)^2, mut = mu/(h p_ref), and m_i a_i
  // = (sigma/h^2) S times the sum of a particle's shares (fscale force_scale). Velocities are
  // relative to the cluster's first particle, so that v_i - v_j keeps the digits of a difference
  // between neighbours.
  const std::size_t nc = cl_.clusters();
  const std::uint32_t* P = cl_.particle().data();
  v_ref_.resize(nc);
  const double rho_ref = spec_.plasma.density, m_ref = rho_ref * spec_.dx * spec_.dx;
  const double v_ref = spec_.dx * spec_.dx, p_ref = rho_ref * d_.c0 * d_.c0;
  const double force_scale = m_ref * m_ref * d_.h * p_ref / (rho_ref * rho_ref);
  const double inv_m_ref = 1 / m_ref, inv_v_ref = 1 / v_ref, inv_p_ref = 1 / p_ref;
  const double inv_mu_ref = 1 / (d_.h * p_ref);
  for (std::size_t c = 0; c < nc; ++c) v_ref_[c] = v_eval_[P[M * c]];
  // Every slot's fields as one vector loop (gathers by particle; padding reads particle 0 and
  // is set to zero).
  const std::size_t ns = cl_.slots();
  const double *V = v_eval_.data()->data(), *VR = v_ref_.data()->data();
  const double *RHO = p_.rho.data(), *PR = p_.p.data(), *MASS = p_.mass.data();
  const double *MU = p_.mu.data(), *KAPPA = p_.kappa.data();
  float *__restrict SVX = slot_.vx.data(), *__restrict SVY = slot_.vy.data();
  float *__restrict SM = slot_.m.data(), *__restrict SPH = slot_.ph.data();
  float *__restrict SVOL = slot_.vol.data(), *__restrict SMU = slot_.mu.data();
  float *__restrict SK = slot_.kappa.data();
#pragma omp parallel for simd schedule(static)
  for (std::size_t s = 0; s < ns; ++s) {
    const bool real = P[s] != ClusterPairs::kEmpty;
    const std::size_t i = real ? P[s] : 0, c = s / M;
    const double irho = 1.0 / RHO[i], rr = rho_ref * irho;
    const float vx = narrow(V[2 * i] - VR[2 * c]), vy = narrow(V[2 * i + 1] - VR[2 * c + 1]);
    const float m = narrow(MASS[i] * inv_m_ref), ph = narrow(PR[i] * inv_p_ref * rr * rr);
    const float vol = narrow(MASS[i] * irho * inv_v_ref), mu = narrow(MU[i] * inv_mu_ref);
    const float kappa = narrow(KAPPA[i]);
    SVX[s] = real ? vx : 0.0f;
    SVY[s] = real ? vy : 0.0f;
    SM[s] = real ? m : 0.0f;
    SPH[s] = real ? ph : 0.0f;
    SVOL[s] = real ? vol : 0.0f;
    SMU[s] = real ? mu : 0.0f;
    SK[s] = real ? kappa : 0.0f;
  }

  const std::uint32_t* nbr = nl_.nbr().data();
  const PairSource* S = src_.data();
  const float *PF = pair_f_.data(), *PG = pair_g_.data();
  const float *OX = cl_.pairOffsetX().data(), *OY = cl_.pairOffsetY().data();
  const MinImage mi(box_);
  // Transport velocity (Adami et al. 2013, docs/model.md): the background-pressure acceleration
  //   a_b,i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij,  p_b = transport_velocity rho0 c0^2,
  // with the pressure term's gradient; it moves plasma and cytoplasm in the drift, not their
  // momentum. Its sums are compiled in only for a scene that uses it (kTransport).
  const double pb_factor = 7.0 * spec_.transport_velocity;  // rho0 c0^2 = 7 B (Tait, gamma 7)
  // The i-cluster's fields per lane (lane l = M b + a takes i slot b).
  struct ISide {
    std::size_t ci;
    alignas(64) float x[L], y[L], vx[L], vy[L], m[L], ph[L], vol[L], mu[L], kappa[L];
  };
  auto prepare = [&](std::size_t ci) {
    ISide I;
    I.ci = ci;
    const std::size_t o = M * ci;
    rowLanes(slot_.x.data() + o, I.x);
    rowLanes(slot_.y.data() + o, I.y);
    rowLanes(slot_.vx.data() + o, I.vx);
    rowLanes(slot_.vy.data() + o, I.vy);
    rowLanes(slot_.m.data() + o, I.m);
    rowLanes(slot_.ph.data() + o, I.ph);
    rowLanes(slot_.vol.data() + o, I.vol);
    rowLanes(slot_.mu.data() + o, I.mu);
    rowLanes(slot_.kappa.data() + o, I.kappa);
    return I;
  };
  // Fluid pairs over cluster pairs, each once, with the density stage's kernel factors (zero on
  // padding and the own pair's lower triangle): i takes the pair's force, j its opposite. The
  // background-pressure sum of the transport velocity is odd in r_ij too (in units of V_ref^2).
  auto pass = [&](auto transport_tag) {
    constexpr bool kTransport = decltype(transport_tag)::value;
    clusterPass<kTransport ? 4 : 2>(
        cl_, acc_, prepare,
        [&](const ISide& I, std::size_t k, std::uint32_t cj, double (*ai)[L], float (*aj)[L]) {
          const float ox = OX[k], oy = OY[k];
          const Vec2 dref = v_ref_[cj] - v_ref_[I.ci];
          const float dvx0 = narrow(dref.x()), dvy0 = narrow(dref.y());
          alignas(64) float xj[L], yj[L], vxj[L], vyj[L], mj[L], phj[L], volj[L], muj[L], kj[L];
          const std::size_t js = M * cj;
          tileLanes(slot_.x.data() + js, xj);
          tileLanes(slot_.y.data() + js, yj);
          tileLanes(slot_.vx.data() + js, vxj);
          tileLanes(slot_.vy.data() + js, vyj);
          tileLanes(slot_.m.data() + js, mj);
          tileLanes(slot_.ph.data() + js, phj);
          tileLanes(slot_.vol.data() + js, volj);
          tileLanes(slot_.mu.data() + js, muj);
          tileLanes(slot_.kappa.data() + js, kj);
          const float *pf = PF + L * k, *pg = PG + L * k;
#pragma omp simd
          for (std::size_t l = 0; l < L; ++l) {
            const float dx = I.x[l] - (xj[l] + ox), dy = I.y[l] - (yj[l] + oy);
            const float dvx = (I.vx[l] - vxj[l]) - dvx0, dvy = (I.vy[l] - vyj[l]) - dvy0;
            // The pair law's shares: the symmetric pressure term and the Morris viscous term
            // with the symmetric normalisation (kappa_i + kappa_j) / 2.
            const float cp = pressureShare(I.m[l] * mj[l], I.ph[l], phj[l], pf[l]);
            const float cv = viscousShare(I.vol[l] * volj[l], I.mu[l], muj[l], I.kappa[l], kj[l], pg[l]);
            const float fx = cv * dvx - cp * dx, fy = cv * dvy - cp * dy;
            ai[0][l] += fx;
            ai[1][l] += fy;
            aj[0][l] = -fx;
            aj[1][l] = -fy;
            if constexpr (kTransport) {
              const float cb = (I.vol[l] * I.vol[l] + volj[l] * volj[l]) * pf[l];
              ai[2][l] += cb * dx;
              ai[3][l] += cb * dy;
              aj[2][l] = -cb * dx;
              aj[3][l] = -cb * dy;
            }
          }
        });
  };
  const bool transport = spec_.transport_velocity > 0;
  if (transport) pass(std::true_type{});
  else pass(std::false_type{});
  if (transport) transport_a_.resize(nf);

  // Per particle: the slot's totals, then the wall neighbours into the same sums: pairAccel's
  // mirrored velocity, with i's own viscosity and normalisation for the wall. The mirror
  // distance d_i is per side.
  // In slot order, like the chunks that wrote the sums (the same thread, mostly, and in order).
  const std::uint32_t* SP = cl_.particle().data();
#pragma omp parallel for schedule(static)
  for (std::size_t s = 0; s < cl_.slots(); ++s) {
    if (SP[s] == ClusterPairs::kEmpty) continue;
    const std::size_t i = SP[s];
    double apx = 0, apy = 0, avx = 0, avy = 0, bgx = 0, bgy = 0;
    const PairSource si = nl_.wallBegin(i) < nl_.end(i) ? source(i) : PairSource{};
    int side_i = -1;
    double inv_di = 0;
    // The kernel terms a block of wall neighbours at a time as one vector loop (as in the
    // density stage), then the pair law in list order.
    for (std::size_t k0 = nl_.wallBegin(i); k0 < nl_.end(i); k0 += kWallBlock) {
      const std::size_t nb = std::min(kWallBlock, nl_.end(i) - k0);
      alignas(64) double bdx[kWallBlock], bdy[kWallBlock], br2[kWallBlock];
      alignas(64) double bf[kWallBlock], bg[kWallBlock];
#pragma omp simd
      for (std::size_t b = 0; b < nb; ++b) {
        const PairSource& sj = S[nbr[k0 + b] - nf];
        const double dx = mi.x(si.x - sj.x), dy = mi.y(si.y - sj.y);
        bdx[b] = dx;
        bdy[b] = dy;
        br2[b] = dx * dx + dy * dy;
        double w;
        cubicSplineTerms(br2[b] * ih2, e2, w, bf[b], bg[b]);
      }
      for (std::size_t b = 0; b < nb; ++b) {
        const double dx = bdx[b], dy = bdy[b], f = bf[b], g = bg[b];
        if (br2[b] >= s2) continue;
        const std::uint32_t j = nbr[k0 + b];
        const PairSource& sj = S[j - nf];
        const std::size_t wi = j - nf;
        const int side = p_.wall_side[wi];
        if (side != side_i) {
          side_i = side;
          inv_di = 1.0 / wallDistance(i, side);
        }
        const double ratio = std::min(p_.wall_depth[wi] * inv_di, 3.0);
        const Vec2& vw = wall_velocity_[side];
        const double cp = pressureShare(sj.mass, si.pr, sj.pr, f);
        apx -= cp * dx;
        apy -= cp * dy;
        // v_i - v_j = (1 + ratio) (v_i - v_w).
        const double cv = viscousShare(sj.vol, si.mu, si.mu, si.kappa, si.kappa, g) * (1.0 + ratio);
        avx += cv * (si.vx - vw.x());
        avy += cv * (si.vy - vw.y());
        if (transport) {
          const double cb = (si.vol * si.vol + sj.vol * sj.vol) * f;
          bgx += cb * dx;
          bgy += cb * dy;
        }
      }
    }
    const Vec2 pairs(slotTotal(cl_, acc_[0], s), slotTotal(cl_, acc_[1], s));
    Vec2 acc = (fscale * force_scale / p_.mass[i]) * pairs + fscale * Vec2(apx, apy) +
               (fscale / p_.rho[i]) * Vec2(avx, avy);
    if (p_.kind[i] == Kind::Plasma && (!band || p_.x[i].x() < spec_.band_width)) acc += body;
    p_.a[i] = acc;
    if (transport) {
      const Vec2 bg = fscale * (d_.h * v_ref * v_ref *
                                    Vec2(slotTotal(cl_, acc_[2], s), slotTotal(cl_, acc_[3], s)) +
                                Vec2(bgx, bgy));
      transport_a_[i] =
          i < p_.n_membrane ? Vec2::Zero() : Vec2(-(pb_factor * p_.eos_b[i] / p_.mass[i]) * bg);
    }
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
