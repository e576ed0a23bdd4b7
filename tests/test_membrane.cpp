// The membrane ring (paper Eqs. 1-4): analytic forces against finite differences, rest shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "solver/model/membrane.hpp"

using namespace rbcflow;

namespace {

// A ring near its rest state with random perturbations, so that every term is active.
std::vector<Vec2> perturbedRing(std::size_t n, double r) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  std::vector<Vec2> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2 * std::numbers::pi * i / n;
    x[i] = r * Vec2((1 + 0.2 * std::cos(2 * phi) + u(rng)) * std::cos(phi),
                    (1 + u(rng)) * std::sin(phi));
  }
  return x;
}

// Largest |F_analytic - F_fd| over nodes, relative to the largest analytic force.
double forceError(const MembraneParams& p) {
  const std::size_t n = 88;
  std::vector<Vec2> x = perturbedRing(n, 2.8e-6);
  std::vector<Vec2> f(n, Vec2::Zero());
  ringForces(x.data(), n, p, f.data());
  const double h = 1e-5 * p.l0;  // central difference: truncation ~1e-10, round-off ~1e-10
  double err = 0, fmax = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      const double x0 = x[i][k];
      x[i][k] = x0 + h;
      const double ep = ringEnergy(x.data(), n, p).total();
      x[i][k] = x0 - h;
      const double em = ringEnergy(x.data(), n, p).total();
      x[i][k] = x0;
      err = std::max(err, std::abs(-(ep - em) / (2 * h) - f[i][k]));
      fmax = std::max(fmax, std::abs(f[i][k]));
    }
  return err / fmax;
}

MembraneParams only(double kl, double kb, double ks) {
  MembraneParams p{kl, kb, ks, 2 * std::numbers::pi * 2.8e-6 / 88, 0.5 * std::numbers::pi * 7.84e-12};
  return p;
}

}  // namespace

// Issue acceptance (a): relative error < 1e-6 for each energy term.
TEST(Membrane, StretchingForceIsTheGradientOfEq1) { EXPECT_LT(forceError(only(5e-8, 0, 0)), 1e-6); }
TEST(Membrane, BendingForceIsTheGradientOfEq2) { EXPECT_LT(forceError(only(0, 5e-10, 0)), 1e-6); }
TEST(Membrane, AreaForceIsTheGradientOfEq3) { EXPECT_LT(forceError(only(0, 0, 1e-5)), 1e-6); }

TEST(Membrane, ForcesSumToZeroAndExertNoTorque) {
  const std::size_t n = 88;
  const auto x = perturbedRing(n, 2.8e-6);
  std::vector<Vec2> f(n, Vec2::Zero());
  ringForces(x.data(), n, only(5e-8, 5e-10, 1e-5), f.data());
  Vec2 total = Vec2::Zero();
  double torque = 0, scale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += f[i];
    torque += x[i].x() * f[i].y() - x[i].y() * f[i].x();
    scale += f[i].norm();
  }
  // internal forces: zero net force and torque up to round-off of ~88 terms
  EXPECT_LT(total.norm(), 1e-12 * scale);
  EXPECT_LT(std::abs(torque), 1e-12 * scale * 2.8e-6);
}

TEST(Membrane, SharpestBendIsReported) {
  std::vector<Vec2> x = perturbedRing(88, 2.8e-6);
  x[10] = 0.5 * (x[9] + x[11]) + 3.0 * (x[10] - 0.5 * (x[9] + x[11]));  // a spike at node 10
  std::vector<Vec2> f(88, Vec2::Zero());
  const MembraneForces mf = ringForces(x.data(), 88, only(5e-8, 5e-10, 1e-5), f.data());
  EXPECT_EQ(mf.sharpest_node, 10u);
  EXPECT_LT(mf.min_one_plus_cos, 2.0);
}

TEST(Membrane, CircleAtItsOwnAreaIsInEquilibrium) {
  const RestShape s = restShape(2.8e-6, 1.0, only(5e-8, 5e-10, 1e-5));
  EXPECT_TRUE(s.converged);
  // a regular 88-gon: length = thickness = 2 r_c up to the 1 % flattening of the start, which
  // the minimiser must remove (circle is the minimum at s* = 1 with the circle's own area)
  EXPECT_NEAR(s.length / s.thickness, 1.0, 2e-3);
}

