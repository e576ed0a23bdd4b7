// Tait equation of state (paper Eq. 7) and its inverse.
#pragma once

#include <algorithm>
#include <cmath>

namespace rbcflow {

// The Tait stiffness B = rho0 c0^2 / 7 of a phase of rest density rho0 and sound speed c0 [Pa].
inline double taitStiffness(double rho0, double c0) { return rho0 * c0 * c0 / 7.0; }

// p = B ((rho/rho0)^7 - 1).
inline double taitPressure(double rho, double rho0, double b) {
  const double r = rho / rho0;
  const double r2 = r * r, r4 = r2 * r2;
  return b * (r4 * r2 * r - 1.0);
}

// rho = rho0 (1 + p/B)^(1/7), for wall particles whose pressure is extrapolated; the argument is
// floored so that a strong suction cannot give a non-positive density.
inline double taitDensity(double p, double rho0, double b) {
  return rho0 * std::pow(std::max(1.0 + p / b, 1e-6), 1.0 / 7.0);
}

}  // namespace rbcflow
