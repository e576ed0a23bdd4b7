// DEM membrane of one cell: a closed ring of nodes joined by springs (paper Eqs. 1-4).
// Energies are per unit depth [J/m] (model.md §1); forces are their exact negative gradients.
#pragma once

#include <cstddef>
#include <tuple>
#include <vector>

#include "solver/base/types.hpp"

namespace rbcflow {

// Stiffnesses and rest state of one ring.
// The healthy cell's bending constant K_b of paper Table 1 [J/m].
constexpr double kHealthyBendingStiffness = 5e-10;

struct MembraneParams {
  double k_l = 5e-8;    // stretching constant K_l (paper Table 1)
  double k_b = kHealthyBendingStiffness;  // bending constant K_b
  double k_s = 1e-5;    // area penalty K_s
  double l0 = 0;        // spring rest length [m]
  double s_e = 0;       // target enclosed area [m^2]
};

// The three energies of paper Eqs. 1-3.
struct MembraneEnergy {
  double stretch = 0;  // E_l = 1/2 K_l sum ((l_i - l0)/l0)^2
  double bend = 0;     // E_b = 1/2 K_b sum tan^2(theta_i / 2)
  double area = 0;     // E_s = 1/2 K_s ((s - s_e)/s_e)^2
  double total() const { return stretch + bend + area; }
};

// Result of a force evaluation: the energies, and the node whose bending angle is closest to pi
// (where tan^2(theta/2) diverges), with 1 + cos(theta) there.
struct MembraneForces {
  MembraneEnergy energy;
  std::size_t sharpest_node = 0;
  double min_one_plus_cos = 2;
};

// Signed area (counter-clockwise positive) and perimeter of the closed polygon x[0..n).
double ringArea(const Vec2* x, std::size_t n);
double ringPerimeter(const Vec2* x, std::size_t n);

// A ring's nodes turned by `degrees` (counter-clockwise) about the origin and moved to `center`:
// a rest shape placed as a cell of the scene (the builder and the checker both place it so).
std::vector<Vec2> placeRing(const std::vector<Vec2>& nodes, const Vec2& center, double degrees);

// Whether q lies inside the closed polygon `poly`, by the crossing rule.
bool insidePolygon(const std::vector<Vec2>& poly, const Vec2& q);

// Energies of the ring x[0..n) (nodes in counter-clockwise order).
MembraneEnergy ringEnergy(const Vec2* x, std::size_t n, const MembraneParams& p);

// Energies, and F_i = -dE/dr_i (paper Eq. 4) added to f[0..n).
MembraneForces ringForces(const Vec2* x, std::size_t n, const MembraneParams& p, Vec2* f);

// The healthy cell of the paper (r_c = 2.8 um: 7.64 um long, 2.12 um thick). No single area
// ratio gives both numbers for these energies; s* = 0.54 gives 7.618 um and 2.117 um, both within
// 0.3 % (s* = 0.50 matches the length but is 4 % too thin). See docs/model.md.
constexpr double kHealthyAreaRatio = 0.54;
constexpr double kHealthyRadius = 2.8e-6;  // [m]

// Bending angles closer to pi than this (1 + cos(theta) below it) are a reported failure.
constexpr double kMinOnePlusCos = 1e-3;

// Equilibrium ("rest") shape of a ring that starts as a circle of radius r_c with n nodes and
// deflates to area_ratio times the circle's area (model.md §3), centred at the origin with its
// long axis along x. Every caller (the scene checker, the simulation's builder, `rbcflow shape`)
// takes the shape from here; a shape that did not converge is refused by the checker.
struct RestShape {
  std::vector<Vec2> nodes;  // [m], counter-clockwise
  double length = 0;        // x extent [m]
  double thickness = 0;     // y extent [m]
  double area = 0;          // [m^2]
  double perimeter = 0;     // [m]
  double energy = 0;        // total ring energy at the minimum [J/m]
  double max_force = 0;     // largest force component left on a node [J/m^2]
  int iterations = 0;
  bool converged = false;
};
RestShape restShape(double r_c, double area_ratio, const MembraneParams& stiffness,
                    std::size_t n = 88);

// What a rest shape depends on besides r_c (the energies are scale-free): the area ratio, the
// nodes, K_l / K_b and K_s / K_b. Shapes with one key are one minimisation (restShape keeps them).
using RestShapeKey = std::tuple<double, std::size_t, double, double>;
RestShapeKey restShapeKey(double area_ratio, const MembraneParams& stiffness, std::size_t n);

}  // namespace rbcflow
