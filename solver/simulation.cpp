#include "solver/simulation.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <tuple>
#include <numbers>
#include <sstream>
#include <type_traits>

#include "solver/eos.hpp"
#include "solver/reduce.hpp"
#include "solver/scene_params.hpp"

namespace rbcflow {

namespace {

enum Side : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };
enum StageId : int {
  kKickDrift, kNeighbors, kDensity, kWallPressure, kForces, kMembrane, kRepulsion, kKick, kHealth
};

// Times one stage into its StageTime slot.
class StageTimer {
 public:
  explicit StageTimer(StageTime& s) : s_(s), t0_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    s_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    ++s_.calls;
  }

 private:
  StageTime& s_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace

std::string Failure::message() const {
  std::ostringstream o;
  o << reason << ": " << kindName(kind) << " particle " << index << " at (" << x.x() << ", "
    << x.y() << ") m, step " << step << ", t = " << t << " s; largest force term " << largest_term
    << " (" << largest_term_value << " m/s^2)";
  if (!remedy.empty()) o << "; try: " << remedy;
  return o.str();
}

Simulation::Simulation(const SceneSpec& spec)
    : spec_(spec), d_(derive(spec)), kernel_(d_.h) {
  stages_ = {{"kick_drift"}, {"neighbors"}, {"density"},   {"wall_pressure"}, {"forces"},
             {"membrane"},   {"repulsion"}, {"kick"},      {"health"}};
  box_.size = Vec2(spec.length, spec.height);
  box_.periodic[0] = spec.left.type == SideType::Periodic;
  box_.periodic[1] = spec.bottom.type == SideType::Periodic;
  wall_velocity_ = {spec.left.velocity, spec.right.velocity, spec.bottom.velocity,
                    spec.top.velocity};
  eta2_ = 0.01 * d_.h * d_.h;
  skin_ = spec.neighbor_skin * spec.dx;
  repulsion_d_ = spec.repulsion_strength > 0 ? spec.repulsion_strength
                                             : spec.expected_speed * spec.expected_speed;
  repulsion_r0_ = spec.repulsion_range > 0 ? spec.repulsion_range : spec.dx;
  seed();
  v_eval_ = p_.v;
  nl_.build(p_.x, p_.n_fluid, box_, d_.support + skin_);
  normaliseMasses();
  computeForces();
  last_dt_ = nextDt();
  last_limit_ = nextDtLimit();
  saveGood();
}

namespace {
// Point-in-polygon by the crossing rule.
bool insidePolygon(const std::vector<Vec2>& poly, const Vec2& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}
}  // namespace

// Cells: each rest shape (paper §2.1) rotated to its orientation and placed at its centre; the
// nodes are the membrane particles, cell after cell.
void Simulation::seedCells(std::vector<Vec2>& mx, std::vector<std::int32_t>& mcell) {
  for (std::size_t c = 0; c < spec_.cells.size(); ++c) {
    const CellSpec& cs = spec_.cells[c];
    Cell cell;
    cell.params = {cs.k_l, cs.k_b, cs.k_s, 2 * std::numbers::pi * cs.radius / cs.nodes,
                   cs.area_ratio * std::numbers::pi * cs.radius * cs.radius};
    const RestShape rs = restShape(cs.radius, cs.area_ratio, cell.params, std::size_t(cs.nodes));
    const double phi = cs.orientation * std::numbers::pi / 180.0;
    const Eigen::Rotation2D<double> rot(phi);
    std::vector<Vec2> poly;
    for (const Vec2& node : rs.nodes) poly.push_back(cs.center + rot * node);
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
        wdepth.push_back(-signedWallDistance(b, kBottom));
        wx.push_back(t);
        wside.push_back(kTop);
        wdepth.push_back(-signedWallDistance(t, kTop));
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
    p_.eos_b[i] = ph.density * d_.c0 * d_.c0 / 7.0;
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
// Wall particles take the perfect-lattice value. The fluid sums take the density stage's kernel
// terms in its order, so that its single-precision rounding cancels at t = 0.
void Simulation::normaliseMasses() {
  const double dx = spec_.dx;
  double sigma = 0;
  const int reach = static_cast<int>(std::ceil(d_.support / dx)) + 1;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b) sigma += kernel_.w(dx * std::hypot(a, b));
  const double ih2 = kernel_.inv_h * kernel_.inv_h;
  const float e2 = static_cast<float>(eta2_ * ih2);
  for (std::size_t i = 0; i < p_.size(); ++i) {
    double sum = sigma;
    if (i < p_.n_fluid) {
      double sum_w = 2.0 / 3.0;  // w(0): i itself
      for (std::uint32_t k = nl_.begin(i); k < nl_.end(i); ++k) {
        const double r2 = box_.separation(p_.x[i], p_.x[nl_.nbr()[k]]).squaredNorm();
        float w, f, g;
        cubicSplineTerms(static_cast<float>(r2 * ih2), e2, w, f, g);
        sum_w += w;
      }
      sum = kernel_.sigma * sum_w;
    }
    p_.mass[i] = p_.rho0[i] / sum;
  }
}

double Simulation::nextDt() const {
  if (spec_.dt > 0) return spec_.dt;
  return dtLimits(spec_, d_, vmax_).smallest();
}

DtLimit Simulation::nextDtLimit() const {
  if (spec_.dt > 0) return DtLimit::Fixed;
  return dtLimits(spec_, d_, vmax_).binding();
}

DynamicState Simulation::dynamicState() const {
  DynamicState s;
  copyState(s);
  return s;
}

// Assignments into `s` reuse its storage (saveGood() runs every few steps).
void Simulation::copyState(DynamicState& s) const {
  s.step = step_;
  s.t = t_;
  s.last_dt = last_dt_;
  s.last_limit = last_limit_;
  s.vmax = vmax_;
  s.x = p_.x;
  s.v = p_.v;
  s.a = p_.a;
  s.v_eval = v_eval_;
  s.rho = p_.rho;
  s.p = p_.p;
  s.kappa = p_.kappa;
  s.x_at_build = nl_.builtAt();
  s.cell_energy.clear();
  for (const Cell& c : cells_) s.cell_energy.push_back(c.energy);
}

// The lists are rebuilt from the positions of their last build, so they are the lists the
// uninterrupted run holds; forces are not recomputed (a(n) is part of the state).
void Simulation::restore(const DynamicState& s) {
  const std::size_t n = p_.size();
  auto fits = [&](std::size_t size, std::size_t want, const char* name) {
    if (size != want)
      throw std::invalid_argument(std::string(name) + " has " + std::to_string(size) +
                                  " entries, the scene has " + std::to_string(want));
  };
  fits(s.x.size(), n, "position");
  fits(s.v.size(), n, "velocity");
  fits(s.a.size(), n, "acceleration");
  fits(s.v_eval.size(), n, "v_eval");
  fits(s.rho.size(), n, "density");
  fits(s.p.size(), n, "pressure");
  fits(s.kappa.size(), n, "kappa");
  fits(s.x_at_build.size(), n, "x_at_build");
  fits(s.cell_energy.size(), cells_.size(), "cell_energy");
  step_ = s.step;
  t_ = s.t;
  last_dt_ = s.last_dt;
  last_limit_ = s.last_limit;
  vmax_ = s.vmax;
  p_.x = s.x;
  p_.v = s.v;
  p_.a = s.a;
  v_eval_ = s.v_eval;
  p_.rho = s.rho;
  p_.p = s.p;
  p_.kappa = s.kappa;
  for (std::size_t c = 0; c < cells_.size(); ++c) cells_[c].energy = s.cell_energy[c];
  nl_.build(s.x_at_build, p_.n_fluid, box_, d_.support + skin_);
  // The shifting gradient is a function of the positions alone: recompute it (with the density,
  // which comes out bitwise as saved) rather than store it. So is the transport velocity's
  // background acceleration (of the positions and densities): the force stage recomputes it, and
  // the saved a(n) is put back.
  densityStage();
  if (spec_.transport_velocity > 0) {
    forceStage();
    p_.a = s.a;
  }
  failure_.reset();
  saveGood();
}

void Simulation::refresh() {
  v_eval_ = p_.v;
  nl_.build(p_.x, p_.n_fluid, box_, d_.support + skin_);
  computeForces();
}

void Simulation::applyLiveParameters(const SceneSpec& s) {
  // Refuse a change that is not live (the table's edit policy), before touching anything.
  const SceneDiff diff = sceneDiff(spec_, s);
  if (const SceneChange* c = diff.firstAtLeast(EditPolicy::Rebuild))
    throw std::invalid_argument(c->key + " is not live-editable (its edit policy is " +
                                editPolicyName(c->edit) + ")");
  // The scene and everything derived from it (c0 depends on the viscosities and the drive).
  spec_ = s;
  d_ = derive(spec_);
  // Per-particle constants of each phase; walls carry the plasma's (see seed()).
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const PhaseSpec& ph = p_.kind[i] == Kind::Membrane    ? spec_.membrane
                          : p_.kind[i] == Kind::Cytoplasm ? spec_.cytoplasm
                                                          : spec_.plasma;
    p_.mu[i] = ph.viscosity;
    p_.eos_b[i] = ph.density * d_.c0 * d_.c0 / 7.0;
  }
  // Ring stiffnesses; rest length and target area follow the geometry, which is unchanged.
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    cells_[c].params.k_l = spec_.cells[c].k_l;
    cells_[c].params.k_b = spec_.cells[c].k_b;
    cells_[c].params.k_s = spec_.cells[c].k_s;
  }
  // a(n), pressures and cell energies with the new values, from the same positions and v_eval.
  computeForces();
}

