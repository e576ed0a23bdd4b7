// The shear validation scene (cells issue, acceptance c) at a coarse resolution: the cell settles
// at an inclination of the reference's order and its membrane tank-treads. The 5 % comparison
// with the reference needs the full resolution and a strain of 20; see docs/results/.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "solver/step/simulation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

// s* = 0.6 in the 30 x 14 um box at dx = 0.4 um (44 nodes), K_l x 0.1, to a strain of 5.
// K_l x 0.1 keeps the perimeter within 0.3 % (measured, against 0.03 % at Table 1's K_l) and
// lets the acoustic limit bind instead of the springs: 2.6x fewer steps; the two inclination
// curves agree within 0.1 degree up to a strain of 4 (measured with rbcflow run --dx 4e-7).
// Expected: the angle reaches its plateau by a strain of 3 (measured here over strain 3-5: 21.2 deg
// with the scene's transport velocity, 16.0 deg without; reference 18.4 deg; 18.5 deg over strain
// 20-80 at 0.333 um). The band 13-25 deg is wide because at this spacing the cell is 6 particles
// thick and its angle wanders by +-3 deg later in the run, and the transport velocity's effect on
// the angle is larger here (+5.2 deg over strain 3-5, against +1.6 deg over strain 20-80 at
// 0.333 um); it still fails a cell
// that does not incline (0 deg) or that tumbles. The membrane turns clockwise with the flow's
// vorticity; for an ellipse of this shape's axes the Keller-Skalak rate is 0.28 gamma_dot
// (measured, the mean over all nodes: 0.28 here, 0.21 without the transport velocity).
TEST(Shear, CoarseCellInclinesAndTankTreads) {
  const SceneSpec spec =
      test::shippedAt("scenes/shear_s06.toml", {"cells[0].stretching_stiffness=5e-9"}, 0.4e-6);
  ASSERT_FALSE(::testing::Test::HasFailure());
  Simulation sim(spec);
  const double gamma = 0.1 / 14e-6;  // (u_top - u_bottom) / W [1/s]

  // Angles of the nodes about the centroid, sampled every 0.1 strain; their turn is the mean over
  // all nodes, which averages out how a single node speeds up and slows down along the shape.
  auto nodeAngles = [&] {
    const std::vector<Vec2> u = sim.unwrappedNodes(sim.cells()[0]);
    Vec2 c = Vec2::Zero();
    for (const Vec2& x : u) c += x;
    c /= double(u.size());
    std::vector<double> a;
    for (const Vec2& x : u) a.push_back(std::atan2(x.y() - c.y(), x.x() - c.x()));
    return a;
  };
  std::vector<double> previous = nodeAngles();
  double turned = 0, incl_sum = 0, turned_at_3 = 0;
  int incl_rows = 0;
  for (int k = 1; k <= 50; ++k) {
    ASSERT_TRUE(sim.advanceTo(0.1 * k / gamma)) << sim.failure()->message();
    const std::vector<double> a = nodeAngles();
    for (std::size_t n = 0; n < a.size(); ++n)
      turned += std::remainder(a[n] - previous[n], 2 * std::numbers::pi) / double(a.size());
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
  EXPECT_LT(inclination, 25.0);
  EXPECT_LT(rate, -0.1);
  EXPECT_GT(rate, -0.5);
  EXPECT_EQ(sim.leaks(), 0u);
  EXPECT_LT(std::abs(d.perimeter_drift), 0.01);
  EXPECT_LT(std::abs(d.area_drift), 0.01);
}
