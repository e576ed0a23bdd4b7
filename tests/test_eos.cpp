// Tait equation of state (paper Eq. 7).
#include <gtest/gtest.h>

#include "solver/model/eos.hpp"

using namespace rbcflow;

TEST(Eos, ZeroAtRestAndSoundSpeedSquaredAsSlope) {
  const double rho0 = 1025, c0 = 2.0, b = taitStiffness(rho0, c0);
  EXPECT_EQ(taitPressure(rho0, rho0, b), 0.0);
  const double e = 1e-6 * rho0;
  const double slope = (taitPressure(rho0 + e, rho0, b) - taitPressure(rho0 - e, rho0, b)) / (2 * e);
  EXPECT_NEAR(slope, c0 * c0, 1e-6 * c0 * c0);  // dp/drho = c0^2 at rest; FD error ~ 1e-11
}

TEST(Eos, InverseRecoversDensity) {
  const double rho0 = 1050, b = rho0 * 0.01 / 7;
  for (double rho = 0.97 * rho0; rho < 1.03 * rho0; rho += 0.005 * rho0)
    EXPECT_NEAR(taitDensity(taitPressure(rho, rho0, b), rho0, b), rho, 1e-10 * rho0);
}
