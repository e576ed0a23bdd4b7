// The simulation box: extents, which axes are periodic, and the minimum-image convention.
#pragma once

#include "solver/types.hpp"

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
    }
  }
};

}  // namespace rbcflow