std::size_t Simulation::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  const Particles& p = p_;
  const DynamicState& g = last_good_;
  return bytes(p.x) + bytes(p.v) + bytes(p.a) + bytes(p.rho) + bytes(p.p) + bytes(p.kappa) +
         bytes(p.kind) + bytes(p.mass) + bytes(p.rho0) + bytes(p.mu) + bytes(p.eos_b) +
         bytes(p.wall_side) + bytes(p.wall_depth) + bytes(pair_f_) + bytes(pair_g_) + bytes(src_) +
         bytes(grad_c_) + bytes(v_eval_) + bytes(g.x) + bytes(g.v) + bytes(g.a) +
         bytes(g.v_eval) + bytes(g.rho) + bytes(g.p) + bytes(g.kappa) + bytes(g.x_at_build) +
         nl_.memoryBytes();
}

void Simulation::resetStageTimes() {
  for (auto& s : stages_) s.seconds = 0, s.calls = 0;
}

void Simulation::computeForces() {
  {
    StageTimer tm(stages_[kNeighbors]);
    if (nl_.needsRebuild(p_.x, box_, skin_)) nl_.build(p_.x, p_.n_fluid, box_, d_.support + skin_);
  }
  {
    StageTimer tm(stages_[kDensity]);
    densityStage();
  }
  {
    StageTimer tm(stages_[kWallPressure]);
    wallPressureStage();
  }
  {
    StageTimer tm(stages_[kForces]);
    forceStage();
  }
  // Only what the scene needs: ring forces with cells, repulsion with cells or an inlet band.
  if (!cells_.empty()) {
    StageTimer tm(stages_[kMembrane]);
    membraneStage();
  }
  if (!cells_.empty() || spec_.drive_mode == DriveMode::InletBand) {
    StageTimer tm(stages_[kRepulsion]);
    repulsionStage();
  }
}

