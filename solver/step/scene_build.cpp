// Building a scene: cells on their rest shapes, the fluid lattice, wall layers and masses.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>

#include "solver/model/eos.hpp"
#include "solver/model/membrane.hpp"
#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

// Cells: each rest shape (paper §2.1) rotated to its orientation and placed at its centre; the
// nodes are the membrane particles, cell after cell.
void Simulation::seedCells(std::vector<Vec2>& mx, std::vector<std::int32_t>& mcell) {
  for (std::size_t c = 0; c < spec_.cells.size(); ++c) {
    const CellSpec& cs = spec_.cells[c];
    Cell cell;
    cell.params = membraneParams(cs);
    const RestShape rs = restShape(cs.radius, cs.area_ratio, cell.params, std::size_t(cs.nodes));
    std::vector<Vec2> poly = placeRing(rs.nodes, cs.center, cs.orientation);
    cell.first = mx.size();
    cell.count = poly.size();
    cell.area0 = ringArea(poly.data(), poly.size());
    cell.perimeter0 = ringPerimeter(poly.data(), poly.size());
    for (Vec2 x : poly) {
      box_.wrap(x);
      mx.push_back(x);
      mcell.push_back(static_cast<std::int32_t>(c));
    }
    cells_.push_back(cell);
    cell_polygons_.push_back(std::move(poly));
  }
}

// Replicas (domain.lattice_seed > 0): each fluid particle moved from its lattice point by an
// amount uniform in [-1e-6, 1e-6] dx in x and in y, from SplitMix64 (Steele et al. 2014) seeded
// with the scene's seed, so that the perturbation is the same on every machine and far below
// the physics (the lattice error of model.md §6 is of order dx itself).
void Simulation::jitterLattice(std::vector<Vec2>& fx) const {
  if (spec_.lattice_seed == 0) return;
  std::uint64_t state = std::uint64_t(spec_.lattice_seed);
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  auto uniform = [&] { return double(next() >> 11) * 0x1p-53 * 2.0 - 1.0; };  // [-1, 1)
  const double a = 1e-6 * spec_.dx;
  for (Vec2& q : fx) {
    const double ux = uniform(), uy = uniform();
    q += a * Vec2(ux, uy);
    box_.wrap(q);
  }
}

