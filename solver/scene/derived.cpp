#include "solver/scene/derived.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace rbcflow {

const char* dtLimitName(DtLimit l) {
  switch (l) {
    case DtLimit::Fixed: return "fixed";
    case DtLimit::Acoustic: return "acoustic";
    case DtLimit::Viscous: return "viscous";
    case DtLimit::BodyForce: return "body_force";
    case DtLimit::Membrane: return "membrane";
  }
  return "?";
}

double DtLimits::smallest() const {
  return std::min({acoustic, viscous, body_force, membrane * membrane_substeps});
}

DtLimit DtLimits::binding() const {
  const double m = smallest();
  if (m == acoustic) return DtLimit::Acoustic;
  if (m == viscous) return DtLimit::Viscous;
  if (m == body_force) return DtLimit::BodyForce;
  return DtLimit::Membrane;
}

// The most sub-steps "as many as needed" takes: far beyond any shipped scene's (3), it only
// keeps a scene without a fluid limit from asking for an unbounded count.
constexpr int kMaxAutoSubsteps = 1000;

int membraneSubsteps(const SceneSpec& s, const DtLimits& l, double dt) {
  if (s.membrane_substeps > 0) return s.membrane_substeps;
  if (!(dt > 0) || !std::isfinite(l.membrane) || !std::isfinite(dt)) return 1;
  return int(std::clamp(std::ceil(dt / l.membrane), 1.0, double(kMaxAutoSubsteps)));
}

DtLimits dtLimits(const SceneSpec& s, const Derived& d, double vmax) {
  DtLimits l;
  const double inf = std::numeric_limits<double>::infinity();
  // Acoustic CFL: a signal crosses at most 0.35 h per step (docs/model.md, "Time integration":
  // measured stable, and identical DI curves to 0.16 ms against the fixed 1e-9 s).
  l.acoustic = d.c0 > 0 ? 0.35 * d.h / (d.c0 + vmax) : inf;
  // Viscous diffusion limit, the tightest phase.
  l.viscous = inf;
  for (const PhaseSpec* p : presentPhases(s))
    if (p->viscosity > 0) l.viscous = std::min(l.viscous, 0.125 * d.h * d.h * p->density / p->viscosity);
  // Body-force limit.
  const double f = driveForce(s).norm();
  l.body_force = f > 0 ? 0.25 * std::sqrt(d.h / f) : inf;
  // Membrane springs: the period sqrt(m/k) of a node of mass rho_m dx^2 on springs of stiffness
  // K_l / l0^2 (model.md §1).
  l.membrane = inf;
  const double m = s.membrane.density * s.dx * s.dx;
  for (const CellSpec& c : s.cells) {
    const double l0 = membraneParams(c).l0;
    l.membrane = std::min(l.membrane, 0.5 * std::sqrt(m * l0 * l0 / c.k_l));
  }
  l.acoustic *= s.cfl;
  l.viscous *= s.cfl;
  l.body_force *= s.cfl;
  l.membrane *= s.cfl;
  l.membrane_substeps =
      membraneSubsteps(s, l, std::min({l.acoustic, l.viscous, l.body_force}));
  return l;
}

SceneSpec atResolution(SceneSpec s, double dx) {
  for (CellSpec& c : s.cells) {
    const int n = int(std::lround(c.nodes * s.dx / dx));
    const double ratio = double(n) / c.nodes;
    c.k_b *= ratio;
    c.k_l /= ratio;
    c.nodes = n;
  }
  s.dx = dx;
  return s;
}

MembraneParams membraneParams(const CellSpec& c) {
  return {c.k_l, c.k_b, c.k_s, 2 * std::numbers::pi * c.radius / c.nodes,
          c.area_ratio * std::numbers::pi * c.radius * c.radius};
}

Vec2 driveForce(const SceneSpec& s) {
  if (s.drive_mode == DriveMode::Uniform) return s.body_force;
  return Vec2(s.band_width > 0 ? s.pressure_drop / (s.plasma.density * s.band_width) : 0.0, 0.0);
}

std::vector<const PhaseSpec*> presentPhases(const SceneSpec& s) {
  if (s.cells.empty()) return {&s.plasma};
  return {&s.plasma, &s.cytoplasm, &s.membrane};
}

// Sound speed after Morris, Fox & Zhu (1997): with delta = 1/factor^2 the allowed density
// variation, c0^2 >= max(U^2, nu U / L, |f| L, dP / rho) / delta, so that neither the flow speed,
// the viscous stress, the body force nor the driving pressure compresses the fluid by more than
// delta. L is the smallest walled extent (the height for a channel).
double soundSpeed(const SceneSpec& s) {
  const double delta = 1.0 / (s.sound_speed_factor * s.sound_speed_factor);
  const double u = s.expected_speed;
  double walled = HUGE_VAL;
  if (s.bottom.type == SideType::Wall) walled = std::min(walled, s.height);
  if (s.left.type == SideType::Wall) walled = std::min(walled, s.length);
  if (!std::isfinite(walled)) walled = std::min(s.length, s.height);
  double c2 = u * u;
  for (const PhaseSpec* p : presentPhases(s)) {
    if (p->density <= 0) continue;
    c2 = std::max(c2, p->viscosity / p->density * u / walled);
    c2 = std::max(c2, s.pressure_drop / p->density);
  }
  c2 = std::max(c2, s.body_force.norm() * walled);
  return std::sqrt(c2 / delta);
}

// The number of spacings in `extent`, or -1 when it is not a finite count an int can hold (a
// domain of 53687 m at 0.2 um; the checker reports it).
int spacings(double extent, double dx) {
  const double n = extent / dx;
  return std::isfinite(n) && n >= 0 && n < 1e9 ? static_cast<int>(std::lround(n)) : -1;
}

Derived derive(const SceneSpec& s) {
  Derived d;
  d.h = s.h_factor * s.dx;
  d.support = 2.0 * d.h;
  d.c0 = soundSpeed(s);
  d.wall_layers = s.dx > 0 ? static_cast<int>(std::ceil(d.support / s.dx)) : 0;
  d.nx = s.dx > 0 ? spacings(s.length, s.dx) : 0;
  d.ny = s.dx > 0 ? spacings(s.height, s.dx) : 0;
  d.limits = dtLimits(s, d, s.expected_speed);
  return d;
}

double wallRise(const SceneSpec& s, double x) {
  if (s.stenosis_throat <= 0 || s.stenosis_length <= 0) return 0;
  const double u = x - s.stenosis_center;
  if (std::abs(u) >= 0.5 * s.stenosis_length) return 0;
  return 0.25 * (s.height - s.stenosis_throat) *
         (1 + std::cos(2 * std::numbers::pi * u / s.stenosis_length));
}

}  // namespace rbcflow
