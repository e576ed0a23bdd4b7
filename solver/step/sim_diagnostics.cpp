// Global and per-cell diagnostics of the current state.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "solver/base/reduce.hpp"
#include "solver/model/membrane.hpp"

#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Diagnostics summed in fixed blocks so the result does not depend on the thread count.
GlobalDiagnostics Simulation::diagnostics() const {
  GlobalDiagnostics g;
  g.step = step_;
  g.t = t_;
  g.dt = last_dt_;
  g.binding = last_limit_;
  g.max_speed = vmax_;
  g.leaks = cells_.empty() ? 0 : leaks();
  const std::size_t nf = p_.n_fluid;
  g.kinetic_energy = blockSum(nf, [&](std::size_t i) {
    return 0.5 * p_.mass[i] * p_.v[i].squaredNorm();
  });
  g.flow_rate = blockSum(nf, [&](std::size_t i) {
    return p_.mass[i] / p_.rho[i] * p_.v[i].x();
  }) / spec_.length;
  for (std::size_t i = p_.n_membrane; i < nf; ++i)
    g.max_density_deviation =
        std::max(g.max_density_deviation, std::abs(p_.rho[i] / p_.rho0[i] - 1.0));
  return g;
}

// Per-cell diagnostics. DI is the x-extent over the y-extent of the membrane (paper Eq. 9); the
// inclination is the principal axis of the nodes' second moment. dp compares the mean plasma
// pressure in two windows, each kDpWindow long in x and as tall as the cell, just upstream and
// just downstream of the cell's x-extent.
std::vector<CellDiagnostics> Simulation::cellDiagnostics() const {
  constexpr double kDpWindow = 1e-6;  // [m], about five particle spacings at dx = 0.2 um
  std::vector<CellDiagnostics> out(cells_.size());
  std::vector<Vec2> lo(cells_.size()), hi(cells_.size());
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    const Cell& cell = cells_[c];
    const std::vector<Vec2> u = unwrappedNodes(cell);
    CellDiagnostics& d = out[c];
    Vec2 sum = Vec2::Zero(), vsum = Vec2::Zero();
    lo[c] = hi[c] = u[0];
    for (std::size_t k = 0; k < cell.count; ++k) {
      sum += u[k];
      vsum += p_.v[cell.first + k];
      lo[c] = lo[c].cwiseMin(u[k]);
      hi[c] = hi[c].cwiseMax(u[k]);
    }
    const Vec2 centre = sum / double(cell.count);
    d.velocity = vsum / double(cell.count);
    const Vec2 ext = hi[c] - lo[c];
    d.di = ext.y() > 0 ? ext.x() / ext.y() : 0;
    double sxx = 0, syy = 0, sxy = 0;
    for (const Vec2& x : u) {
      const Vec2 r = x - centre;
      sxx += r.x() * r.x();
      syy += r.y() * r.y();
      sxy += r.x() * r.y();
    }
    d.inclination = 0.5 * std::atan2(2 * sxy, sxx - syy) * 180.0 / std::numbers::pi;
    d.area_drift = ringArea(u.data(), u.size()) / cell.area0 - 1;
    d.perimeter_drift = ringPerimeter(u.data(), u.size()) / cell.perimeter0 - 1;
    d.energy = ringEnergy(u.data(), u.size(), cell.params);
    d.centroid = centre;
    box_.wrap(d.centroid);
    // Pressure difference across the cell, plasma only.
    double up = 0, down = 0;
    int n_up = 0, n_down = 0;
    for (std::size_t i = p_.n_membrane; i < p_.n_fluid; ++i) {
      if (p_.kind[i] != Kind::Plasma) continue;
      const Vec2 r = box_.separation(p_.x[i], centre);
      if (std::abs(r.y()) > 0.5 * ext.y()) continue;
      const double x = centre.x() + r.x();
      if (x < lo[c].x() && x >= lo[c].x() - kDpWindow) up += p_.p[i], ++n_up;
      if (x > hi[c].x() && x <= hi[c].x() + kDpWindow) down += p_.p[i], ++n_down;
    }
    d.dp = (n_up ? up / n_up : 0) - (n_down ? down / n_down : 0);
  }
  // Distance to the next cell downstream (+x, across the periodic boundary if there is one).
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    double best = HUGE_VAL;
    for (std::size_t o = 0; o < cells_.size(); ++o) {
      if (o == c) continue;
      double dxo = out[o].centroid.x() - out[c].centroid.x();
      if (box_.periodic[0] && dxo <= 0) dxo += spec_.length;
      if (dxo > 0) best = std::min(best, (Vec2(dxo, box_.separation(out[o].centroid, out[c].centroid).y())).norm());
    }
    out[c].next_distance = std::isfinite(best) ? best : 0;
  }
  return out;
}

std::size_t Simulation::leaks() const {
  std::size_t count = 0;
  std::vector<std::vector<Vec2>> rings;
  for (const Cell& c : cells_) rings.push_back(unwrappedNodes(c));
  for (std::size_t i = p_.n_membrane; i < p_.n_fluid; ++i) {
    std::int32_t in = -1;
    for (std::size_t c = 0; c < rings.size() && in < 0; ++c) {
      const Vec2& ref = rings[c][0];
      if (insidePolygon(rings[c], ref + box_.separation(p_.x[i], ref))) in = static_cast<std::int32_t>(c);
    }
    count += in != p_.cell[i] || insideWall(p_.x[i]);
  }
  return count;
}

}  // namespace rbcflow
