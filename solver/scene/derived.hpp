// Derived parameters: everything computed from a SceneSpec in one place (h, c0, EOS stiffness,
// particle mass, wall layers, the time-step limits). Both the checker and the Simulation use it.
#pragma once

#include <string>
#include <vector>

#include "solver/model/membrane.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

// How far the bottom wall surface is raised at x (the top one is lowered by the same): the
// cosine constriction of model.md §4, (D - d)/4 (1 + cos(2 pi (x - center) / length)) inside
// |x - center| < length/2, zero elsewhere and in a straight channel. x is not wrapped.
double wallRise(const SceneSpec& s, double x);

// The sides of the domain, numbered as wall particles record theirs (Particles::wall_side).
enum Side : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };

// Signed distance of x from the surface of wall `side`: positive in front of it, negative behind
// it. For a constricted wall, the vertical gap times the cosine of the wall's slope at x (the
// distance to the wall's tangent there). The solver's wall terms and the scene checker's cell
// placement both measure by it. x is not wrapped.
double signedWallDistance(const SceneSpec& s, const Vec2& x, int side);

// The stability limits of model.md §2; `binding` names the smallest.
enum class DtLimit : int { Fixed = 0, Acoustic = 1, Viscous = 2, BodyForce = 3, Membrane = 4 };
const char* dtLimitName(DtLimit l);

struct DtLimits {
  double acoustic = 0;    // 0.35 h / (c0 + |v|max) [s]
  double viscous = 0;     // 0.125 h^2 rho0 / mu, smallest over the phases [s]
  double body_force = 0;  // 0.25 sqrt(h / |f|max) [s]; infinity without a body force
  double membrane = 0;    // 0.5 sqrt(m / k), k = K_l / l0^2, stiffest cell [s]; inf without cells
  // Ring-force sub-steps per step (time.membrane_substeps, or with 0 the fewest that let the
  // step be set by the other limits): the membrane then bounds the step at membrane x substeps.
  int membrane_substeps = 1;
  double smallest() const;
  DtLimit binding() const;
};

// Ring-force sub-steps of a step of length dt: time.membrane_substeps, or with 0 the fewest that
// keep each sub-step within the membrane limit.
int membraneSubsteps(const SceneSpec& s, const DtLimits& l, double dt);

struct Derived {
  double h = 0;            // smoothing length [m]
  double support = 0;      // kernel support radius 2h [m]
  double c0 = 0;           // artificial sound speed [m/s], soundSpeed()
  int wall_layers = 0;     // wall particle layers, enough to cover the support
  int nx = 0, ny = 0;      // fluid lattice size; -1 when too large to count (checkScene says so)
  DtLimits limits;         // at rest (|v|max = expected speed)
};

Derived derive(const SceneSpec& s);

// The ring parameters of a cell: its stiffnesses, the spring rest length 2 pi r_c / nodes and the
// target area s* pi r_c^2 (model.md §3).
MembraneParams membraneParams(const CellSpec& c);

// The phases that have particles in this scene: plasma, and cytoplasm and membrane with cells.
std::vector<const PhaseSpec*> presentPhases(const SceneSpec& s);

// Artificial sound speed c0 [m/s] (see derived.cpp for the criterion).
double soundSpeed(const SceneSpec& s);

// Body force per unit mass the drive puts on plasma [m/s^2]: the uniform body force, or
// pressure_drop / (rho0 band_width) in +x inside the inlet band.
Vec2 driveForce(const SceneSpec& s);

// The scene at particle spacing dx with the same physics: every membrane ring gets
// round(n dx_old / dx) nodes (springs as long as before relative to dx), and its per-spring
// stiffnesses are rescaled so that the continuum moduli stay fixed: the bending modulus
// kappa = K_b l0 / 4 (paper Eq. 2 for small angles) and the line stretching modulus K_l / l0
// (Eq. 1), i.e. K_b x n_new / n_old and K_l x n_old / n_new. Everything else is unchanged;
// the domain must still be a whole number of spacings (the scene check says so).
SceneSpec atResolution(SceneSpec s, double dx);

// Limits for the current largest speed [m/s]; scene values otherwise.
DtLimits dtLimits(const SceneSpec& s, const Derived& d, double vmax);

}  // namespace rbcflow
