#include "solver/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rbcflow {

double ringArea(const Vec2* x, std::size_t n) {
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = x[i];
    const Vec2& b = x[(i + 1) % n];
    s += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * s;
}

double ringPerimeter(const Vec2* x, std::size_t n) {
  double l = 0;
  for (std::size_t i = 0; i < n; ++i) l += (x[(i + 1) % n] - x[i]).norm();
  return l;
}

MembraneEnergy ringEnergy(const Vec2* x, std::size_t n, const MembraneParams& p) {
  MembraneEnergy e;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = x[i] - x[(i + n - 1) % n];  // spring into node i
    const Vec2 b = x[(i + 1) % n] - x[i];      // spring out of node i
    // paper Eq. 1: stretching of spring i -> i+1
    const double strain = (b.norm() - p.l0) / p.l0;
    e.stretch += 0.5 * p.k_l * strain * strain;
    // paper Eq. 2: bending at node i, tan^2(theta/2) = (1 - cos) / (1 + cos)
    const double c = a.dot(b) / (a.norm() * b.norm());
    e.bend += 0.5 * p.k_b * (1 - c) / (1 + c);
  }
  // paper Eq. 3: area penalty
  const double ds = (ringArea(x, n) - p.s_e) / p.s_e;
  e.area = 0.5 * p.k_s * ds * ds;
  return e;
}

MembraneForces ringForces(const Vec2* x, std::size_t n, const MembraneParams& p, Vec2* f) {
  MembraneForces out;
  MembraneEnergy& e = out.energy;
  const double s = ringArea(x, n);
  const double ds = (s - p.s_e) / p.s_e;
  e.area = 0.5 * p.k_s * ds * ds;
  const double dE_ds = p.k_s * ds / p.s_e;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t im = (i + n - 1) % n, ip = (i + 1) % n;
    const Vec2 a = x[i] - x[im], b = x[ip] - x[i];
    const double la = a.norm(), lb = b.norm();

    // paper Eq. 1: spring i -> i+1 pulls its ends together when stretched.
    const double strain = (lb - p.l0) / p.l0;
    e.stretch += 0.5 * p.k_l * strain * strain;
    const Vec2 fs = (p.k_l * strain / p.l0) * (b / lb);  // -dE/dr_i; the opposite acts on i+1
    f[i] += fs;
    f[ip] -= fs;

    // paper Eq. 2: bending at node i; dE/dc = -K_b / (1 + c)^2 with c = cos(theta_i).
    const double c = a.dot(b) / (la * lb);
    const double opc = 1 + c;
    e.bend += 0.5 * p.k_b * (1 - c) / opc;
    if (opc < out.min_one_plus_cos) {
      out.min_one_plus_cos = opc;
      out.sharpest_node = i;
    }
    const double dE_dc = -p.k_b / (opc * opc);
    const Vec2 dc_da = b / (la * lb) - c * a / (la * la);
    const Vec2 dc_db = a / (la * lb) - c * b / (lb * lb);
    // a = r_i - r_{i-1}, b = r_{i+1} - r_i
    f[im] += dE_dc * dc_da;
    f[i] -= dE_dc * (dc_da - dc_db);
    f[ip] -= dE_dc * dc_db;

    // paper Eq. 3: ds/dr_i = 1/2 (y_{i+1} - y_{i-1}, x_{i-1} - x_{i+1}).
    const Vec2 grad_s(0.5 * (x[ip].y() - x[im].y()), 0.5 * (x[im].x() - x[ip].x()));
    f[i] -= dE_ds * grad_s;
  }
  return out;
}