// Membrane positions of one cell made continuous across periodic boundaries (node 0 as it is).
std::vector<Vec2> Simulation::unwrappedNodes(const Cell& c) const {
  std::vector<Vec2> u(c.count);
  u[0] = p_.x[c.first];
  for (std::size_t k = 1; k < c.count; ++k)
    u[k] = u[k - 1] + box_.separation(p_.x[c.first + k], p_.x[c.first + k - 1]);
  return u;
}

// Ring forces of every cell (paper Eqs. 1-4) as accelerations F/m of its nodes. A bending angle
// approaching pi, where tan^2(theta/2) diverges, stops the run as a failure of that cell.
void Simulation::membraneStage() {
  std::vector<MembraneForces> result(cells_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < cells_.size(); ++c) {
    Cell& cell = cells_[c];
    const std::vector<Vec2> u = unwrappedNodes(cell);
    std::vector<Vec2> f(cell.count, Vec2::Zero());
    result[c] = ringForces(u.data(), cell.count, cell.params, f.data());
    cell.energy = result[c].energy;
    for (std::size_t k = 0; k < cell.count; ++k) p_.a[cell.first + k] += f[k] / p_.mass[cell.first + k];
  }
  for (std::size_t c = 0; c < cells_.size() && !failure_; ++c)
    if (result[c].min_one_plus_cos < kMinOnePlusCos) {
      const std::size_t i = cells_[c].first + result[c].sharpest_node;
      failure_ = describe(i, "bending angle approaching pi (tan^2(theta/2) diverges) in cell " +
                                 std::to_string(c) + " at node " +
                                 std::to_string(result[c].sharpest_node));
    }
}

// Lennard-Jones repulsion per unit mass (paper Eq. 8):
//   F_ij = D [(r0/r)^12 - (r0/r)^4] r_ij / r^2 for r < r0,
// between fluid and membrane particles, between membranes of different cells, and between
// membranes and walls, and between fluid and walls. Membrane nodes come first in every (sorted)
// neighbour list and walls last, so a fluid particle only looks at the two ends of its list.
void Simulation::repulsionStage() {
  const std::size_t nm = p_.n_membrane, nf = p_.n_fluid;
  const double r02 = repulsion_r0_ * repulsion_r0_, dd = repulsion_d_;
  const auto& nbr = nl_.nbr();
  auto lj = [&](std::size_t i, std::uint32_t j) -> Vec2 {
    const Vec2 d = box_.separation(p_.x[i], p_.x[j]);
    const double r2 = d.squaredNorm();
    if (r2 >= r02 || r2 <= 0) return Vec2::Zero();
    const double s2 = r02 / r2, s4 = s2 * s2, s12 = s4 * s4 * s4;
    return (dd * (s12 - s4) / r2) * d;
  };
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < nf; ++i) {
    Vec2 acc = Vec2::Zero();
    if (i < nm) {
      // A membrane node: every neighbour except the nodes of its own ring.
      for (std::uint32_t k = nl_.begin(i); k < nl_.end(i); ++k) {
        const std::uint32_t j = nbr[k];
        if (j < nm && p_.cell[j] == p_.cell[i]) continue;
        acc += lj(i, j);
      }
    } else {
      // Plasma and cytoplasm: the membrane nodes at the head of the list, and the wall particles
      // at its tail (fluid-wall repulsion is our addition: it keeps a strongly driven fluid from
      // entering the wall, which the leak counter demands; it is zero at the initial spacing).
      for (std::uint32_t k = nl_.begin(i); k < nl_.end(i) && nbr[k] < nm; ++k) acc += lj(i, nbr[k]);
      for (std::uint32_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) acc += lj(i, nbr[k]);
    }
    p_.a[i] += acc;
  }
}

