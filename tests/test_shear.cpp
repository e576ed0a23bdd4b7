// The shear validation scene (cells issue, acceptance c) at a coarse resolution: the cell settles
// at an inclination of the reference's order and its membrane tank-treads. The 5 % comparison
// with the reference needs the full resolution and a strain of 20; see docs/results/.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "solver/simulation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

// s* = 0.6 in the 30 x 14 um box at dx = 0.4 um (44 nodes), K_l x 0.1, to a strain of 5.
// K_l x 0.1 keeps the perimeter within 0.3 % (measured, against 0.03 % at Table 1's K_l) and
// lets the acoustic limit bind instead of the springs: 2.6x fewer steps; the two inclination
// curves agree within 0.1 degree up to a strain of 4 (measured with rbcflow run --dx 4e-7).
// Expected: the angle reaches its plateau by a strain of 3 (measured here: 16.0 deg over strain
// 3-5, and 16.2 deg over 15-20 at 0.2 um; reference 18.4 deg). The band 13-22 deg (about -30 % /
// +20 % of the reference) is wide because at this spacing the cell is 6 particles thick and its
// angle wanders by +-3 deg later in the run; it still fails a cell that does not incline (0 deg) or
// that tumbles. The membrane turns clockwise with the flow's vorticity; for an ellipse of this
// shape's axes the Keller-Skalak rate is 0.28 gamma_dot (measured: 0.17 here, 0.2 at 0.2 um).
TEST(Shear, CoarseCellInclinesAndTankTreads) {
  const SceneSpec spec =
      test::shippedAt("scenes/shear_s06.toml", {"cells[0].stretching_stiffness=5e-9"}, 0.4e-6);
  ASSERT_FALSE(::testing::Test::HasFailure());
  Simulation sim(spec);
  const double gamma = 0.1 / 14e-6;  // (u_top - u_bottom) / W [1/s]

  // Angle of node 0 about the centroid, unwrapped, sampled every 0.1 strain.
  auto nodeAngle = [&] {
    const std::vector<Vec2> u = sim.unwrappedNodes(sim.cells()[0]);
    Vec2 c = Vec2::Zero();
    for (const Vec2& x : u) c += x;
    c /= double(u.size());
    return std::atan2(u[0].y() - c.y(), u[0].x() - c.x());
  };
  double turned = 0, previous = nodeAngle(), incl_sum = 0, turned_at_3 = 0;
  int incl_rows = 0;
  for (int k = 1; k <= 50; ++k) {
    ASSERT_TRUE(sim.advanceTo(0.1 * k / gamma)) << sim.failure()->message();
    const double a = nodeAngle();
    turned += std::remainder(a - previous, 2 * std::numbers::pi);
    previous = a;
    if (k == 30) turned_at_3 = turned;
    if (k >= 30) {
      incl_sum += sim.cellDiagnostics()[0].inclination;
      ++incl_rows;
    }
  }
  const CellDiagnostics d = sim.cellDiagnostics()[0];
  const double inclination = incl_sum / incl_rows;
  const double rate = (turned - turned_at_3) / 2.0;  // [rad per unit strain], strain 3 to 5
  std::printf("coarse shear: inclination %.2f deg (strain 3-5), membrane rate %.3f gamma_dot\n",
              inclination, rate);
  EXPECT_GT(inclination, 13.0);
  EXPECT_LT(inclination, 22.0);
  EXPECT_LT(rate, -0.1);
  EXPECT_GT(rate, -0.5);
  EXPECT_EQ(sim.leaks(), 0u);
  EXPECT_LT(std::abs(d.perimeter_drift), 0.01);
  EXPECT_LT(std::abs(d.area_drift), 0.01);
}
