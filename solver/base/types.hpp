// Basic types shared by the whole solver: 2D vectors and particle kinds.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace rbcflow {

using Vec2 = Eigen::Vector2d;

// Kind of an SPH particle (model.md §1). Fluid kinds come first so that `kind < Wall` means fluid.
enum class Kind : std::uint8_t { Plasma = 0, Cytoplasm = 1, Membrane = 2, Wall = 3 };

inline const char* kindName(Kind k) {
  switch (k) {
    case Kind::Plasma: return "plasma";
    case Kind::Cytoplasm: return "cytoplasm";
    case Kind::Membrane: return "membrane";
    case Kind::Wall: return "wall";
  }
  return "?";
}

}  // namespace rbcflow