// Number-density summation rho_i = m_i sum_j W_ij (Hu & Adams form; includes i itself and the
// walls), the Tait pressure, and the normalisation kappa_i of the Morris viscous sum:
// kappa_i = -2 / tr(sum_j V_j G_ij r_ij r_ij), which is 1 on a continuum and removes the
// lattice error of model.md §6. V_j is taken as V_i = 1/sigma_i. Also the concentration
// gradient grad C_i = dx^2 sum_j grad_i W_ij of the particle shifting (docs/model.md), over every
// neighbour: zero on a full lattice, pointing towards crowded neighbours. It is kept only where
// the lattice rows must merge and split, across a stenosis' constriction and a support either
// side of it, and not within two supports of a cell's bounding box: next to a membrane the gap
// the repulsion keeps open is part of the equilibrium, and shifting the fluid that sees it
// pushes that fluid into the membrane.
void Simulation::densityStage() {
  constexpr std::size_t B = NeighborList::kBlock;
  const std::size_t nf = p_.n_fluid;
  const double ih2 = kernel_.inv_h * kernel_.inv_h;
  const float e2 = static_cast<float>(eta2_ * ih2);
  const bool correct = spec_.viscous_correction;
  const std::uint32_t* nbr = nl_.nbr().data();
  const std::uint32_t* bp = nl_.blockPairs().data();
  const double* X = p_.x.data()->data();
  // The kernel factors of every fluid pair are kept for the force stage (same positions), in
  // single precision like the kernel terms themselves (cubicSplineTerms).
  if (pair_f_.size() != nl_.blockPairs().size()) {
    pair_f_ = std::vector<float>(nl_.blockPairs().size());  // exact size, see NeighborList
    pair_g_ = std::vector<float>(nl_.blockPairs().size());
  }
  float* PF = pair_f_.data();
  float* PG = pair_g_.data();
  grad_c_.resize(nf);
  const double gc_scale = kernel_.sigma * ih2 * spec_.dx * spec_.dx;
  const double shift_reach = spec_.stenosis_throat > 0 && spec_.particle_shifting > 0
                                 ? 0.5 * spec_.stenosis_length + d_.support
                                 : -1.0;
  // Bounding boxes of the cells (unwrapped around their first node), widened by two supports.
  std::vector<std::pair<Vec2, Vec2>> cell_boxes;
  if (shift_reach > 0)
    for (const Cell& c : cells_) {
      const std::vector<Vec2> u = unwrappedNodes(c);
      Vec2 lo = u[0], hi = u[0];
      for (const Vec2& q : u) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
      const Vec2 margin = Vec2::Constant(2 * d_.support);
      cell_boxes.emplace_back(lo - margin, hi + margin);
    }
  auto nearCell = [&](const Vec2& x) {
    for (const auto& [lo, hi] : cell_boxes) {
      const Vec2 q = lo + box_.separation(x, lo);
      if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) return true;
    }
    return false;
  };
  const MinImage mi(box_);
  // The shifting sums are compiled in only for a scene that shifts (kShift), so that straight
  // channels pay nothing for them.
  auto blocks = [&](auto shift_tag) {
    constexpr bool kShift = decltype(shift_tag)::value;
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < nl_.blocks(); ++b) {
      // Fluid neighbours, vectorised across the particles of the block; w(0) = 2/3 is i itself.
      // gcx, gcy: the shifting gradient's sum.
      alignas(64) double xi[B], yi[B], sum_w[B], sum_gr2[B];
      alignas(64) double gcx[B] = {}, gcy[B] = {};
      for (std::size_t l = 0; l < B; ++l) {
        const std::size_t i = std::min(b * B + l, nf - 1);
        xi[l] = X[2 * i];
        yi[l] = X[2 * i + 1];
        sum_w[l] = 2.0 / 3.0;
        sum_gr2[l] = 0;
      }
      const std::size_t base = nl_.blockBegin(b), rows = nl_.blockLength(b);
      for (std::size_t r = 0; r < rows; ++r) {
#pragma omp simd
        for (std::size_t l = 0; l < B; ++l) {
          const std::size_t k = base + r * B + l;
          const std::uint32_t j = bp[k];
          const double dx = mi.x(xi[l] - X[2 * j]), dy = mi.y(yi[l] - X[2 * j + 1]);
          const double r2 = dx * dx + dy * dy;
          float w, f, g;
          cubicSplineTerms(static_cast<float>(r2 * ih2), e2, w, f, g);
          PF[k] = f;
          PG[k] = g;
          // Padding rows list i itself; a product, since GCC does not vectorise a select here.
          sum_w[l] += w * (r2 > 0 ? 1.0f : 0.0f);
          sum_gr2[l] += g * r2;
          if constexpr (kShift) {
            gcx[l] += f * dx;
            gcy[l] += f * dy;
          }
        }
      }
      for (std::size_t l = 0; l < B && b * B + l < nf; ++l) {
        const std::size_t i = b * B + l;
        // Wall neighbours.
        for (std::size_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) {
          const std::uint32_t j = nbr[k];
          const double dx = mi.x(xi[l] - X[2 * j]), dy = mi.y(yi[l] - X[2 * j + 1]);
          const double r2 = dx * dx + dy * dy;
          float w, f, g;
          cubicSplineTerms(static_cast<float>(r2 * ih2), e2, w, f, g);
          sum_w[l] += w;
          sum_gr2[l] += g * r2;
          if constexpr (kShift) {
            gcx[l] += f * dx;
            gcy[l] += f * dy;
          }
        }
        const double u = mi.x(xi[l] - spec_.stenosis_center);
        const bool shifted = kShift && std::abs(u) < shift_reach && !nearCell(p_.x[i]);
        grad_c_[i] = shifted ? Vec2(gc_scale * gcx[l], gc_scale * gcy[l]) : Vec2::Zero();
        const double sw = kernel_.sigma * sum_w[l], sg = kernel_.sigma * ih2 * sum_gr2[l];
        p_.rho[i] = p_.mass[i] * sw;
        p_.kappa[i] = correct && sg < 0 ? -2.0 * sw / sg : 1.0;
        p_.p[i] = taitPressure(p_.rho[i], p_.rho0[i], p_.eos_b[i]);
      }
    }
  };
  if (shift_reach > 0) blocks(std::true_type{});
  else blocks(std::false_type{});
}