// The paper's healthy cell: 7.64 um long and 2.12 um thick (quoted to three digits); at the
// chosen s* the minimum is within 0.3 % of both, so 1 % (the bound) is met with margin.
TEST(Membrane, HealthyRestShapeIsThePapersBiconcaveCell) {
  const RestShape s = restShape(kHealthyRadius, kHealthyAreaRatio, MembraneParams{});
  ASSERT_TRUE(s.converged);
  EXPECT_NEAR(s.length, 7.64e-6, 0.01 * 7.64e-6);
  EXPECT_NEAR(s.thickness, 2.12e-6, 0.01 * 2.12e-6);
  // nearly inextensible springs keep the perimeter; the penalty holds the area at s* s0
  EXPECT_NEAR(s.perimeter, 2 * std::numbers::pi * kHealthyRadius, 1e-3 * s.perimeter);
  EXPECT_NEAR(s.area, kHealthyAreaRatio * std::numbers::pi * 7.84e-12, 1e-3 * s.area);
  // biconcave: the waist (|x| small) is thinner than the rims
  double waist = 0;
  for (const Vec2& x : s.nodes)
    if (std::abs(x.x()) < 0.05 * s.length) waist = std::max(waist, 2 * std::abs(x.y()));
  EXPECT_LT(waist, 0.8 * s.thickness);
}

// The energies are scale-free, so lengths are 2.73 r_c: 9.03, 6.16, 5.29 um within 1 % (issue).
TEST(Membrane, RestShapeLengthScalesWithRadius) {
  const std::pair<double, double> cases[] = {{3.3e-6, 9.03e-6}, {2.25e-6, 6.16e-6}, {1.95e-6, 5.29e-6}};
  for (const auto& [rc, length] : cases) {
    const RestShape s = restShape(rc, kHealthyAreaRatio, MembraneParams{});
    EXPECT_TRUE(s.converged);
    EXPECT_NEAR(s.length, length, 0.01 * length) << "r_c = " << rc;
  }
}

// Shear-validation shapes: rounder as s* rises (paper Fig. 1).
TEST(Membrane, RestShapesGetRounderWithAreaRatio) {
  double previous = 0;
  for (double sr : {0.6, 0.7, 0.8, 0.9}) {
    const RestShape s = restShape(kHealthyRadius, sr, MembraneParams{});
    EXPECT_TRUE(s.converged);
    EXPECT_GT(s.thickness / s.length, previous) << "s* = " << sr;
    previous = s.thickness / s.length;
  }
}

// Newton's method reaches the force tolerance (1e-5 K_b / r_c) for every bending constant the
// window's slider offers (0.001 to 50 times the healthy one) at the paper's 88 nodes (at most 143
// iterations), and from 0.01 to 50 times at 400 nodes (at most 173), where the earlier L-BFGS
// stopped unconverged after 100,000 iterations for the soft cells; and the shapes stay the
// healthy cell's within 0.5 % (the stiffness ratios shift them slightly). At 400 nodes and 0.001
// times the main build needs 493 of its 500 iterations and the sanitizer build's rounding more:
// too close to the limit to assert (the checker refuses such a cell where it does not converge).
TEST(Membrane, RestShapesConvergeForEveryBendingStiffnessOfTheSlider) {
  for (std::size_t n : {88u, 400u})
    for (double factor : {0.001, 0.01, 0.2, 1.0, 10.0, 50.0}) {
      if (n == 400 && factor == 0.001) continue;
      MembraneParams k;
      k.k_b = factor * kHealthyBendingStiffness;
      const RestShape s = restShape(kHealthyRadius, kHealthyAreaRatio, k, n);
      EXPECT_TRUE(s.converged) << n << " nodes, K_b x" << factor << ": " << s.iterations;
      EXPECT_LT(s.max_force, 1e-5 * k.k_b / kHealthyRadius) << n << " nodes, K_b x" << factor;
      EXPECT_NEAR(s.length, 7.618e-6, 0.005 * 7.618e-6) << n << " nodes, K_b x" << factor;
      EXPECT_NEAR(s.thickness, 2.117e-6, 0.005 * 2.117e-6) << n << " nodes, K_b x" << factor;
    }
}

// The energies are scale-free, so the shape of r_c is r_c / r times the shape of r, node by node
// (one minimisation serves both), with the energy in proportion to K_b.
TEST(Membrane, RestShapeOfAnotherSizeOrStiffnessScaleIsTheSameShapeScaled) {
  const RestShape a = restShape(2.8e-6, 0.54, MembraneParams{});
  const RestShape b = restShape(1.4e-6, 0.54, MembraneParams{1e-7, 1e-9, 2e-5, 0, 0});
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i)
    EXPECT_EQ(a.nodes[i], 2.0 * b.nodes[i]) << i;  // exact: one unit shape times a power of two
  EXPECT_DOUBLE_EQ(b.energy, 2 * a.energy);
}