// Membrane nodes first; then plasma and cytoplasm on the lattice (i+1/2, j+1/2) dx, without the
// lattice points closer than 0.9 r0 to a membrane node (so that no fluid particle starts inside
// the repulsion range); then wall layers that continue the lattice behind each wall, so that the
// wall surface lies exactly half a spacing from the first fluid row.
void Simulation::seed() {
  const double dx = spec_.dx;
  const int nx = d_.nx, ny = d_.ny, nl = d_.wall_layers;
  const bool wall_x = !box_.periodic[0], wall_y = !box_.periodic[1];

  std::vector<Vec2> mx;
  std::vector<std::int32_t> mcell;
  seedCells(mx, mcell);

  // Lattice fluid: inside a cell it is that cell's cytoplasm, outside it is plasma.
  std::vector<Vec2> fx;
  std::vector<std::int32_t> fcell;
  const double keep_out2 = 0.81 * repulsion_r0_ * repulsion_r0_;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Vec2 q((i + 0.5) * dx, (j + 0.5) * dx);
      // Under a constriction the lattice points behind the raised surface are wall, every
      // point in front of it fluid, so that no row is left empty next to a sloping wall.
      const double rise = wallRise(q.x());
      if (rise > 0 && (q.y() <= rise || q.y() >= spec_.height - rise)) continue;
      bool near = false;
      for (const Vec2& m : mx) near |= box_.separation(q, m).squaredNorm() < keep_out2;
      if (near) continue;
      std::int32_t in = -1;
      for (std::size_t c = 0; c < cells_.size() && in < 0; ++c) {
        const Vec2 centre = spec_.cells[c].center;
        if (insidePolygon(cell_polygons_[c], centre + box_.separation(q, centre)))
          in = static_cast<std::int32_t>(c);
      }
      fx.push_back(q);
      fcell.push_back(in);
    }
  jitterLattice(fx);

  std::vector<Vec2> wx;
  std::vector<std::uint8_t> wside;
  std::vector<double> wdepth;
  // Bottom and top walls (they also own the corners of a closed box).
  // Under a constriction the wall particles are the lattice points just behind the raised
  // surface, one layer more where it slopes, so that the support stays covered.
  if (wall_y) {
    const int i0 = wall_x ? -nl : 0, i1 = wall_x ? nx + nl : nx;
    for (int i = i0; i < i1; ++i) {
      const double x = (i + 0.5) * dx, rise = wallRise(x);
      const int layers = rise > 0 ? nl + 1 : nl;
      const int j0 = static_cast<int>(std::floor(rise / dx - 0.5 + 1e-9));  // highest row below
      for (int k = 0; k < layers; ++k) {
        const Vec2 b(x, (j0 - k + 0.5) * dx), t(x, spec_.height - (j0 - k + 0.5) * dx);
        wx.push_back(b);
        wside.push_back(kBottom);
        wdepth.push_back(-signedWallDistance(spec_, b, kBottom));
        wx.push_back(t);
        wside.push_back(kTop);
        wdepth.push_back(-signedWallDistance(spec_, t, kTop));
      }
    }
  }
  // Left and right walls.
  if (wall_x) {
    for (int k = 0; k < nl; ++k)
      for (int j = 0; j < ny; ++j) {
        wx.emplace_back(-(k + 0.5) * dx, (j + 0.5) * dx);
        wside.push_back(kLeft);
        wdepth.push_back((k + 0.5) * dx);
        wx.emplace_back(spec_.length + (k + 0.5) * dx, (j + 0.5) * dx);
        wside.push_back(kRight);
        wdepth.push_back((k + 0.5) * dx);
      }
  }

  // Fill the arrays. Masses are set from the initial number density below (normaliseMasses).
  const std::size_t nm = mx.size(), nf = nm + fx.size(), n = nf + wx.size();
  p_.resize(n);
  p_.n_membrane = nm;
  p_.n_fluid = nf;
  auto setPhase = [&](std::size_t i, Kind k, const PhaseSpec& ph) {
    p_.kind[i] = k;
    p_.rho0[i] = p_.rho[i] = ph.density;
    p_.mu[i] = ph.viscosity;
    p_.eos_b[i] = taitStiffness(ph.density, d_.c0);
  };
  for (std::size_t i = 0; i < nm; ++i) {
    p_.x[i] = mx[i];
    p_.cell[i] = mcell[i];
    setPhase(i, Kind::Membrane, spec_.membrane);
  }
  for (std::size_t i = nm; i < nf; ++i) {
    p_.x[i] = fx[i - nm];
    p_.cell[i] = fcell[i - nm];
    if (p_.cell[i] >= 0) setPhase(i, Kind::Cytoplasm, spec_.cytoplasm);
    else setPhase(i, Kind::Plasma, spec_.plasma);
  }
  for (std::size_t i = nf; i < n; ++i) {
    p_.x[i] = wx[i - nf];
    setPhase(i, Kind::Wall, spec_.plasma);
    p_.v[i] = wall_velocity_[wside[i - nf]];
  }
  p_.wall_side = std::move(wside);
  p_.wall_depth = std::move(wdepth);
}

// Masses from the initial number density, m_i = rho0_i / sum_j W_ij, so that every particle starts
// at exactly its rest density and zero pressure, also next to membranes where the lattice is cut.
// Wall particles take the perfect-lattice value. The fluid sums are the density stage's own
// (sum_w_), so that its single-precision rounding cancels at t = 0.
void Simulation::normaliseMasses() {
  const double dx = spec_.dx;
  double sigma = 0;
  const int reach = static_cast<int>(std::ceil(d_.support / dx)) + 1;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b) sigma += kernel_.w(dx * std::hypot(a, b));
  densityStage();
  for (std::size_t i = 0; i < p_.size(); ++i)
    p_.mass[i] = p_.rho0[i] / (i < p_.n_fluid ? sum_w_[i] : sigma);
}

}  // namespace rbcflow
