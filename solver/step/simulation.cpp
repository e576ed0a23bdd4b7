// The Simulation's life: construction, the step with its timed stages in order (computeForces
// and step), time control, state copies and live edits. Each stage is a file of its own:
// scene_build.cpp (seeding and masses), stage_density.cpp, stage_walls.cpp, stage_forces.cpp,
// stage_membrane.cpp, stage_repulsion.cpp, stage_health.cpp; sim_diagnostics.cpp reads the state.
#include "solver/step/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <type_traits>

#include "solver/model/eos.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/step/simulation_stages.hpp"

namespace rbcflow {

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
  for (const Stage& st : Stages::table) stages_.push_back({st.name});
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
  buildLists(p_.x);
  normaliseMasses();
  computeForces();
  last_dt_ = nextDt();
  last_limit_ = nextDtLimit();
  saveGood();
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

// Each plain field with the member that holds it.
template <class State, class Self, class F>
void Simulation::pairState(State& s, Self& sim, F f) {
  f(s.step, sim.step_);
  f(s.t, sim.t_);
  f(s.last_dt, sim.last_dt_);
  f(s.last_limit, sim.last_limit_);
  f(s.vmax, sim.vmax_);
  f(s.x, sim.p_.x);
  f(s.v, sim.p_.v);
  f(s.a, sim.p_.a);
  f(s.v_eval, sim.v_eval_);
  f(s.rho, sim.p_.rho);
  f(s.p, sim.p_.p);
  f(s.kappa, sim.p_.kappa);
}

// Assignments into `s` reuse its storage (saveGood() runs every few steps).
void Simulation::copyState(DynamicState& s) const {
  pairState(s, *this, [](auto& saved, const auto& live) { saved = live; });
  s.x_at_build = nl_.builtAt();
  s.cell_energy.clear();
  for (const Cell& c : cells_) s.cell_energy.push_back(c.energy);
}

// The lists are rebuilt from the positions of their last build, so they are the lists the
// uninterrupted run holds; forces are not recomputed (a(n) is part of the state).
void Simulation::restore(const DynamicState& s) {
  // Every array of the size this scene gives it, before anything changes.
  forEachField(s, [&](const StateField& field, const auto& value) {
    if constexpr (kStateArray<std::decay_t<decltype(value)>>) {
      const std::size_t want = field.per_cell ? cells_.size() : p_.size();
      if (value.size() != want)
        throw std::invalid_argument(std::string(field.name) + " has " +
                                    std::to_string(value.size()) + " entries, the scene has " +
                                    std::to_string(want));
    }
  });
  pairState(s, *this, [](const auto& saved, auto& live) { live = saved; });
  for (std::size_t c = 0; c < cells_.size(); ++c) cells_[c].energy = s.cell_energy[c];
  buildLists(s.x_at_build);
  // The shifting gradient is a function of the positions alone: recompute it (with the density,
  // which comes out bitwise as saved) rather than store it. So is the transport velocity's
  // background acceleration (of the positions and densities): the force stage recomputes it, and
  // the saved a(n) is put back.
  densityStage();
  if (spec_.transport_velocity > 0) {
    forceStage();
    p_.a = s.a;
  }
  // The ring accelerations, which membrane sub-steps split from a(n), are of the positions too.
  if (!cells_.empty()) ringStage();
  failure_.reset();
  saveGood();
}

void Simulation::refresh() {
  v_eval_ = p_.v;
  buildLists(p_.x);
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
    p_.eos_b[i] = taitStiffness(ph.density, d_.c0);
  }
  // Ring stiffnesses; rest length and target area follow the geometry, which is not live, so
  // they come out as before.
  for (std::size_t c = 0; c < cells_.size(); ++c) cells_[c].params = membraneParams(spec_.cells[c]);
  // a(n), pressures and cell energies with the new values, from the same positions and v_eval.
  computeForces();
}

std::size_t Simulation::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  const Particles& p = p_;
  std::size_t good = 0;  // the last good state's arrays
  forEachField(last_good_, [&](const StateField&, const auto& value) {
    if constexpr (kStateArray<std::decay_t<decltype(value)>>) good += bytes(value);
  });
  return bytes(p.x) + bytes(p.v) + bytes(p.a) + bytes(p.rho) + bytes(p.p) + bytes(p.kappa) +
         bytes(p.kind) + bytes(p.mass) + bytes(p.rho0) + bytes(p.mu) + bytes(p.eos_b) +
         bytes(p.wall_side) + bytes(p.wall_depth) + bytes(pair_f_) + bytes(pair_g_) + bytes(src_) +
         bytes(sum_w_) + bytes(v_ref_) + bytes(acc_[0]) + bytes(acc_[1]) + bytes(acc_[2]) +
         bytes(acc_[3]) + slot_.bytes() + cl_.memoryBytes() +
         bytes(grad_c_) + bytes(ring_a_) + bytes(slow_a_) + bytes(v_eval_) + good +
         nl_.memoryBytes();
}