// Wall pressure as the kernel-weighted average of the neighbouring fluid pressure (Adami et al.
// 2012 without the hydrostatic term: our body forces drive the flow, they are not balanced by a
// pressure gradient). The wall density follows from the inverse Tait law.
void Simulation::wallPressureStage() {
  const std::size_t nf = p_.n_fluid, n = p_.size();
  const double s2 = d_.support * d_.support;
  const auto& nbr = nl_.nbr();
#pragma omp parallel for schedule(static)
  for (std::size_t i = nf; i < n; ++i) {
    const Vec2 xi = p_.x[i];
    double sum_w = 0, sum_pw = 0;
    for (std::uint32_t k = nl_.begin(i); k < nl_.end(i); ++k) {
      const std::uint32_t j = nbr[k];
      const double r2 = box_.separation(xi, p_.x[j]).squaredNorm();
      if (r2 >= s2) continue;
      const double w = kernel_.w(std::sqrt(r2));
      sum_w += w;
      sum_pw += p_.p[j] * w;
    }
    p_.p[i] = sum_w > 0 ? sum_pw / sum_w : 0.0;
    p_.rho[i] = taitDensity(p_.p[i], p_.rho0[i], p_.eos_b[i]);
  }
}

// Distance of particle i from the surface of wall `side`, floored at half a spacing (where the
// first fluid row starts) so the extrapolated wall velocity stays bounded.
double Simulation::wallDistance(std::size_t i, int side) const {
  return std::max(signedWallDistance(p_.x[i], side), 0.5 * spec_.dx);
}

// The constriction of the scene's walls at x (derived.hpp).
double Simulation::wallRise(double x) const { return rbcflow::wallRise(spec_, x); }

// Distance of a point in front of wall `side` from its surface (negative behind it). For a
// constricted wall the vertical gap is scaled by the cosine of the wall's slope.
double Simulation::signedWallDistance(const Vec2& x, int side) const {
  switch (side) {
    case kLeft: return x.x();
    case kRight: return spec_.length - x.x();
    default: break;
  }
  const double rise = wallRise(x.x());
  const double gap = side == kBottom ? x.y() - rise : spec_.height - rise - x.y();
  if (spec_.stenosis_throat <= 0) return gap;
  const double e = 1e-3 * spec_.dx;
  const double slope = (wallRise(x.x() + e) - wallRise(x.x() - e)) / (2 * e);
  return gap / std::sqrt(1 + slope * slope);
}

// True when x is more than half a spacing inside a wall (past the first wall layer).
bool Simulation::insideWall(const Vec2& x) const {
  const double tol = -0.5 * spec_.dx;
  if (!box_.periodic[0] && (signedWallDistance(x, kLeft) < tol || signedWallDistance(x, kRight) < tol))
    return true;
  return !box_.periodic[1] &&
         (signedWallDistance(x, kBottom) < tol || signedWallDistance(x, kTop) < tol);
}

// Momentum (paper Eq. 5, corrected as in model.md §2):
//   dv_i/dt = - sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij
//             + sum_j m_j (mu_i + mu_j) G_ij kappa_ij / (rho_i rho_j) v_ij + f_i,
// G_ij = r_ij . grad_i W_ij / (r_ij^2 + eta^2), kappa_ij = (kappa_i + kappa_j)/2. The pressure
// term takes the Thomas & Couchman gradient (CubicSpline2D::pressureGradFactor) against the
// pairing instability; the viscous term the kernel's own. A wall neighbour j takes the velocity
// extrapolated through the wall surface (Morris et al. 1997): v_j = v_w - (d_j / d_i)(v_i - v_w),
// which makes the wall no-slip at its surface to second order.
inline PairAccel Simulation::pairAccel(std::size_t i, std::uint32_t j, const Vec2& d, double r2) const {
  const std::size_t nf = p_.n_fluid;
  const double r = std::sqrt(r2), f = kernel_.pressureGradFactor(r);
  const double rhoi = p_.rho[i], rhoj = p_.rho[j], mj = p_.mass[j];
  const Vec2& vi = v_eval_[i];
  PairAccel out;
  // Symmetric pressure term.
  out.pressure = -mj * (p_.p[i] / (rhoi * rhoi) + p_.p[j] / (rhoj * rhoj)) * f * d;
  // Morris viscous term, with the mirrored velocity for wall neighbours.
  Vec2 vj;
  double muj, kappa;
  if (j < nf) {
    vj = v_eval_[j];
    muj = p_.mu[j];
    kappa = 0.5 * (p_.kappa[i] + p_.kappa[j]);
  } else {
    const std::size_t w = j - nf;
    const int side = p_.wall_side[w];
    const Vec2& vw = wall_velocity_[side];
    // The mirror ratio d_j / d_i is capped at 3, its largest value on a flat wall (d_i = dx/2,
    // d_j = 3dx/2): deeper layers under a sloping wall would otherwise multiply the viscous
    // coupling and break the explicit viscous time-step limit.
    const double ratio = std::min(p_.wall_depth[w] / wallDistance(i, side), 3.0);
    vj = vw - ratio * (vi - vw);
    muj = p_.mu[i];
    kappa = p_.kappa[i];
  }
  const double g = r2 * kernel_.gradFactor(r) / (r2 + eta2_);
  out.viscous = (mj * (p_.mu[i] + muj) * g * kappa / (rhoi * rhoj)) * (vi - vj);
  return out;
}

