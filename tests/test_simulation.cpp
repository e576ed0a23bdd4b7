// The SPH engine: momentum conservation, analytic flows, determinism, the health watchdog.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <random>
#include <string>

#include "solver/step/simulation.hpp"
#include "solver/step/validation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

namespace {

// A fully periodic patch of fluid, so that no wall takes up momentum.
SceneSpec periodicPatch() {
  SceneSpec s;
  s.length = s.height = 20.0;
  s.dx = 1.0;
  s.left = s.right = s.bottom = s.top = {SideType::Periodic, {0, 0}};
  s.plasma = {1000.0, 5.0};
  s.expected_speed = 1.0;
  s.end_time = 1.0;
  return s;
}

}  // namespace

// The stage table: a step runs and times each stage once, membrane and repulsion only in a scene
// with cells.
TEST(Simulation, EachStepRunsEveryStageTheSceneNeedsOnce) {
  for (SceneSpec s : {periodicPatch(), test::drivenCell()}) {
    s.check_interval = 1;
    Simulation sim(s);
    sim.resetStageTimes();
    ASSERT_TRUE(sim.step());
    for (const StageTime& st : sim.stageTimes()) {
      const std::string name = st.name;
      const bool needed = !s.cells.empty() || (name != "membrane" && name != "repulsion");
      EXPECT_EQ(st.calls, needed ? 1u : 0u) << s.name << ": " << name;
    }
  }
}

// Pressure and viscous pair terms are antisymmetric (paper Eq. 5 with kappa_ij symmetric), so
// the total force sum_i m_i a_i vanishes for any disordered state: each cluster pair's force is
// one float added to i and subtracted from j in double.
TEST(Simulation, PairForcesConserveMomentum) {
  Simulation sim(periodicPatch());
  Particles& p = sim.state();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    p.x[i] += Vec2(u(rng), u(rng));
    p.v[i] = Vec2(u(rng), u(rng)) * 5;
  }
  sim.refresh();
  Vec2 total = Vec2::Zero();
  double scale = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    total += p.mass[i] * p.a[i];
    scale += p.mass[i] * p.a[i].norm();
  }
  ASSERT_GT(scale, 0);
  // Only round-off remains: ~400 particles x ~20 terms of similar size.
  EXPECT_LT(total.norm(), 1e-12 * scale);
}

// Issue targets at 20 across: steady L2 <= 1 %; the transient rows are held to 2 %, the bound
// the issue sets from 40 across (measured here: 0.75 % at t = 0.0225 s, 0.43 % steady); the
// convergence test below guards against regressions that stay under these bounds.
TEST(Simulation, PoiseuilleMatchesSeriesSolutionAt20Across) {
  std::vector<ValidationRow> rows;
  runValidation(ValidationCase::Poiseuille, 20, [&](const ValidationRow& r) { rows.push_back(r); });
  ASSERT_EQ(rows.size(), kValidationTimes.size() + 1);
  for (const auto& r : rows) {
    EXPECT_FALSE(r.failed);
    EXPECT_LT(r.l2_rel, r.steady ? 0.01 : 0.02) << "t = " << r.t;
  }
}

// Couette: the steady profile is linear, which the mirrored wall velocity reproduces exactly up
// to round-off and the decayed transient (measured 3e-6), so 1e-4 already proves the wall sits
// at its surface rather than half a spacing out (a wall half a spacing off gives ~5 %). The
// transient rows are held to the 2 % (measured 0.64 % at t = 0.0225 s).
TEST(Simulation, CouetteMatchesSeriesSolutionAt20Across) {
  std::vector<ValidationRow> rows;
  runValidation(ValidationCase::Couette, 20, [&](const ValidationRow& r) { rows.push_back(r); });
  for (const auto& r : rows) EXPECT_LT(r.l2_rel, r.steady ? 1e-4 : 0.02) << "t = " << r.t;
}

// The wall treatment is second order: doubling the resolution must cut the steady error by more
// than the factor 2 of a first-order wall (measured 3.6x from 20 to 40 across).
TEST(Simulation, PoiseuilleErrorFallsFasterThanFirstOrder) {
  double e[2];
  int k = 0;
  for (int res : {20, 40})
    runValidation(ValidationCase::Poiseuille, res, [&](const ValidationRow& r) {
      if (r.steady) e[k] = r.l2_rel;
    }), ++k;
  EXPECT_GT(e[0] / e[1], 2.8);  // order > 1.5
}

