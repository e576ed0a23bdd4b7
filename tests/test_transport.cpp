// Transport-velocity formulation (Adami et al. 2013, docs/model.md): the background pressure moves
// plasma and cytoplasm towards a uniform arrangement without entering their momentum.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "solver/step/simulation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

namespace {

// A 6 x 4 um channel of plasma at rest between walls at rest, periodic in x, at the paper's
// spacing, with the sound-speed factor of the shear scenes (100).
SceneSpec restingChannel(double transport) {
  SceneSpec s;
  s.dx = 0.2e-6;
  s.length = 6e-6;
  s.height = 4e-6;
  s.expected_speed = 0.05;
  s.sound_speed_factor = 100;
  s.end_time = 1;
  s.transport_velocity = transport;
  return s;
}

// Every fluid particle displaced by up to 0.04 dx in each direction (a fixed seed).
void disturb(Simulation& sim) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  Particles& p = sim.state();
  for (std::size_t i = 0; i < p.n_fluid; ++i) p.x[i] += sim.spec().dx * Vec2(u(rng), u(rng));
  sim.refresh();
}

}  // namespace

// On the seeding lattice every particle's kernel support is full and symmetric, so the background
// sum vanishes: a fluid at rest stays exactly where it is.
TEST(Transport, FluidAtRestOnTheLatticeDoesNotMove) {
  Simulation sim(restingChannel(0.04));
  const std::vector<Vec2> x0 = sim.particles().x;
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(sim.step());
  double moved = 0;
  for (std::size_t i = 0; i < sim.particles().n_fluid; ++i)
    moved = std::max(moved, (sim.particles().x[i] - x0[i]).norm());
  // Rounding only: the sums over a symmetric support cancel to the rounding of the
  // single-precision kernel terms (6e-8 of a term, docs/model.md), which over 200 steps moves a
  // particle by 1e-8 of the spacing (0.2 um); 1e-6 of it bounds that with margin.
  EXPECT_LT(moved, 1e-6 * sim.spec().dx);
}

// The background acceleration against paper-independent arithmetic: one particle displaced by
// 0.1 dx from its lattice site, every other particle at rest on the lattice. Over one step from
// rest the momentum moves it by dt^2/2 a(0); what the drift adds beyond that must be dt dt_ac/2 a_b
// (dt_ac = 0.35 h / (c0 + U), the acoustic limit at rest) with a_b = -(p_b/m_i) sum_j (V_i^2 +
// V_j^2) grad_i W_ij (Adami et al. 2013), p_b = 0.04 rho0 c0^2,
// summed here directly over every particle of the scene with the pressure term's gradient; and it
// must point back towards the site. The scene halves time.cfl: dt_ac must not follow it, or the
// ordering per unit time would halve with the step (it once did).
TEST(Transport, DisplacedParticleMovesByTheBackgroundPressureSum) {
  SceneSpec spec = restingChannel(0.04);
  spec.cfl = 0.5;
  Simulation sim(spec);
  Particles& p = sim.state();
  const std::size_t i = p.n_fluid / 2;
  const Vec2 shift = sim.spec().dx * Vec2(0.1, 0.03);
  p.x[i] += shift;
  sim.refresh();
  const Vec2 x0 = p.x[i], a0 = p.a[i];
  const double dt = sim.nextDt();
  const double tau = 0.5 * 0.35 * sim.derived().h / (sim.derived().c0 + spec.expected_speed);

  const CubicSpline2D kernel(sim.derived().h);
  const double vi = p.mass[i] / p.rho[i];
  Vec2 sum = Vec2::Zero();
  for (std::size_t j = 0; j < p.size(); ++j) {
    if (j == i) continue;
    const Vec2 d = sim.box().separation(p.x[i], p.x[j]);
    const double r = d.norm();
    if (r >= kernel.support) continue;
    const double vj = p.mass[j] / p.rho[j];
    sum += (vi * vi + vj * vj) * kernel.pressureGradFactor(r) * d;
  }
  const double rho0_c2 = p.rho0[i] * sim.derived().c0 * sim.derived().c0;
  const Vec2 a_b = -(0.04 * rho0_c2 / p.mass[i]) * sum;

  ASSERT_TRUE(sim.step(dt));
  const Vec2 extra = sim.particles().x[i] - x0 - 0.5 * dt * dt * a0;
  const Vec2 expected = dt * tau * a_b;
  std::printf("displacement by the background pressure %.3e m (expected %.3e m)\n", extra.norm(),
              expected.norm());
  // Same terms in double here and single precision in the solver (docs/model.md, 6e-8 of each
  // term) in a sum that cancels to about a tenth of its terms: measured 2e-6 of the result,
  // so 1e-5. A wrong factor or term would be off by order one.
  EXPECT_LT((extra - expected).norm(), 1e-5 * expected.norm());
  EXPECT_LT(a_b.dot(shift), 0.0);  // restoring
}

// The background acceleration is not part of the saved state; a restored run recomputes it and
// continues bitwise like the uninterrupted one.
TEST(Transport, RestoredRunContinuesBitwise) {
  Simulation a(restingChannel(0.04));
  disturb(a);
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(a.step());
  const DynamicState saved = a.dynamicState();
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(a.step());
  Simulation b(restingChannel(0.04));
  b.restore(saved);
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(b.step());
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
}