void Simulation::forceStage() {
  const std::size_t nf = p_.n_fluid, n = p_.size();
  const double ih2 = kernel_.inv_h * kernel_.inv_h, fscale = kernel_.sigma * ih2;
  const double s2 = d_.support * d_.support, e2 = eta2_ * ih2;
  // Drive (model.md §4): the uniform body force on all plasma, or the inlet pressure as a body
  // force on the plasma in the band x < band_width.
  const Vec2 body = driveForce(spec_);
  const bool band = spec_.drive_mode == DriveMode::InletBand;

  // What the pair terms read of a neighbour, one record per particle (a neighbour's fields then
  // share one address): position, velocity, mass, p/rho^2, volume m/rho, viscosity, kappa.
  src_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    src_[i] = {p_.x[i].x(), p_.x[i].y(), v_eval_[i].x(), v_eval_[i].y(), p_.mass[i],
               p_.p[i] / (p_.rho[i] * p_.rho[i]), p_.mass[i] / p_.rho[i], p_.mu[i], p_.kappa[i]};

  constexpr std::size_t B = NeighborList::kBlock;
  const std::uint32_t* nbr = nl_.nbr().data();
  const std::uint32_t* bp = nl_.blockPairs().data();
  const PairSource* S = src_.data();
  const float *PF = pair_f_.data(), *PG = pair_g_.data();
  const MinImage mi(box_);
  // Transport velocity (Adami et al. 2013, docs/model.md): the background-pressure acceleration
  //   a_b,i = -(p_b / m_i) sum_j (V_i^2 + V_j^2) grad_i W_ij,  p_b = transport_velocity rho0 c0^2,
  // with the pressure term's gradient; it moves plasma and cytoplasm in the drift, not their
  // momentum. Its sums are compiled in only for a scene that uses it (kTransport).
  const double pb_factor = 7.0 * spec_.transport_velocity;  // rho0 c0^2 = 7 B (Tait, gamma 7)
  auto blocks = [&](auto transport_tag) {
    constexpr bool kTransport = decltype(transport_tag)::value;
#pragma omp parallel for schedule(static)
    for (std::size_t b = 0; b < nl_.blocks(); ++b) {
      // Fluid neighbours, vectorised across the particles of the block, with the kernel factors
      // of the density stage. bgx, bgy: the background-pressure sum.
      alignas(64) double xi[B], yi[B], vxi[B], vyi[B], pri[B], mui[B], ki[B], v2i[B];
      alignas(64) double apx[B] = {}, apy[B] = {}, avx[B] = {}, avy[B] = {};
      alignas(64) double bgx[B] = {}, bgy[B] = {};
      for (std::size_t l = 0; l < B; ++l) {
        const PairSource& si = S[std::min(b * B + l, nf - 1)];
        xi[l] = si.x;
        yi[l] = si.y;
        vxi[l] = si.vx;
        vyi[l] = si.vy;
        pri[l] = si.pr;
        mui[l] = si.mu;
        ki[l] = si.kappa;
        v2i[l] = si.vol * si.vol;
      }
      const std::size_t base = nl_.blockBegin(b), rows = nl_.blockLength(b);
      for (std::size_t r = 0; r < rows; ++r) {
#pragma omp simd
        for (std::size_t l = 0; l < B; ++l) {
          const std::size_t k = base + r * B + l;
          const PairSource& sj = S[bp[k]];
          const double dx = mi.x(xi[l] - sj.x), dy = mi.y(yi[l] - sj.y);
          // Symmetric pressure term.
          const double cp = sj.mass * (pri[l] + sj.pr) * PF[k];
          apx[l] -= cp * dx;
          apy[l] -= cp * dy;
          // Morris viscous term with the symmetric normalisation (kappa_i + kappa_j) / 2.
          const double cv = sj.vol * (mui[l] + sj.mu) * 0.5 * (ki[l] + sj.kappa) * PG[k];
          avx[l] += cv * (vxi[l] - sj.vx);
          avy[l] += cv * (vyi[l] - sj.vy);
          if constexpr (kTransport) {
            const double cb = (v2i[l] + sj.vol * sj.vol) * PF[k];
            bgx[l] += cb * dx;
            bgy[l] += cb * dy;
          }
        }
      }
      for (std::size_t l = 0; l < B && b * B + l < nf; ++l) {
        const std::size_t i = b * B + l;
        // Wall neighbours, into the same sums: pairAccel's mirrored velocity, with i's own
        // viscosity and normalisation for the wall. The mirror distance d_i is per side.
        int side_i = -1;
        double inv_di = 0;
        for (std::size_t k = nl_.wallBegin(i); k < nl_.end(i); ++k) {
          const std::uint32_t j = nbr[k];
          const PairSource& sj = S[j];
          const double dx = mi.x(xi[l] - sj.x), dy = mi.y(yi[l] - sj.y);
          const double r2 = dx * dx + dy * dy;
          if (r2 >= s2) continue;
          double w, f, g;
          cubicSplineTerms(r2 * ih2, e2, w, f, g);
          const std::size_t wi = j - nf;
          const int side = p_.wall_side[wi];
          if (side != side_i) {
            side_i = side;
            inv_di = 1.0 / wallDistance(i, side);
          }
          const double ratio = std::min(p_.wall_depth[wi] * inv_di, 3.0);
          const Vec2& vw = wall_velocity_[side];
          const double cp = sj.mass * (pri[l] + sj.pr) * f;
          apx[l] -= cp * dx;
          apy[l] -= cp * dy;
          // v_i - v_j = (1 + ratio) (v_i - v_w).
          const double cv = sj.vol * 2.0 * mui[l] * ki[l] * g * (1.0 + ratio);
          avx[l] += cv * (vxi[l] - vw.x());
          avy[l] += cv * (vyi[l] - vw.y());
          if constexpr (kTransport) {
            const double cb = (v2i[l] + sj.vol * sj.vol) * f;
            bgx[l] += cb * dx;
            bgy[l] += cb * dy;
          }
        }
        Vec2 acc = fscale * Vec2(apx[l], apy[l]) + (fscale / p_.rho[i]) * Vec2(avx[l], avy[l]);
        const Vec2 bg = fscale * Vec2(bgx[l], bgy[l]);
        if (p_.kind[i] == Kind::Plasma && (!band || p_.x[i].x() < spec_.band_width)) acc += body;
        p_.a[i] = acc;
        if constexpr (kTransport)
          transport_a_[i] = i < p_.n_membrane
                                ? Vec2::Zero()
                                : Vec2(-(pb_factor * p_.eos_b[i] / p_.mass[i]) * bg);
      }
    }
  };
  if (spec_.transport_velocity > 0) {
    transport_a_.resize(nf);
    blocks(std::true_type{});
  } else {
    blocks(std::false_type{});
  }
}