// Every per-particle loop writes only its own particle and reductions use fixed blocks, so the
// thread count cannot change a single bit. The channel is the benchmark's (12,800 particles, more
// than ten reduction blocks) run long enough for several neighbour-list rebuilds.
TEST(Simulation, BitwiseIdenticalForOneAndTwoThreadsAndReruns) {
  SceneSpec s;
  s.dx = 0.2e-6;
  s.length = 256 * s.dx;
  s.height = 50 * s.dx;
  s.plasma = {1025.0, 1e-3};
  s.body_force = {1e4, 0};
  s.expected_speed = 0.1;
  s.end_time = 1.0;
  s.neighbor_skin = 0.05;  // small skin: rebuilds every few dozen steps
  struct Result {
    std::vector<Vec2> x, v;
    double ke, flow;
    std::size_t builds;
  };
  auto runWith = [&](int threads) {
    omp_set_num_threads(threads);
    Simulation sim(s);
    for (int k = 0; k < 400; ++k) sim.step();
    const GlobalDiagnostics g = sim.diagnostics();
    return Result{sim.particles().x, sim.particles().v, g.kinetic_energy, g.flow_rate,
                  sim.neighbors().builds()};
  };
  const Result a = runWith(1), b = runWith(2), c = runWith(2);
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_GT(a.builds, 3u);  // the comparison covers rebuilt lists
  EXPECT_EQ(a.ke, b.ke);
  EXPECT_EQ(a.flow, b.flow);
  EXPECT_EQ(b.ke, c.ke);
  ASSERT_EQ(a.x.size(), b.x.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    differ += a.x[i] != b.x[i] || a.v[i] != b.v[i] || b.x[i] != c.x[i] || b.v[i] != c.v[i];
  EXPECT_EQ(differ, 0u);
}

// The vectorised stages over cluster pairs must give the accelerations of the plain formula
// (paper Eq. 5 with the mirrored wall velocity and kappa), summed by brute force over all
// particles, on a disordered state. They differ by the pair arithmetic in single precision
// (docs/model.md): 6e-8 of each pair term, in sums that cancel to about a tenth of their terms on
// this state, so about 1e-6 of the largest acceleration (measured 7.9e-8).
TEST(Simulation, VectorisedStagesMatchTheBruteForceFormula) {
  SceneSpec s = morrisScene(ValidationCase::Couette, 20);
  Simulation sim(s);
  Particles& p = sim.state();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    p.x[i] += s.dx * Vec2(u(rng), u(rng));
    p.v[i] = 2.5e-5 * Vec2(u(rng), u(rng));
  }
  sim.refresh();
  double worst = 0, scale = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    const PairAccel ref = sim.forceTerms(i);
    worst = std::max(worst, (p.a[i] - (ref.pressure + ref.viscous)).norm());
    scale = std::max(scale, (ref.pressure + ref.viscous).norm());
  }
  ASSERT_GT(scale, 0);
  std::printf("largest deviation %.2g of the largest acceleration\n", worst / scale);
  EXPECT_LT(worst, 1e-6 * scale);
}

// A time step 20x the viscous limit makes the explicit viscous update unstable; the watchdog
// must stop the run, name a fluid particle and the viscous term, and keep an earlier good state.
TEST(Simulation, WatchdogStopsAnUnstableRunAndKeepsTheLastGoodState) {
  SceneSpec s = morrisScene(ValidationCase::Poiseuille, 20);
  s.dt = 20 * derive(s).limits.viscous;
  s.check_interval = 1;
  Simulation sim(s);
  for (int k = 0; k < 2000 && sim.step(); ++k) {
  }
  ASSERT_TRUE(sim.failure().has_value());
  const Failure& f = *sim.failure();
  EXPECT_EQ(f.kind, Kind::Plasma);
  EXPECT_LT(f.index, sim.particles().n_fluid);
  EXPECT_EQ(f.largest_term, "viscous") << f.message();
  EXPECT_LT(sim.lastGood().step, f.step);
  for (const Vec2& v : sim.lastGood().v) ASSERT_TRUE(v.allFinite());
  EXPECT_NE(f.message().find("step"), std::string::npos);
}

// With the fluid at rest and no drive, the lattice is an exact equilibrium: nothing moves.
TEST(Simulation, FluidAtRestStaysAtRest) {
  SceneSpec s = morrisScene(ValidationCase::Poiseuille, 20);
  s.body_force = Vec2::Zero();
  Simulation sim(s);
  for (int k = 0; k < 200; ++k) sim.step();
  EXPECT_LT(sim.diagnostics().max_speed, 1e-15);  // round-off only: forces cancel by symmetry
  EXPECT_LT(sim.diagnostics().max_density_deviation, 1e-12);
}

// Replicas (domain.lattice_seed): the fluid starts within 1e-6 dx of its lattice in x and y,
// the same for the same seed, different for another; membranes and walls do not move; seed 0 is
// the exact lattice. The bound is the key's definition; 2e-12 dx of slack covers the rounding of
// x + a (positions up to 50 dx with a 1e-16 relative ulp).
TEST(Simulation, LatticeSeedJittersOnlyTheFluidBelowAMillionthOfDx) {
  SceneSpec s = rbcflow::test::drivenCell();
  const Simulation exact(s);
  s.lattice_seed = 7;
  const Simulation a(s), b(s);
  s.lattice_seed = 8;
  const Simulation c(s);
  const Particles &p0 = exact.particles(), &pa = a.particles();
  ASSERT_EQ(p0.size(), pa.size());
  double largest = 0;
  std::size_t moved = 0, same_as_b = 0, same_as_c = 0;
  for (std::size_t i = 0; i < p0.size(); ++i) {
    const Vec2 d = pa.x[i] - p0.x[i];
    const bool fluid = p0.kind[i] == Kind::Plasma || p0.kind[i] == Kind::Cytoplasm;
    if (!fluid) {
      EXPECT_EQ(d.norm(), 0.0) << "particle " << i << " is not fluid and must not move";
      continue;
    }
    largest = std::max(largest, d.cwiseAbs().maxCoeff());
    moved += d.norm() > 0;
    same_as_b += pa.x[i] == b.particles().x[i];
    same_as_c += pa.x[i] == c.particles().x[i];
  }
  const std::size_t n_fluid = p0.n_fluid - p0.n_membrane;
  EXPECT_LE(largest, (1e-6 + 2e-12) * s.dx);
  EXPECT_GT(largest, 0.9e-6 * s.dx);  // the draw spans the interval (thousands of samples)
  EXPECT_EQ(moved, n_fluid);
  EXPECT_EQ(same_as_b, n_fluid);
  EXPECT_EQ(same_as_c, 0u);
}
