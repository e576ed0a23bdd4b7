// Transient series solutions of plane Poiseuille and Couette flow (model.md §6, Morris, Fox &
// Zhu 1997): plates at y = 0 and y = gap, fluid at rest at t = 0, periodic in x.
#pragma once

namespace rbcflow {

// Body force `force` [m/s^2] in x, both plates fixed; u(y, t) [m/s].
double poiseuilleVelocity(double y, double t, double gap, double nu, double force);

// Plate y = gap moving at `speed` [m/s], y = 0 fixed; u(y, t) [m/s].
double couetteVelocity(double y, double t, double gap, double nu, double speed);

}  // namespace rbcflow