bool Simulation::step(double dt) {
  if (failure_) return false;
  if (dt <= 0) dt = nextDt();
  last_limit_ = nextDtLimit();
  last_dt_ = dt;
  const std::size_t nf = p_.n_fluid, n = p_.size();

  // Kick-drift: v(n+1/2) = v(n) + dt/2 a(n); x(n+1) = x(n) + dt v(n+1/2). The forces of the
  // next kick see the predicted v*(n+1) = v(n+1/2) + dt/2 a(n), which makes the velocity-dependent
  // viscous term second order in time (Heun). A wall moves rigidly along a periodic axis only: a
  // flat wall sliding along itself looks the same, and its velocity enters the viscous term.
  // Plasma and cytoplasm are then shifted by -A h |v|max dt grad C (docs/model.md, particle
  // shifting), and with the transport velocity they move with v~ = v(n+1/2) + dt_ac/2 a_b(n)
  // (Adami et al. 2013, who step at the acoustic limit; dt_ac, that limit at rest, in place of dt
  // keeps the ordering per unit time the same whichever limit sets the step; their extra momentum
  // term div(rho v (v~ - v)) is left out, docs/model.md); membrane nodes move with their velocity
  // only.
  {
    StageTimer tm(stages_[kKickDrift]);
    const Vec2 wall_axes(box_.periodic[0] ? 1.0 : 0.0, box_.periodic[1] ? 1.0 : 0.0);
    const std::size_t nm = p_.n_membrane;
    const double shift = spec_.particle_shifting * d_.h * vmax_ * dt;
    const bool transport = spec_.transport_velocity > 0 && transport_a_.size() == nf;
    const double transport_tau = 0.5 * d_.limits.acoustic;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (i < nf) {
        p_.v[i] += 0.5 * dt * p_.a[i];
        v_eval_[i] = p_.v[i] + 0.5 * dt * p_.a[i];
        p_.x[i] += dt * p_.v[i];
        if (i >= nm) p_.x[i] -= shift * grad_c_[i];
        if (transport) p_.x[i] += (dt * transport_tau) * transport_a_[i];
      } else {
        p_.x[i] += dt * p_.v[i].cwiseProduct(wall_axes);
      }
      box_.wrap(p_.x[i]);
    }
  }

  computeForces();

  // Kick: v(n+1) = v(n+1/2) + dt/2 a(n+1).
  {
    StageTimer tm(stages_[kKick]);
    // The largest speed in the same pass; a max reduction is the same for any thread count.
    double v2max = 0;
#pragma omp parallel for schedule(static) reduction(max : v2max)
    for (std::size_t i = 0; i < nf; ++i) {
      p_.v[i] += 0.5 * dt * p_.a[i];
      v2max = std::max(v2max, p_.v[i].squaredNorm());
    }
    vmax_ = std::sqrt(v2max);
  }

  t_ += dt;
  ++step_;

  // Health check every check_interval steps, and at once when the largest speed says the
  // integration is running away (so that a blow-up cannot grow for many steps unchecked).
  const bool runaway = !std::isfinite(vmax_) || vmax_ * dt > 0.5 * d_.h;
  if (runaway || step_ % static_cast<std::uint64_t>(spec_.check_interval) == 0) {
    StageTimer tm(stages_[kHealth]);
    if (!healthStage()) return false;
    saveGood();
  }
  return true;
}

