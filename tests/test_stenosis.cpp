// Stenosed capillary (model.md §4, paper §3.6): the wall profile, its particles and surfaces, and
// mass conservation through the throat.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/io/snapshot.hpp"
#include "solver/scene/derived.hpp"
#include "solver/step/simulation.hpp"

using namespace rbcflow;

namespace {

// The paper's stenosis, shortened: a 20 um periodic channel, 9.6 um wide, narrowing to 5.6 um
// over 10 um at x = 10 um, driven as the paper drives it by an inlet pressure band. 205 Pa over
// 20 um is the paper's gradient (615 Pa over 60 um), so the speeds are the paper's. The sound
// speed is the paper scene's at the default factor 10 (c0^2 = 100 * 615 Pa / rho0, c0 = 7.75 m/s:
// sound_speed_factor 10 sqrt(3) applied to this scene's 205 Pa); the shipped stenosis scenes take
// 28 for their cells, and the softer fluid here is the harder test of the shifting.
SceneSpec stenosedChannel() {
  SceneSpec s;
  s.dx = 0.2e-6;
  s.length = 20e-6;
  s.height = 9.6e-6;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.drive_mode = DriveMode::InletBand;
  s.pressure_drop = 205;
  s.band_width = 1e-6;
  s.expected_speed = 0.05;
  s.sound_speed_factor = 10 * std::sqrt(3.0);
  s.end_time = 1;
  s.stenosis_throat = 5.6e-6;
  s.stenosis_length = 10e-6;
  s.stenosis_center = 10e-6;
  return s;
}

// The bottom wall surface of stenosedChannel() at x, written out independently of the solver.
double bottomSurface(double x) {
  const double u = x - 10e-6;
  return std::abs(u) < 5e-6 ? 1e-6 * (1 + std::cos(2 * std::numbers::pi * u / 10e-6)) : 0.0;
}

// Volume flux per unit depth through a slab of width 2 dx around x [m^2/s].
double fluxAt(const Simulation& sim, double x) {
  const Particles& p = sim.particles();
  double q = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    if (std::abs(p.x[i].x() - x) < sim.spec().dx) q += p.mass[i] / p.rho[i] * p.v[i].x();
  return q / (2 * sim.spec().dx);
}

}  // namespace

// Wall particles lie behind the cosine surface and fluid in front of it; together they fill the
// lattice, so that no fluid particle starts with a hole in its kernel support.
TEST(Stenosis, WallParticlesLieBehindTheSurfaceAndFluidFillsTheGap) {
  Simulation sim(stenosedChannel());
  const Particles& p = sim.particles();
  const double H = 9.6e-6;
  for (std::size_t i = p.n_fluid; i < p.size(); ++i) {
    const Vec2& x = p.x[i];
    const bool bottom = x.y() < 0.5 * H;
    const double behind =
        bottom ? bottomSurface(x.x()) - x.y() : x.y() - (H - bottomSurface(x.x()));
    EXPECT_GE(behind, 0.0) << "wall particle " << i << " at " << x.transpose();
  }
  double throat_lo = HUGE_VAL, throat_hi = -HUGE_VAL;
  for (std::size_t i = 0; i < p.n_fluid; ++i) {
    const Vec2& x = p.x[i];
    EXPECT_GT(x.y(), bottomSurface(x.x())) << "fluid particle " << i;
    EXPECT_LT(x.y(), H - bottomSurface(x.x())) << "fluid particle " << i;
    if (std::abs(x.x() - 10e-6) < 0.2e-6)
      throat_lo = std::min(throat_lo, x.y()), throat_hi = std::max(throat_hi, x.y());
    // Masses come from the initial number density (docs/model.md); a full support gives every
    // particle the lattice value the wall particles carry, to the rounding of the fluid sums'
    // single-precision kernel terms (7e-8 measured, docs/model.md; 1e-6 allows for it).
    EXPECT_NEAR(p.mass[i] / p.mass[p.n_fluid], 1.0, 1e-6)
        << "fluid particle " << i << " at " << x.transpose();
  }
  // The first fluid rows at the throat lie within a spacing of the 2 um and 7.6 um surfaces.
  EXPECT_GT(throat_lo, 2.0e-6);
  EXPECT_LT(throat_lo, 2.0e-6 + 0.2e-6);
  EXPECT_LT(throat_hi, 7.6e-6);
  EXPECT_GT(throat_hi, 7.6e-6 - 0.2e-6);
  EXPECT_EQ(sim.leaks(), 0u);
}

// Snapshots carry the stenosed surfaces as polylines sampled every dx/2 on the profile.
TEST(Stenosis, SnapshotWallsFollowTheProfile) {
  Simulation sim(stenosedChannel());
  const FrameSnapshot s = takeSnapshot(sim, 0);
  ASSERT_EQ(s.walls.size(), 2u);
  for (int side = 0; side < 2; ++side) {
    const std::vector<Vec2>& w = s.walls[side];
    ASSERT_EQ(w.size(), 201u);  // 20 um / 0.1 um segments
    EXPECT_EQ(w.front().x(), 0.0);
    EXPECT_EQ(w.back().x(), 20e-6);
    for (const Vec2& q : w) {
      const double y = side == 0 ? bottomSurface(q.x()) : 9.6e-6 - bottomSurface(q.x());
      EXPECT_NEAR(q.y(), y, 1e-15);  // the same formula: round-off only
    }
  }
  EXPECT_NEAR(s.walls[0][100].y(), 2e-6, 1e-15);  // the throat, x = 10 um
}

