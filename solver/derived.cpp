#include "solver/derived.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rbcflow {

const char* dtLimitName(DtLimit l) {
  switch (l) {
    case DtLimit::Fixed: return "fixed";
    case DtLimit::Acoustic: return "acoustic";
    case DtLimit::Viscous: return "viscous";
    case DtLimit::BodyForce: return "body_force";
  }
  return "?";
}

double DtLimits::smallest() const { return std::min({acoustic, viscous, body_force}); }

DtLimit DtLimits::binding() const {
  const double m = smallest();
  if (m == acoustic) return DtLimit::Acoustic;
  if (m == viscous) return DtLimit::Viscous;
  return DtLimit::BodyForce;
}

DtLimits dtLimits(const SceneSpec& s, const Derived& d, double vmax) {
  DtLimits l;
  const double inf = std::numeric_limits<double>::infinity();
  // Acoustic CFL: a signal must not cross more than a quarter of h per step.
  l.acoustic = d.c0 > 0 ? 0.25 * d.h / (d.c0 + vmax) : inf;
  // Viscous diffusion limit, the tightest phase.
  l.viscous = inf;
  for (const PhaseSpec* p : {&s.plasma, &s.cytoplasm})
    if (p->viscosity > 0) l.viscous = std::min(l.viscous, 0.125 * d.h * d.h * p->density / p->viscosity);
  // Body-force limit.
  const double f = s.body_force.norm();
  l.body_force = f > 0 ? 0.25 * std::sqrt(d.h / f) : inf;
  l.acoustic *= s.cfl;
  l.viscous *= s.cfl;
  l.body_force *= s.cfl;
  return l;
}

Derived derive(const SceneSpec& s) {
  Derived d;
  d.h = s.h_factor * s.dx;
  d.support = 2.0 * d.h;
  d.c0 = s.sound_speed_factor * s.expected_speed;
  d.wall_layers = s.dx > 0 ? static_cast<int>(std::ceil(d.support / s.dx)) : 0;
  d.nx = s.dx > 0 ? static_cast<int>(std::lround(s.length / s.dx)) : 0;
  d.ny = s.dx > 0 ? static_cast<int>(std::lround(s.height / s.dx)) : 0;
  d.limits = dtLimits(s, d, s.expected_speed);
  return d;
}

}  // namespace rbcflow
