#include "solver/model/analytic.hpp"

#include <cmath>
#include <numbers>

namespace rbcflow {

namespace {
// Terms are summed until they fall below this fraction of the steady scale.
constexpr double kSeriesTol = 1e-15;
constexpr int kMaxTerms = 100000;
}  // namespace

// u = F y (L - y) / (2 nu) - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L)
//     exp(-(2n+1)^2 pi^2 nu t / L^2)
double poiseuilleVelocity(double y, double t, double gap, double nu, double force) {
  const double pi = std::numbers::pi, L = gap;
  double u = force * y * (L - y) / (2 * nu);
  const double scale = force * L * L / nu;
  for (int n = 0; n < kMaxTerms; ++n) {
    const double k = 2 * n + 1;
    const double term = 4 * scale / (pi * pi * pi * k * k * k) * std::sin(k * pi * y / L) *
                        std::exp(-k * k * pi * pi * nu * t / (L * L));
    u -= term;
    if (std::abs(term) < kSeriesTol * scale && 4 / (pi * pi * pi * k * k * k) < kSeriesTol) break;
    if (t > 0 && std::exp(-k * k * pi * pi * nu * t / (L * L)) < kSeriesTol) break;
  }
  return u;
}

// u = V y / L + sum_{n>=1} (2 V / (n pi)) (-1)^n sin(n pi y / L) exp(-n^2 pi^2 nu t / L^2)
double couetteVelocity(double y, double t, double gap, double nu, double speed) {
  const double pi = std::numbers::pi, L = gap;
  double u = speed * y / L;
  for (int n = 1; n < kMaxTerms; ++n) {
    const double decay = std::exp(-n * n * pi * pi * nu * t / (L * L));
    const double term = 2 * speed / (n * pi) * ((n % 2) ? -1.0 : 1.0) * std::sin(n * pi * y / L) *
                        decay;
    u += term;
    if (decay < kSeriesTol) break;
  }
  return u;
}

}  // namespace rbcflow