// The signed wall distance the wall terms and the scene checker both use (the gap times the
// cosine of the wall's slope) is, within 2 dx of the stenosed surface (where the checker's dx
// rule and the wall terms act), the distance to the surface itself to 2 % of dx (the curvature's
// part; measured 1.4 %), and negative behind it.
TEST(Stenosis, SignedWallDistanceIsTheDistanceToTheSurfaceNearIt) {
  const SceneSpec s = stenosedChannel();
  auto nearest = [&](const Vec2& q) {  // to the bottom surface, sampled every 1e-3 dx
    double best = HUGE_VAL;
    for (int k = -3000; k <= 3000; ++k) {
      const double x = q.x() + 1e-3 * k * s.dx;
      best = std::min(best, (q - Vec2(x, bottomSurface(x))).norm());
    }
    return best;
  };
  for (double x = 4e-6; x <= 16e-6; x += 0.37 * s.dx)
    for (const double d : {0.25, 0.5, 1.0, 2.0}) {
      const Vec2 front(x, bottomSurface(x) + d * s.dx), behind(x, bottomSurface(x) - d * s.dx);
      EXPECT_NEAR(signedWallDistance(s, front, kBottom), nearest(front), 0.02 * s.dx)
          << front.transpose();
      EXPECT_LT(signedWallDistance(s, behind, kBottom), 0.0) << behind.transpose();
    }
}

// Mass conservation through the constriction at the default time.cfl = 1: once the flow has
// developed, the time-averaged flux through the throat equals the flux in the wide channel, and
// the run stays healthy: no failure, no fluid in the walls, a bounded density deviation.
TEST(Stenosis, FluxThroughTheThroatEqualsTheFluxInTheWideChannel) {
  Simulation sim(stenosedChannel());
  ASSERT_EQ(sim.spec().cfl, 1.0);
  ASSERT_TRUE(sim.advanceTo(40e-6)) << sim.failure()->message();
  // Samples every 1 us over 40 us. Sound sloshes through the periodic channel with period
  // L / c0 = 2.6 us and makes the instantaneous ratio swing by about 10 %; the average over
  // 15 periods, and the spread of particle volumes in a 2 dx slab (about 30 particles across),
  // leave a residual below 1 % (measured: 1.003); 3 % is the "few percent" of a mass balance
  // over discrete slabs.
  double wide = 0, throat = 0, max_dev = 0;
  for (int k = 1; k <= 40; ++k) {
    ASSERT_TRUE(sim.advanceTo(40e-6 + k * 1e-6)) << sim.failure()->message();
    wide += fluxAt(sim, 1.5e-6);
    throat += fluxAt(sim, 10e-6);
    max_dev = std::max(max_dev, sim.diagnostics().max_density_deviation);
  }
  EXPECT_GT(wide, 0);
  EXPECT_NEAR(throat / wide, 1.0, 0.03);
  EXPECT_EQ(sim.leaks(), 0u);
  // The drive alone spans dP / (rho0 c0^2) = 0.33 % of density; the rows of particles that merge
  // where the walls converge add local disorder (measured 1.14 % at most over 41-80 us). 1.5 %
  // keeps that margin and catches the clumping returning: without shifting the same run passes
  // 8 % and fails the watchdog at 28.7 us.
  EXPECT_LT(max_dev, 0.015);
}

// The shifting gradient is not part of the saved state; a restored run recomputes it and
// continues bitwise like the uninterrupted one.
TEST(Stenosis, RestoredRunWithShiftingContinuesBitwise) {
  Simulation a(stenosedChannel());
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(a.step());
  const DynamicState saved = a.dynamicState();
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(a.step());
  Simulation b(stenosedChannel());
  b.restore(saved);
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(b.step());
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
}

// "Inside a wall" is measured against the raised surface: fluid more than half a spacing behind
// the profile at the throat is a leak and stops the run; fluid closer to the surface is not.
TEST(Stenosis, FluidBehindTheRaisedSurfaceIsALeakAndStopsTheRun) {
  SceneSpec spec = stenosedChannel();
  spec.check_interval = 1;
  // The particle moved out of the first row leaves a hole that costs its neighbours about a
  // tenth of their number density, and crowds the wall particles it is moved between; the
  // density limit is lifted (to its largest allowed value) so that the wall check is the one
  // under test.
  spec.max_density_deviation = 0.99;
  Simulation sim(spec);
  const double surface = bottomSurface(10.2e-6);  // 1.992 um
  // The fluid particle nearest to the first row at the throat.
  Particles& p = sim.state();
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    if ((p.x[i] - Vec2(10.2e-6, 2.1e-6)).norm() < (p.x[k] - Vec2(10.2e-6, 2.1e-6)).norm()) k = i;
  // 0.4 dx behind the surface (measured vertically; the slope is 0.08 here): within tolerance.
  p.x[k] = Vec2(10.2e-6, surface - 0.08e-6);
  EXPECT_EQ(sim.leaks(), 0u);
  // 2 dx behind it, between four wall particles: a leak, and the health check names it.
  p.x[k] = Vec2(10.2e-6, 1.6e-6);
  EXPECT_EQ(sim.leaks(), 1u);
  sim.refresh();
  EXPECT_FALSE(sim.step());
  ASSERT_TRUE(sim.failure());
  EXPECT_EQ(sim.failure()->reason, "entered a wall");
  EXPECT_EQ(sim.failure()->index, k);
}
