#include "solver/model/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <tuple>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/Sparse>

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

std::vector<Vec2> placeRing(const std::vector<Vec2>& nodes, const Vec2& center, double degrees) {
  const Eigen::Rotation2D<double> rot(degrees * std::numbers::pi / 180.0);
  std::vector<Vec2> out;
  out.reserve(nodes.size());
  for (const Vec2& node : nodes) out.push_back(center + rot * node);
  return out;
}

bool insidePolygon(const std::vector<Vec2>& poly, const Vec2& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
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

namespace {

// paper Eq. 1: the force -dE/dr_i on the start r_i of spring b = r_{i+1} - r_i of length lb;
// the opposite acts on its end. Adds the spring's energy to `e`.
inline Vec2 springForce(const Vec2& b, double lb, const MembraneParams& p, double& e) {
  const double strain = (lb - p.l0) / p.l0;
  e += 0.5 * p.k_l * strain * strain;
  return (p.k_l * strain / p.l0) * (b / lb);
}

// paper Eq. 2: bending at node i between a = r_i - r_{i-1} and b = r_{i+1} - r_i, with
// dE/dc = -K_b / (1 + c)^2 for c = cos(theta_i): the forces on r_{i-1}, r_i and r_{i+1}, added
// to fm, fi and fp. Adds the node's energy to `e` and returns 1 + c.
inline double bendForces(const Vec2& a, const Vec2& b, double la, double lb, const MembraneParams& p,
                         double& e, Vec2& fm, Vec2& fi, Vec2& fp) {
  const double c = a.dot(b) / (la * lb);
  const double opc = 1 + c;
  e += 0.5 * p.k_b * (1 - c) / opc;
  const double dE_dc = -p.k_b / (opc * opc);
  const Vec2 dc_da = b / (la * lb) - c * a / (la * la);
  const Vec2 dc_db = a / (la * lb) - c * b / (lb * lb);
  fm += dE_dc * dc_da;
  fi -= dE_dc * (dc_da - dc_db);
  fp -= dE_dc * dc_db;
  return opc;
}

}  // namespace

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
    const Vec2 fs = springForce(b, lb, p, e.stretch);
    f[i] += fs;
    f[ip] -= fs;

    // paper Eq. 2: bending at node i.
    const double opc = bendForces(a, b, la, lb, p, e.bend, f[im], f[i], f[ip]);
    if (opc < out.min_one_plus_cos) {
      out.min_one_plus_cos = opc;
      out.sharpest_node = i;
    }

    // paper Eq. 3: ds/dr_i = 1/2 (y_{i+1} - y_{i-1}, x_{i-1} - x_{i+1}).
    const Vec2 grad_s(0.5 * (x[ip].y() - x[im].y()), 0.5 * (x[im].x() - x[ip].x()));
    f[i] -= dE_ds * grad_s;
  }
  return out;
}