namespace {

// Energy and gradient of the ring as a flat vector, for the minimiser.
double energyAndGradient(const std::vector<double>& q, const MembraneParams& p,
                         std::vector<double>& g) {
  const std::size_t n = q.size() / 2;
  const Vec2* x = reinterpret_cast<const Vec2*>(q.data());
  std::vector<Vec2> f(n, Vec2::Zero());
  const MembraneForces mf = ringForces(x, n, p, f.data());
  for (std::size_t i = 0; i < n; ++i) {
    g[2 * i] = -f[i].x();
    g[2 * i + 1] = -f[i].y();
  }
  return mf.min_one_plus_cos > 0 ? mf.energy.total() : HUGE_VAL;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

}  // namespace

// Limited-memory BFGS with a backtracking (Armijo) line search on the total ring energy, from
// the circle slightly flattened along y (which breaks the circle's symmetry so that the cell
// buckles with its long axis along x). All three energies are scale-free, so the minimisation
// runs on the unit circle with energies in units of K_b (numbers near 1), and the result is
// scaled by r_c. Converged when the largest force is below 1e-5 K_b / r_c (bending forces are of
// order K_b / r_c; the shape then no longer changes in the fifth digit), or when the energy has
// stopped changing beyond round-off for 100 iterations.
RestShape restShape(double r_c, double area_ratio, const MembraneParams& stiffness,
                    std::size_t n) {
  MembraneParams p;
  p.k_l = stiffness.k_l / stiffness.k_b;
  p.k_b = 1;
  p.k_s = stiffness.k_s / stiffness.k_b;
  p.l0 = 2 * std::numbers::pi / n;
  p.s_e = area_ratio * std::numbers::pi;
  std::vector<double> q(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    q[2 * i] = std::cos(phi);
    q[2 * i + 1] = 0.99 * std::sin(phi);
  }

  constexpr int kMemory = 12, kMaxIterations = 100000;
  const double force_tol = 1e-5;
  int stalled = 0;
  std::vector<std::vector<double>> S, Y;
  std::vector<double> rho_hist;
  std::vector<double> g(2 * n), g_new(2 * n), d(2 * n), q_new(2 * n);
  double E = energyAndGradient(q, p, g);
  RestShape out;
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    double gmax = 0;
    for (double v : g) gmax = std::max(gmax, std::abs(v));
    if (gmax < force_tol) {
      out.converged = true;
      break;
    }
    // Two-loop recursion: d = -H g.
    d = g;
    std::vector<double> alpha(S.size());
    for (std::size_t k = S.size(); k-- > 0;) {
      alpha[k] = rho_hist[k] * dot(S[k], d);
      for (std::size_t m = 0; m < d.size(); ++m) d[m] -= alpha[k] * Y[k][m];
    }
    const double gamma = S.empty() ? 1e-3 * p.l0 / gmax : dot(S.back(), Y.back()) / dot(Y.back(), Y.back());
    for (double& v : d) v *= gamma;
    for (std::size_t k = 0; k < S.size(); ++k) {
      const double beta = rho_hist[k] * dot(Y[k], d);
      for (std::size_t m = 0; m < d.size(); ++m) d[m] += (alpha[k] - beta) * S[k][m];
    }
    for (double& v : d) v = -v;
    double slope = dot(g, d);
    if (slope >= 0) {  // not a descent direction: restart from steepest descent
      S.clear(), Y.clear(), rho_hist.clear();
      for (std::size_t m = 0; m < d.size(); ++m) d[m] = -1e-3 * p.l0 / gmax * g[m];
      slope = dot(g, d);
    }
    // Backtracking line search (Armijo condition).
    double step = 1, E_new = 0;
    bool decreased = false;
    for (int ls = 0; ls < 60 && !decreased; ++ls) {
      for (std::size_t m = 0; m < q.size(); ++m) q_new[m] = q[m] + step * d[m];
      E_new = energyAndGradient(q_new, p, g_new);
      decreased = E_new <= E + 1e-4 * step * slope;
      if (!decreased) step *= 0.5;
    }
    if (!decreased) {  // at the minimum to round-off
      out.converged = true;
      break;
    }
    // Update the curvature history.
    std::vector<double> s_k(q.size()), y_k(q.size());
    for (std::size_t m = 0; m < q.size(); ++m) s_k[m] = q_new[m] - q[m], y_k[m] = g_new[m] - g[m];
    const double sy = dot(s_k, y_k);
    if (sy > 0) {
      S.push_back(std::move(s_k));
      Y.push_back(std::move(y_k));
      rho_hist.push_back(1 / sy);
      if (S.size() > kMemory) S.erase(S.begin()), Y.erase(Y.begin()), rho_hist.erase(rho_hist.begin());
    }
    stalled = std::abs(E_new - E) <= 1e-15 * std::abs(E) ? stalled + 1 : 0;
    q.swap(q_new);
    g.swap(g_new);
    E = E_new;
    if (stalled >= 100) {
      out.converged = true;
      break;
    }
  }

  // Scale to r_c, centre the shape and measure it.
  for (double& v : q) v *= r_c;
  out.nodes.resize(n);
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < n; ++i) c += Vec2(q[2 * i], q[2 * i + 1]);
  c /= double(n);
  Vec2 lo(HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL);
  for (std::size_t i = 0; i < n; ++i) {
    out.nodes[i] = Vec2(q[2 * i], q[2 * i + 1]) - c;
    lo = lo.cwiseMin(out.nodes[i]);
    hi = hi.cwiseMax(out.nodes[i]);
  }
  out.length = hi.x() - lo.x();
  out.thickness = hi.y() - lo.y();
  out.area = ringArea(out.nodes.data(), n);
  out.perimeter = ringPerimeter(out.nodes.data(), n);
  out.energy = E * stiffness.k_b;  // back from units of K_b
  out.iterations = it;
  return out;
}

}  // namespace rbcflow