bool Simulation::stepToward(double t_target) {
  double dt = nextDt();
  // Shorten the step that would overshoot; split the last two to avoid a sliver step.
  const double left = t_target - t_;
  if (dt >= left) dt = left;
  else if (dt > 0.5 * left) dt = 0.5 * left;
  if (!step(dt)) return false;
  if (std::abs(t_target - t_) < 1e-12 * std::abs(t_target)) t_ = t_target;
  return true;
}

bool Simulation::advanceTo(double t_target) {
  while (t_ < t_target)
    if (!stepToward(t_target)) return false;
  return !failure_;
}

// Watchdog: non-finite values, fluid outside the domain, density deviation past the threshold.
bool Simulation::healthStage() {
  const std::size_t nf = p_.n_fluid;
  for (std::size_t i = 0; i < nf; ++i) {
    const Vec2& x = p_.x[i];
    if (!x.allFinite() || !p_.v[i].allFinite() || !p_.a[i].allFinite() ||
        !std::isfinite(p_.rho[i]) || !std::isfinite(p_.p[i])) {
      failure_ = describe(i, "non-finite state");
      return false;
    }
    // A particle crossing more than h/2 per step means the integration has become unstable.
    if (p_.v[i].norm() * last_dt_ > 0.5 * d_.h) {
      failure_ = describe(i, "moved more than h/2 in one step");
      return false;
    }
    // Inside a wall: past the surface by more than half a spacing, i.e. beyond the first layer
    // of wall particles (the surface itself is not a hard boundary in SPH).
    if (insideWall(x)) {
      failure_ = describe(i, "entered a wall");
      return false;
    }
    // Plasma and cytoplasm only: a membrane node's number density counts both sides of the
    // membrane and the neighbouring nodes, so it is not a fluid density (see docs/model.md).
    if (i >= p_.n_membrane &&
        std::abs(p_.rho[i] / p_.rho0[i] - 1.0) > spec_.max_density_deviation) {
      failure_ = describe(i, "density deviation");
      return false;
    }
  }
  // Wall particles carry a density and a pressure too: a state with a non-finite one is not good.
  for (std::size_t i = nf; i < p_.size(); ++i)
    if (!std::isfinite(p_.rho[i]) || !std::isfinite(p_.p[i])) {
      failure_ = describe(i, "non-finite state");
      return false;
    }
  return true;
}

PairAccel Simulation::forceTerms(std::size_t i) const {
  const double s2 = d_.support * d_.support;
  PairAccel sum{Vec2::Zero(), Vec2::Zero()};
  for (std::uint32_t j = 0; j < p_.size(); ++j) {
    if (j == i) continue;
    const Vec2 d = box_.separation(p_.x[i], p_.x[j]);
    const double r2 = d.squaredNorm();
    if (!(r2 < s2)) continue;
    const PairAccel pa = pairAccel(i, j, d, r2);
    sum.pressure += pa.pressure;
    sum.viscous += pa.viscous;
  }
  return sum;
}

// Evaluate each force term on particle i alone, to name the largest in a failure report.
Failure Simulation::describe(std::size_t i, const std::string& reason) const {
  Failure f;
  f.reason = reason;
  f.kind = p_.kind[i];
  f.index = i;
  f.x = p_.x[i];
  f.step = step_;
  f.t = t_;
  // Brute force over all particles: after a blow-up the neighbour lists may be stale.
  const PairAccel fluid_terms = forceTerms(i);
  const Vec2 &pres = fluid_terms.pressure, &visc = fluid_terms.viscous;
  const bool driven = p_.kind[i] == Kind::Plasma &&
                      (spec_.drive_mode == DriveMode::Uniform || p_.x[i].x() < spec_.band_width);
  const Vec2 body = driven ? driveForce(spec_) : Vec2::Zero();
  // A non-finite term counts as the largest.
  auto size = [](const Vec2& a) { return a.allFinite() ? a.norm() : HUGE_VAL; };
  const std::pair<const char*, double> terms[] = {
      {"pressure", size(pres)}, {"viscous", size(visc)}, {"body_force", size(body)}};
  const auto* best = std::max_element(std::begin(terms), std::end(terms),
                                      [](auto& a, auto& b) { return a.second < b.second; });
  f.largest_term = best->first;
  f.largest_term_value = best->second;
  // The usual cure for each kind of failure, with this scene's values.
  std::ostringstream cure;
  if (reason == "density deviation" || reason == "entered a wall")
    cure << "a stiffer fluid, sph.sound_speed_factor above its " << spec_.sound_speed_factor
         << " (c0 = " << d_.c0 << " m/s), or a smaller time.cfl";
  else
    cure << "a smaller time.cfl (now " << spec_.cfl << ")"
         << (spec_.dt > 0 ? " or time.dt" : "") << ", or a smaller dx";
  f.remedy = cure.str();
  return f;
}

void Simulation::saveGood() {
  copyState(last_good_);
}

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