namespace {

using Dofs = Eigen::VectorXd;  // node coordinates x0, y0, x1, y1, ...

// Energy and gradient of the ring at q, or infinity where a bending angle reaches pi.
double energyAndGradient(const Dofs& q, const MembraneParams& p, Dofs& g) {
  const std::size_t n = std::size_t(q.size()) / 2;
  const Vec2* x = reinterpret_cast<const Vec2*>(q.data());
  std::vector<Vec2> f(n, Vec2::Zero());
  const MembraneForces mf = ringForces(x, n, p, f.data());
  g = -Eigen::Map<const Dofs>(f.data()->data(), q.size());
  return mf.min_one_plus_cos > 0 ? mf.energy.total() : HUGE_VAL;
}

// Gradient of the area S = 1/2 sum (x_i y_{i+1} - x_{i+1} y_i) (paper Eq. 3's s).
Dofs areaGradient(const Dofs& q) {
  const Eigen::Index n = q.size() / 2;
  Dofs d(q.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index im = (i + n - 1) % n, ip = (i + 1) % n;
    d[2 * i] = 0.5 * (q[2 * ip + 1] - q[2 * im + 1]);
    d[2 * i + 1] = 0.5 * (q[2 * im] - q[2 * ip]);
  }
  return d;
}

// The ring energy's Hessian without the rank-one part u u^T of the area penalty,
// u = sqrt(K_s) / s_e grad S (dampedStep adds it). A spring's Hessian in b = r_{i+1} - r_i is
// K_l / l0^2 (b^ b^T + (1 - l0/|b|) (1 - b^ b^T)); a bending node's, over its three nodes, comes
// from central differences of bendForces; the area penalty adds (K_s ds / s_e) times the
// (constant) Hessian of S. With `convex`, a positive semi-definite model instead (projected
// Newton): each spring's and each bending node's Hessian with its negative eigenvalues set to
// zero, and the area penalty by its Gauss-Newton part u u^T alone. As triplets, with the same
// pattern either way (BorderedSolver analyses it once).
std::vector<Eigen::Triplet<double>> hessian(const Dofs& q, const MembraneParams& p, bool convex) {
  const Eigen::Index n = q.size() / 2;
  const Vec2* x = reinterpret_cast<const Vec2*>(q.data());
  const double eps = 1e-6 * p.l0;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(std::size_t(n) * (16 + 36));
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index im = (i + n - 1) % n, ip = (i + 1) % n;
    // Spring i -> i+1.
    const Vec2 b = x[ip] - x[i];
    const double lb = b.norm();
    const Vec2 bh = b / lb;
    const Eigen::Matrix2d bb = bh * bh.transpose();
    const Eigen::Matrix2d hs =
        p.k_l / (p.l0 * p.l0) *
        (bb + (convex ? std::max(0.0, 1 - p.l0 / lb) : 1 - p.l0 / lb) * (Eigen::Matrix2d::Identity() - bb));
    const Eigen::Index sn[2] = {i, ip};
    for (int u = 0; u < 2; ++u)
      for (int v = 0; v < 2; ++v)
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 2; ++c)
            t.emplace_back(2 * sn[u] + r, 2 * sn[v] + c, (u == v ? 1 : -1) * hs(r, c));
    // Bending at node i over (r_{i-1}, r_i, r_{i+1}).
    Eigen::Matrix<double, 6, 6> hb;
    Eigen::Matrix<double, 6, 1> y;
    y << x[im], x[i], x[ip];
    auto gradient = [&](const Eigen::Matrix<double, 6, 1>& z) {
      const Vec2 am = z.segment<2>(2) - z.segment<2>(0), bp = z.segment<2>(4) - z.segment<2>(2);
      Vec2 f0 = Vec2::Zero(), f1 = Vec2::Zero(), f2 = Vec2::Zero();
      double e = 0;
      bendForces(am, bp, am.norm(), bp.norm(), p, e, f0, f1, f2);
      Eigen::Matrix<double, 6, 1> gz;
      gz << -f0, -f1, -f2;
      return gz;
    };
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> yp = y, ym = y;
      yp[k] += eps;
      ym[k] -= eps;
      hb.col(k) = (gradient(yp) - gradient(ym)) / (2 * eps);
    }
    Eigen::Matrix<double, 6, 6> hp = 0.5 * (hb + hb.transpose());
    if (convex) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(hp);
      hp = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
    }
    const Eigen::Index bn[3] = {im, i, ip};
    for (int u = 0; u < 3; ++u)
      for (int v = 0; v < 3; ++v)
        for (int r = 0; r < 2; ++r)
          for (int c = 0; c < 2; ++c) t.emplace_back(2 * bn[u] + r, 2 * bn[v] + c, hp(2 * u + r, 2 * v + c));
  }
  {
    const double area_scale =
        convex ? 0.0 : p.k_s * (ringArea(x, std::size_t(n)) - p.s_e) / (p.s_e * p.s_e);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index ip = (i + 1) % n;
      t.emplace_back(2 * i, 2 * ip + 1, 0.5 * area_scale);
      t.emplace_back(2 * ip + 1, 2 * i, 0.5 * area_scale);
      t.emplace_back(2 * i + 1, 2 * ip, -0.5 * area_scale);
      t.emplace_back(2 * ip, 2 * i + 1, -0.5 * area_scale);
    }
  }
  return t;
}

// Damped Newton steps d solving (H + lambda I + u u^T) d = -g for one Hessian H and any
// damping lambda; a step is empty when that matrix is not positive definite (or singular). The
// rank-one term goes in as a border,
//   [H + lambda I, u; u^T, -1] [d; z] = [-g; 0],
// which stays sparse; by Sylvester's law of inertia the bordered matrix has exactly one negative
// pivot when H + lambda I + u u^T is positive definite. Every Hessian of one ring comes as the
// same triplets in the same order, so the pattern, each triplet's place in it and the
// fill-reducing ordering are computed once.
class BorderedSolver {
 public:
  void setHessian(std::vector<Eigen::Triplet<double>> t, const Dofs& u) {
    const Eigen::Index m = u.size();
    for (Eigen::Index i = 0; i < m; ++i) {
      t.emplace_back(i, i, 0.0);  // the damping's place on the diagonal
      t.emplace_back(i, m, u[i]);
      t.emplace_back(m, i, u[i]);
    }
    t.emplace_back(m, m, -1.0);
    if (!analysed_) {
      // The pattern, each triplet's place in it, and its ordering, once.
      k_.resize(m + 1, m + 1);
      k_.setFromTriplets(t.begin(), t.end());
      for (const Eigen::Triplet<double>& e : t)
        slot_.push_back(&k_.coeffRef(e.row(), e.col()) - k_.valuePtr());
      for (Eigen::Index i = 0; i < m; ++i) diagonal_.push_back(&k_.coeffRef(i, i) - k_.valuePtr());
      ldlt_.analyzePattern(k_);
      analysed_ = true;
    }
    double* v = k_.valuePtr();
    std::fill(v, v + k_.nonZeros(), 0.0);
    for (std::size_t e = 0; e < t.size(); ++e) v[slot_[e]] += t[e].value();
    undamped_.resize(diagonal_.size());
    for (std::size_t i = 0; i < diagonal_.size(); ++i) undamped_[i] = v[diagonal_[i]];
  }

