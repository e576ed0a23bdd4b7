// Particle state as a structure of arrays. All particles of all kinds live in one set of arrays:
// membrane nodes first (`n_membrane`, cell by cell), then plasma and cytoplasm, then walls
// (`n_fluid` counts everything before the walls: membrane nodes are SPH particles too).
#pragma once

#include <cstdint>
#include <vector>

#include "solver/base/types.hpp"

namespace rbcflow {

struct Particles {
  // Mutable state, (n)
  std::vector<Vec2> x;        // position [m]
  std::vector<Vec2> v;        // velocity [m/s]
  std::vector<Vec2> a;        // acceleration of the last force evaluation [m/s^2]
  std::vector<double> rho;    // density [kg/m^3]
  std::vector<double> p;      // pressure [Pa]
  std::vector<double> kappa;  // viscous-sum normalisation (1 on a continuum) [-]

  // Constant per particle, (n)
  std::vector<Kind> kind;
  std::vector<std::int32_t> cell;  // cell of a membrane node or cytoplasm particle, -1 otherwise
  std::vector<double> mass;   // mass per unit depth [kg/m]
  std::vector<double> rho0;   // rest density [kg/m^3]
  std::vector<double> mu;     // dynamic viscosity [Pa s]
  std::vector<double> eos_b;  // Tait stiffness B = rho0 c0^2 / 7 [Pa]

  // Wall particles only, indexed by (i - n_fluid): which side and how deep behind its surface.
  std::vector<std::uint8_t> wall_side;  // 0 left, 1 right, 2 bottom, 3 top
  std::vector<double> wall_depth;       // distance behind the wall surface [m]

  std::size_t n_fluid = 0;
  std::size_t n_membrane = 0;

  std::size_t size() const { return x.size(); }
  bool isFluid(std::size_t i) const { return i < n_fluid; }

  void resize(std::size_t n) {
    x.resize(n, Vec2::Zero());
    v.resize(n, Vec2::Zero());
    a.resize(n, Vec2::Zero());
    rho.resize(n, 0.0);
    p.resize(n, 0.0);
    kappa.resize(n, 1.0);
    kind.resize(n, Kind::Plasma);
    cell.resize(n, -1);
    mass.resize(n, 0.0);
    rho0.resize(n, 0.0);
    mu.resize(n, 0.0);
    eos_b.resize(n, 0.0);
  }
};

}  // namespace rbcflow
