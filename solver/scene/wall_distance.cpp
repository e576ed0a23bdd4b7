// The signed wall distance of derived.hpp. It has a file of its own, apart from wallRise() in
// derived.cpp, so that the compiler cannot inline wallRise() into it: inlined, its product could
// be fused with the gap's subtraction into one multiply-add (GCC contracts across statements with
// -march=native), which would change the solver's numbers in their last bits.
#include "solver/scene/derived.hpp"

#include <cmath>

namespace rbcflow {

// The slope is a central difference of wallRise() over 2e-3 dx.
double signedWallDistance(const SceneSpec& s, const Vec2& x, int side) {
  switch (side) {
    case kLeft: return x.x();
    case kRight: return s.length - x.x();
    default: break;
  }
  const double rise = wallRise(s, x.x());
  const double gap = side == kBottom ? x.y() - rise : s.height - rise - x.y();
  if (s.stenosis_throat <= 0) return gap;
  const double e = 1e-3 * s.dx;
  const double slope = (wallRise(s, x.x() + e) - wallRise(s, x.x() - e)) / (2 * e);
  return gap / std::sqrt(1 + slope * slope);
}

}  // namespace rbcflow
