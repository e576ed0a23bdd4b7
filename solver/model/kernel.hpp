// The 2D cubic spline smoothing kernel (paper Eq. 6) with support 2h.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rbcflow {

struct CubicSpline2D {
  double h;        // smoothing length [m]
  double sigma;    // normalisation 15 / (7 pi h^2) [1/m^2]
  double inv_h;    // 1/h [1/m]
  double support;  // 2h [m]

  explicit CubicSpline2D(double h_)
      : h(h_), sigma(15.0 / (7.0 * std::numbers::pi * h_ * h_)), inv_h(1.0 / h_), support(2.0 * h_) {}

  // paper Eq. 6: W(R, h) = 15/(7 pi h^2) {2/3 - R^2 + R^3/2 ; (2-R)^3/6 ; 0}, R = r/h.
  double w(double r) const {
    const double q = r * inv_h;
    if (q < 1.0) return sigma * (2.0 / 3.0 - q * q + 0.5 * q * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return sigma * t * t * t / 6.0;
    }
    return 0.0;
  }

  // dW/dr [1/m^3].
  double dwdr(double r) const {
    const double q = r * inv_h;
    if (q < 1.0) return sigma * inv_h * (-2.0 * q + 1.5 * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -0.5 * sigma * inv_h * t * t;
    }
    return 0.0;
  }

  // (1/r) dW/dr [1/m^4], so that grad_i W_ij = r_ij * f(r); finite at r = 0.
  double gradFactor(double r) const {
    const double q = r * inv_h;
    const double c = sigma * inv_h * inv_h;
    if (q < 1.0) return c * (-2.0 + 1.5 * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -0.5 * c * t * t / q;
    }
    return 0.0;
  }

  // The pressure term's (1/r) dW/dr with the Thomas & Couchman (1992) gradient: below R = 2/3,
  // where |dW/dr| of the cubic spline peaks and falls to zero at R = 0, it keeps its peak value
  // (2/3) sigma/h. Close pairs then repel as strongly as any, so particles do not collapse onto
  // each other (the pairing instability, docs/model.md); lattice neighbours (R >= 1/h_factor > 2/3
  // for h_factor < 1.5) are unaffected.
  double pressureGradFactor(double r) const {
    const double q = r * inv_h;
    if (q < 2.0 / 3.0) return -(2.0 / 3.0) * sigma * inv_h * inv_h / (q > 1e-12 ? q : 1e-12);
    return gradFactor(r);
  }
};

}  // namespace rbcflow

namespace rbcflow {

// Branch-free kernel terms for vector loops, with one square root and one division per pair.
// For a pair at q^2 = r^2/h^2 and the Morris regulariser e2 = eta^2/h^2 it returns, in units of
// the kernel normalisation: w = W / sigma; f = h^2/sigma (1/r) dW/dr with the Thomas & Couchman
// gradient of CubicSpline2D::pressureGradFactor (grad W = sigma/h^2 f r), for the pressure term
// and the shifting gradient; and g = q^2 / (q^2 + e2) times the true (1/r) dW/dr (the Morris
// factor r.grad W / (r^2 + eta^2), same units). All three vanish for q >= 2. T = float gives
// 16 lanes per 512-bit vector and a faster root and division; its rounding (6e-8 relative) is
// far below the weak compressibility's own pressure noise (docs/model.md, "Pair arithmetic in
// single precision").
template <class T>
inline void cubicSplineTerms(T q2, T e2, T& w, T& f, T& g) {
  // t = 2 - q clamped at 0, so that the outer branch itself vanishes beyond the support: one
  // select per term, which GCC vectorises without mask juggling.
  const T q = std::sqrt(q2), t = std::max(T(2) - q, T(0));
  const T w_in = T(2) / T(3) - q2 + T(0.5) * q2 * q, w_out = t * t * t * (T(1) / T(6));
  // dW/dq = F with F = q (-2 + 1.5 q) inside, -t^2/2 outside; one shared division.
  const bool inner = q < T(1);
  const T F = inner ? q * (T(-2) + T(1.5) * q) : T(-0.5) * t * t;
  // q + 1e-30 rather than max(q, 1e-12): the same q for every pair apart from coincident
  // particles (q below 1e-22, where every term is masked or multiplies r = 0), and GCC then
  // keeps one division, where the select of a max lets it split the division over the selects
  // that follow (three divisions per vector, 2026-12-24).
  const T den = q2 + e2;
  const T inv = T(1) / ((q + T(1e-30)) * den);
  w = inner ? w_in : w_out;
  f = (q < T(2) / T(3) ? T(-2) / T(3) : F) * den * inv;
  g = F * q2 * inv;
}

}  // namespace rbcflow
