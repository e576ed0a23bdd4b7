// The simulation box: extents, which axes are periodic, and the minimum-image convention.
#pragma once

#include <cmath>

#include "solver/base/types.hpp"

namespace rbcflow {

struct Box {
  Vec2 size{0, 0};                  // domain extent [m]; periodic axes wrap at [0, size)
  bool periodic[2] = {false, false};

  // Separation r_i - r_j under the minimum-image convention on periodic axes.
  Vec2 separation(const Vec2& xi, const Vec2& xj) const {
    Vec2 d = xi - xj;
    for (int k = 0; k < 2; ++k) {
      if (!periodic[k]) continue;
      const double half = 0.5 * size[k];
      if (d[k] > half) d[k] -= size[k];
      else if (d[k] < -half) d[k] += size[k];
    }
    return d;
  }

  // Wrap a position back into [0, size) on periodic axes.
  void wrap(Vec2& x) const {
    for (int k = 0; k < 2; ++k) {
      if (!periodic[k]) continue;
      if (x[k] >= size[k]) x[k] -= size[k];
      else if (x[k] < 0) x[k] += size[k];
      // A particle that jumped more than a period (only after a blow-up) is still put back.
      if (x[k] < 0 || x[k] >= size[k]) x[k] -= size[k] * std::floor(x[k] / size[k]);
    }
  }
};

// Branch-free minimum image for vector loops: d - L nearbyint(d / L), which GCC vectorises as a
// rounding instruction (SSE4.1 and later: a build with RBCFLOW_NATIVE=OFF for plain x86-64 calls
// libm here instead, correct but scalar); a non-periodic axis takes 1/L = 0 and never wraps.
struct MinImage {
  double lx, ilx, ly, ily;  // period per axis [m] and its inverse (0 when not periodic) [1/m]
  explicit MinImage(const Box& b)
      : lx(b.size.x()),
        ilx(b.periodic[0] ? 1.0 / b.size.x() : 0.0),
        ly(b.size.y()),
        ily(b.periodic[1] ? 1.0 / b.size.y() : 0.0) {}
  double x(double d) const { return d - lx * std::nearbyint(d * ilx); }
  double y(double d) const { return d - ly * std::nearbyint(d * ily); }
};

}  // namespace rbcflow
