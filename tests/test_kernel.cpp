// The cubic spline kernel (paper Eq. 6): normalisation, gradient, compact support.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "solver/model/kernel.hpp"

using namespace rbcflow;

// Radial quadrature of 2 pi r W(r) over the support; the kernel is piecewise cubic, so Simpson
// with 20000 intervals is exact to round-off.
TEST(Kernel, IntegratesToOneOverThePlane) {
  const CubicSpline2D k(1.3);
  const int n = 20000;
  const double b = k.support, dr = b / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * dr, c = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += c * 2 * std::numbers::pi * r * k.w(r);
  }
  s *= dr / 3;
  EXPECT_NEAR(s, 1.0, 1e-12);  // quadrature exact to round-off for a piecewise polynomial
}

TEST(Kernel, DerivativeMatchesCentralDifference) {
  const CubicSpline2D k(0.7);
  for (double r = 0.01; r < k.support; r += 0.0371) {
    const double e = 1e-6;
    const double fd = (k.w(r + e) - k.w(r - e)) / (2 * e);
    // central difference error ~ e^2 W''' ~ 1e-12 relative to the kernel scale
    EXPECT_NEAR(k.dwdr(r), fd, 1e-7 * k.sigma) << "r = " << r;
    EXPECT_NEAR(k.gradFactor(r) * r, k.dwdr(r), 1e-12 * k.sigma);
  }
}

TEST(Kernel, VanishesOutsideSupportAndIsContinuousAtKnots) {
  const CubicSpline2D k(1.0);
  EXPECT_EQ(k.w(2.0), 0.0);
  EXPECT_EQ(k.w(2.5), 0.0);
  EXPECT_EQ(k.dwdr(2.0), 0.0);
  // value and slope continuous at R = 1 (the two branches meet)
  EXPECT_NEAR(k.w(1.0 - 1e-12), k.w(1.0 + 1e-12), 1e-10);
  EXPECT_NEAR(k.dwdr(1.0 - 1e-12), k.dwdr(1.0 + 1e-12), 1e-10);
}

TEST(Kernel, BranchFreeTermsMatchKernel) {
  const CubicSpline2D k(1.0);
  const double eta2 = 0.01;
  for (double q = 0.013; q < 2.5; q += 0.013) {
    double w, f, g;
    cubicSplineTerms(q * q, eta2, w, f, g);
    EXPECT_NEAR(k.sigma * w, k.w(q), 1e-14);
    EXPECT_NEAR(k.sigma * f, k.pressureGradFactor(q), 1e-13);
    EXPECT_NEAR(k.sigma * g, k.gradFactor(q) * q * q / (q * q + eta2), 1e-13);
    // Single precision, as the pair loops use it: the terms are O(1) (|f| <= 2/q near 0), so
    // a few float roundings (2^-24 = 6e-8 each) of q^2, the root and the division bound the
    // error at 1e-6 relative to the larger of the term and 1.
    float wf, ff, gf;
    cubicSplineTerms(static_cast<float>(q * q), static_cast<float>(eta2), wf, ff, gf);
    EXPECT_NEAR(wf, w, 1e-6 * std::max(1.0, std::abs(w))) << "q = " << q;
    EXPECT_NEAR(ff, f, 1e-6 * std::max(1.0, std::abs(f))) << "q = " << q;
    EXPECT_NEAR(gf, g, 1e-6 * std::max(1.0, std::abs(g))) << "q = " << q;
  }
}

// The pressure gradient of Thomas & Couchman: the kernel's own from R = 2/3 on (so every lattice
// neighbour at h = 1.2 dx, R >= 0.83, sees the unchanged kernel), and below it the peak |dW/dr|,
// so that the repulsion of a close pair never weakens as the pair closes.
TEST(Kernel, PressureGradientKeepsItsPeakBelowTwoThirds) {
  const CubicSpline2D k(1.0);
  const double peak = -k.dwdr(2.0 / 3.0);  // the largest |dW/dr| of the cubic spline
  for (double q = 0.01; q < 2.5; q += 0.01) {
    EXPECT_LE(-k.dwdr(q), peak * (1 + 1e-12)) << "q = " << q;
    const double dwdr_p = k.pressureGradFactor(q) * q;
    if (q >= 2.0 / 3.0) EXPECT_NEAR(dwdr_p, k.dwdr(q), 1e-14) << "q = " << q;
    else EXPECT_NEAR(dwdr_p, -peak, 1e-14) << "q = " << q;
  }
}