// The Verlet lists (walls, membranes, repulsion) and the cluster pairs (fluid-fluid pair passes)
// from the same positions: a restart that builds both from the saved positions continues bitwise.
void Simulation::buildLists(const std::vector<Vec2>& x) {
  nl_.build(x, p_.n_fluid, box_, d_.support + skin_, p_.n_membrane);
  cl_.build(x, p_.n_fluid, box_, d_.support + skin_, spec_.dx, d_.h);
}

void Simulation::resetStageTimes() {
  for (auto& s : stages_) s.seconds = 0, s.calls = 0;
}

void Simulation::neighborStage() {
  if (nl_.needsRebuild(p_.x, box_, skin_)) buildLists(p_.x);
}

// The table's stages that have a member, in order, each timed; those the scene does not need are
// skipped.
void Simulation::computeForces() {
  for (std::size_t k = 0; k < Stages::table.size(); ++k) {
    const Stage& st = Stages::table[k];
    if (!st.run || (st.needed && !st.needed(*this))) continue;
    StageTimer tm(stages_[k]);
    (this->*st.run)();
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
  // Plasma and cytoplasm are then shifted by -A h U dt grad C, U = sph.expected_speed (Sun et
  // al. 2017; docs/model.md, particle shifting), and with the transport velocity they move with v~ = v(n+1/2) + dt_ac/2 a_b(n)
  // (Adami et al. 2013, who step at the acoustic limit; dt_ac, that limit at rest, in place of dt
  // keeps the ordering per unit time the same whichever limit sets the step; their extra momentum
  // term div(rho v (v~ - v)) is left out, docs/model.md); membrane nodes move with their velocity
  // only. With membrane sub-steps (nsub > 1) the nodes take the slow half kick here and their
  // ring forces in substepMembrane; v* then predicts with the slow part of a(n).
  const int nsub = cells_.empty() ? 1 : membraneSubsteps(spec_, dtLimits(spec_, d_, vmax_), dt);
  {
    StageTimer tm(stages_[stageId("kick_drift")]);
    const Vec2 wall_axes(box_.periodic[0] ? 1.0 : 0.0, box_.periodic[1] ? 1.0 : 0.0);
    const std::size_t nm = p_.n_membrane;
    const double shift = spec_.particle_shifting * d_.h * spec_.expected_speed * dt;
    const bool transport = spec_.transport_velocity > 0 && transport_a_.size() == nf;
    // dt_ac without time.cfl, which only shortens steps: the ordering must not follow it.
    const double transport_tau = 0.5 * d_.limits.acoustic / spec_.cfl;
    const std::size_t n_sub = nsub > 1 ? nm : 0;  // nodes the sub-steps move
    slow_a_.resize(n_sub);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (i < n_sub) {
        slow_a_[i] = p_.a[i] - ring_a_[i];
        p_.v[i] += 0.5 * dt * slow_a_[i];
      } else if (i < nf) {
        p_.v[i] += 0.5 * dt * p_.a[i];
        v_eval_[i] = p_.v[i] + 0.5 * dt * p_.a[i];
        p_.x[i] += dt * p_.v[i];
        if (i >= nm) p_.x[i] -= shift * grad_c_[i];
        if (transport) p_.x[i] += (dt * transport_tau) * transport_a_[i];
        box_.wrap(p_.x[i]);
      } else {
        p_.x[i] += dt * p_.v[i].cwiseProduct(wall_axes);
        box_.wrap(p_.x[i]);
      }
    }
  }
  if (nsub > 1) {
    StageTimer tm(stages_[stageId("membrane")]);
    substepMembrane(dt, nsub);
    for (std::size_t i = 0; i < p_.n_membrane; ++i) v_eval_[i] = p_.v[i] + 0.5 * dt * slow_a_[i];
  }

  computeForces();

  // Kick: v(n+1) = v(n+1/2) + dt/2 a(n+1).
  {
    StageTimer tm(stages_[stageId("kick")]);
    // The largest speed in the same pass; a max reduction is the same for any thread count. A
    // non-finite speed counts as infinite (std::max would skip a NaN), so that the health check
    // below runs at once.
    double v2max = 0;
    // Sub-stepped membrane nodes had their ring kick in the sub-steps: the slow part only.
    const std::size_t n_sub = nsub > 1 ? p_.n_membrane : 0;
#pragma omp parallel for schedule(static) reduction(max : v2max)
    for (std::size_t i = 0; i < nf; ++i) {
      p_.v[i] += 0.5 * dt * (i < n_sub ? Vec2(p_.a[i] - ring_a_[i]) : p_.a[i]);
      const double s2 = p_.v[i].squaredNorm();
      v2max = std::max(v2max, std::isfinite(s2) ? s2 : HUGE_VAL);
    }
    vmax_ = std::sqrt(v2max);
  }

  t_ += dt;
  ++step_;

  // Health check every check_interval steps, and at once when the largest speed says the
  // integration is running away (so that a blow-up cannot grow for many steps unchecked).
  const bool runaway = !std::isfinite(vmax_) || vmax_ * dt > 0.5 * d_.h;
  if (runaway || step_ % static_cast<std::uint64_t>(spec_.check_interval) == 0) {
    StageTimer tm(stages_[stageId("health")]);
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

void Simulation::saveGood() {
  copyState(last_good_);
}

}  // namespace rbcflow