  Dofs step(const Dofs& g, double lambda) {
    double* v = k_.valuePtr();
    for (std::size_t i = 0; i < diagonal_.size(); ++i) v[diagonal_[i]] = undamped_[i] + lambda;
    ldlt_.factorize(k_);
    if (ldlt_.info() != Eigen::Success) return {};
    const Dofs pivots = ldlt_.vectorD();
    if ((pivots.array() < 0).count() != 1 || (pivots.array() == 0).any()) return {};
    Dofs rhs = Dofs::Zero(g.size() + 1);
    rhs.head(g.size()) = -g;
    const Dofs d = ldlt_.solve(rhs).head(g.size());
    if (!d.allFinite()) return {};
    return d;
  }

  // The largest diagonal entry of H (the scale of the damping).
  double largestDiagonal() const {
    double s = 0;
    for (double v : undamped_) s = std::max(s, std::abs(v));
    return s;
  }

 private:
  Eigen::SparseMatrix<double> k_;
  std::vector<std::ptrdiff_t> slot_;      // each triplet's value in k_ (same order every time)
  std::vector<std::ptrdiff_t> diagonal_;  // the diagonal of H in k_
  std::vector<double> undamped_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  bool analysed_ = false;
};


// Newton's method on the total ring energy (paper Eqs. 1-3), from the circle slightly flattened
// along y (which breaks the circle's symmetry so that the cell buckles with its long axis along
// x). All three energies are scale-free, so the minimisation runs on the unit circle with
// energies in units of K_b (numbers near 1); restShape scales the result by r_c. Each iteration
// takes the exact Newton step where the Hessian is positive definite and the full step lowers
// the energy, else the step of the projected (convex) model with a line search (see hessian()).
// Converged when the largest force is below 1e-5 K_b / r_c (bending forces are of order
// K_b / r_c; the shape then no longer changes in the fifth digit), or below the round-off floor
// of the forces (1e-10 of the largest single term's force) once no step lowers the energy.
// K_l / K_b and K_s / K_b come in `p.k_l` and `p.k_s`.
RestShape unitRestShape(double area_ratio, MembraneParams p, std::size_t n) {
  p.k_b = 1;
  p.l0 = 2 * std::numbers::pi / n;
  p.s_e = area_ratio * std::numbers::pi;
  Dofs q(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    q[2 * i] = std::cos(phi);
    q[2 * i + 1] = 0.99 * std::sin(phi);
  }

  constexpr int kMaxIterations = 500;
  const double force_tol = 1e-5;
  Dofs g, g_new;
  double E = energyAndGradient(q, p, g);
  RestShape out;
  BorderedSolver solver;
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    const double gmax = g.lpNorm<Eigen::Infinity>();
    if (gmax < force_tol) {
      out.converged = true;
      break;
    }
    const Dofs u = (std::sqrt(p.k_s) / p.s_e) * areaGradient(q);
    solver.setHessian(hessian(q, p, false), u);
    const double scale = std::max(u.squaredNorm() / double(u.size()), solver.largestDiagonal());
    // Accept q + step d at the first step length of `steps` that satisfies Armijo's condition.
    auto lineSearch = [&](const Dofs& d, int steps) {
      if (d.size() == 0) return false;
      const double slope = g.dot(d);
      if (!(slope < 0)) return false;
      double step = 1;
      for (int k = 0; k < steps; ++k, step *= 0.5) {
        const Dofs q_new = q + step * d;
        const double E_new = energyAndGradient(q_new, p, g_new);
        if (E_new <= E + 1e-4 * step * slope) {
          q = q_new;
          g.swap(g_new);
          E = E_new;
          return true;
        }
      }
      return false;
    };
    // Newton's step on the exact Hessian (damped only enough to pin the rigid motions) where it
    // is positive definite and the full step lowers the energy: quadratic convergence near the
    // minimum. Else the convex model's step with a backtracking line search, damped further until
    // some step length lowers the energy.
    bool taken = lineSearch(solver.step(g, 1e-10 * scale), 1);
    if (!taken) {
      solver.setHessian(hessian(q, p, true), u);
      for (double lambda = 1e-12 * scale; !taken && lambda < 1e8 * scale; lambda *= 10)
        taken = lineSearch(solver.step(g, lambda), 34);
    }
    if (!taken) {
      // No step lowers the energy: the minimum to round-off, if the forces are at their floor.
      const Vec2* x = reinterpret_cast<const Vec2*>(q.data());
      double term_scale = 0;
      for (const MembraneParams& only :
           {MembraneParams{p.k_l, 0, 0, p.l0, p.s_e}, MembraneParams{0, p.k_b, 0, p.l0, p.s_e},
            MembraneParams{0, 0, p.k_s, p.l0, p.s_e}}) {
        std::vector<Vec2> f(n, Vec2::Zero());
        ringForces(x, n, only, f.data());
        for (const Vec2& v : f) term_scale = std::max(term_scale, v.cwiseAbs().maxCoeff());
      }
      out.converged = gmax < 1e-10 * term_scale;
      break;
    }
  }

  // Centre the shape and measure it.
  out.max_force = g.lpNorm<Eigen::Infinity>();
  out.nodes.resize(n);
  Vec2 c = Vec2::Zero();
  for (std::size_t i = 0; i < n; ++i) c += Vec2(q[2 * i], q[2 * i + 1]);
  c /= double(n);
  // Long axis along x: rotate by minus the angle of the nodes' principal axis (the minimiser
  // keeps the orientation of the start only up to the rigid rotation, which costs no energy).
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 r = Vec2(q[2 * i], q[2 * i + 1]) - c;
    sxx += r.x() * r.x(), syy += r.y() * r.y(), sxy += r.x() * r.y();
  }
  const double axis = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const Eigen::Rotation2Dd align(-axis);
  Vec2 lo(HUGE_VAL, HUGE_VAL), hi(-HUGE_VAL, -HUGE_VAL);
  for (std::size_t i = 0; i < n; ++i) {
    out.nodes[i] = align * (Vec2(q[2 * i], q[2 * i + 1]) - c);
    lo = lo.cwiseMin(out.nodes[i]);
    hi = hi.cwiseMax(out.nodes[i]);
  }
  out.length = hi.x() - lo.x();
  out.thickness = hi.y() - lo.y();
  out.area = ringArea(out.nodes.data(), n);
  out.perimeter = ringPerimeter(out.nodes.data(), n);
  out.energy = E;
  out.iterations = it;
  return out;
}

}  // namespace

RestShapeKey restShapeKey(double area_ratio, const MembraneParams& stiffness, std::size_t n) {
  return {area_ratio, n, stiffness.k_l / stiffness.k_b, stiffness.k_s / stiffness.k_b};
}

// Shapes are kept per distinct (area ratio, nodes, K_l / K_b, K_s / K_b) for the process (at
// most kKept of them, then the store starts afresh), so that the checker, the builder and a
// rebuild in the window compute each once.
RestShape restShape(double r_c, double area_ratio, const MembraneParams& stiffness,
                    std::size_t n) {
  constexpr std::size_t kKept = 256;
  static std::mutex mutex;
  static std::map<RestShapeKey, RestShape> kept;
  const RestShapeKey key = restShapeKey(area_ratio, stiffness, n);
  MembraneParams ratios;
  ratios.k_l = std::get<2>(key);
  ratios.k_s = std::get<3>(key);
  RestShape unit;
  {
    std::lock_guard lock(mutex);
    auto it = kept.find(key);
    if (it != kept.end()) unit = it->second;
  }
  if (unit.nodes.empty()) {
    unit = unitRestShape(area_ratio, ratios, n);
    std::lock_guard lock(mutex);
    if (kept.size() >= kKept) kept.clear();
    kept.emplace(key, unit);
  }
  // Back from the unit circle and units of K_b.
  RestShape out = unit;
  for (Vec2& x : out.nodes) x *= r_c;
  out.length *= r_c;
  out.thickness *= r_c;
  out.area *= r_c * r_c;
  out.perimeter *= r_c;
  out.energy *= stiffness.k_b;
  out.max_force *= stiffness.k_b / r_c;
  return out;
}

}  // namespace rbcflow
