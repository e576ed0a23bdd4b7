// Simulation: owns the particles of one scene and advances them in time.
// step() runs the named, timed stages of the table in simulation_stages.hpp in its order (see
// ARCHITECTURE.md).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solver/model/box.hpp"
#include "solver/model/kernel.hpp"
#include "solver/model/membrane.hpp"
#include "solver/model/particles.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_spec.hpp"
#include "solver/step/cluster_pairs.hpp"
#include "solver/step/neighbor_list.hpp"

namespace rbcflow {

// Wall-clock time spent in one stage of step().
struct StageTime {
  const char* name;
  double seconds = 0;
  std::uint64_t calls = 0;
};

// Global diagnostics of one instant (model.md §5, last paragraph).
struct GlobalDiagnostics {
  std::uint64_t step = 0;
  double t = 0;                      // simulated time [s]
  double dt = 0;                     // last time step [s]
  DtLimit binding = DtLimit::Fixed;  // limit that set dt
  double kinetic_energy = 0;         // per unit depth [J/m]
  double max_density_deviation = 0;  // max |rho/rho0 - 1| over plasma and cytoplasm [-]
  double flow_rate = 0;              // mean volumetric flux per unit depth in x [m^2/s]
  double max_speed = 0;              // [m/s]
  std::size_t leaks = 0;             // fluid on the wrong side of a membrane (see leaks())
};

// Why a run stopped on its own: which particle, where, when, and the largest force term on it.
struct Failure {
  std::string reason;        // "non-finite state", "entered a wall", "density deviation", ...
  Kind kind = Kind::Plasma;
  std::size_t index = 0;
  Vec2 x{0, 0};
  std::uint64_t step = 0;
  double t = 0;
  std::string largest_term;  // "pressure", "viscous", "body_force"
  double largest_term_value = 0;  // |acceleration| of that term [m/s^2]
  std::string remedy;        // what usually lets such a scene run, naming the keys
  std::string message() const;
};

// One cell: its membrane nodes are particles [first, first + count), with their ring parameters.
struct Cell {
  std::size_t first = 0, count = 0;
  MembraneParams params;        // K_l, K_b, K_s, l0, s_e
  double area0 = 0;             // enclosed area at t = 0 [m^2]
  double perimeter0 = 0;        // perimeter at t = 0 [m]
  MembraneEnergy energy;        // at the last force evaluation [J/m]
};

// Per-cell diagnostics of one instant (model.md §5; paper Eq. 9).
struct CellDiagnostics {
  Vec2 centroid{0, 0};        // mean node position, wrapped into the box [m]
  Vec2 velocity{0, 0};        // mean node velocity [m/s]
  double di = 0;              // deformation index: x-extent / y-extent [-]
  double inclination = 0;     // principal axis angle to +x, in (-90, 90] [deg]
  double area_drift = 0;      // (area - area0) / area0 [-]
  double perimeter_drift = 0; // (perimeter - perimeter0) / perimeter0 [-]
  MembraneEnergy energy;      // [J/m]
  double dp = 0;              // mean plasma pressure upstream minus downstream [Pa]
  double next_distance = 0;   // centre distance to the next cell downstream [m]; 0 if alone
};

// The fluid terms of one pair interaction, as accelerations of particle i [m/s^2].
struct PairAccel {
  Vec2 pressure;
  Vec2 viscous;
};


// Everything that changes while stepping: restoring it into a Simulation built from the same
// scene continues the run bitwise as if it had never stopped (a checkpoint holds one).
struct DynamicState {
  std::uint64_t step = 0;
  double t = 0;
  double last_dt = 0;
  DtLimit last_limit = DtLimit::Fixed;
  double vmax = 0;
  std::vector<Vec2> x, v, a, v_eval;  // v_eval: velocities the last forces saw
  std::vector<double> rho, p, kappa;
  std::vector<Vec2> x_at_build;        // positions of the last neighbour-list build
  std::vector<MembraneEnergy> cell_energy;
};

// How a checkpoint keeps a field of the dynamic state: its name (a root attribute for a number, a
// dataset for an array; restore() names an array of the wrong size by it), its unit, and whether
// an array holds an entry per cell rather than per particle.
struct StateField {
  const char* name;
  const char* unit;
  bool per_cell = false;
};

// Whether a field of the dynamic state is an array (of the particles or of the cells).
template <class T> constexpr bool kStateArray = false;
template <class T> constexpr bool kStateArray<std::vector<T>> = true;

// Every field of a DynamicState (const or not), in the order a checkpoint writes them:
// visit(field, s.member). The copies, restore()'s size checks, the checkpoint's writer and reader
// and memoryBytes() all walk this list; a new field is a line here and, where the Simulation
// keeps it, one in Simulation::pairState().
template <class State, class Visit>
void forEachField(State& s, Visit&& visit) {
  visit(StateField{"step", "-"}, s.step);
  visit(StateField{"t", "s"}, s.t);
  visit(StateField{"last_dt", "s"}, s.last_dt);
  visit(StateField{"last_limit", "-"}, s.last_limit);
  visit(StateField{"vmax", "m/s"}, s.vmax);
  visit(StateField{"position", "m"}, s.x);
  visit(StateField{"velocity", "m/s"}, s.v);
  visit(StateField{"acceleration", "m/s^2"}, s.a);
  visit(StateField{"v_eval", "m/s"}, s.v_eval);
  visit(StateField{"x_at_build", "m"}, s.x_at_build);
  visit(StateField{"density", "kg/m^3"}, s.rho);
  visit(StateField{"pressure", "Pa"}, s.p);
  visit(StateField{"kappa", "-"}, s.kappa);
  visit(StateField{"cell_energy", "J/m", true}, s.cell_energy);
}

class Simulation {
 public:
  // `spec` must have passed checkScene().
  explicit Simulation(const SceneSpec& spec);

  // Advance one step of size dt (<= 0: the current stability limit). False after a failure.
  bool step(double dt = 0);
  // One step that does not pass t_target (landing on it exactly when it is near). False on failure.
  bool stepToward(double t_target);
  // Step until t reaches t_target exactly, or a failure.
  bool advanceTo(double t_target);

  double time() const { return t_; }
  std::uint64_t stepCount() const { return step_; }
  double nextDt() const;  // time step the next step() would take
  DtLimit nextDtLimit() const;

  GlobalDiagnostics diagnostics() const;
  std::vector<CellDiagnostics> cellDiagnostics() const;
  // Fluid particles on the wrong side of a membrane or wall: cytoplasm outside its cell, plasma
  // inside a cell, fluid more than half a spacing inside a wall (the leak counter).
  std::size_t leaks() const;
  const std::vector<Cell>& cells() const { return cells_; }
  // Membrane node positions of `c` made continuous across periodic boundaries (node 0 as it is).
  std::vector<Vec2> unwrappedNodes(const Cell& c) const;
  const std::optional<Failure>& failure() const { return failure_; }
  // The state at the last health check that passed (a failure's restartable last good state).
  const DynamicState& lastGood() const { return last_good_; }

  // The dynamic state now, and its restoration (throws std::invalid_argument naming the array
  // whose size does not fit this scene).
  DynamicState dynamicState() const;
  void restore(const DynamicState& s);

  const Particles& particles() const { return p_; }
  // Direct access to the state, for tests and tools: call refresh() after editing it.
  Particles& state() { return p_; }
  // Rebuild the neighbour lists and recompute density, pressure and forces from the state.
  void refresh();
  // Take the live-editable parameters of `s` (keys whose edit policy is Live: stiffnesses,
  // viscosities, the drive) in place, without reseeding. `s` must have passed checkScene() and
  // differ from spec() only in such keys; otherwise std::invalid_argument names the first other
  // key that differs and nothing changes. The derived values follow (sound speed and EOS
  // stiffness, the time-step limits), and the forces are recomputed from the current state, so
  // the next step and the cell energies use the new values; t, step and lastGood() are kept.
  void applyLiveParameters(const SceneSpec& s);
  const SceneSpec& spec() const { return spec_; }
  const Derived& derived() const { return d_; }
  const Box& box() const { return box_; }
  const NeighborList& neighbors() const { return nl_; }
  const ClusterPairs& clusterPairs() const { return cl_; }
  // How far the bottom wall surface is raised at x (the top one is lowered by the same): the
  // cosine constriction of docs/model.md, 0 outside it and in a straight channel [m].
  double wallRise(double x) const;

  // Pressure and viscous acceleration of fluid particle i, summed by brute force over every
  // particle (no neighbour list): the reference for the vectorised stages, and what a failure
  // report names.
  PairAccel forceTerms(std::size_t i) const;

  const std::vector<StageTime>& stageTimes() const { return stages_; }
  // Bytes held by the particle arrays, neighbour lists and per-pair caches (capacity).
  std::size_t memoryBytes() const;
  void resetStageTimes();

 private:
  friend struct Stages;  // the stage table (simulation_stages.hpp) names the stage members

  void seed();
  void normaliseMasses();
  void computeForces();  // the stages of the table that run inside a step, in order
  void buildLists(const std::vector<Vec2>& x);  // Verlet lists and cluster pairs from x
  void neighborStage();   // rebuild the lists when a particle has moved half the skin
  void fillSlots();       // slot positions of the pair passes (density stage)
  void densityStage();
  void wallPressureStage();
  std::optional<double> fluidPressureAround(std::size_t i, std::size_t lo) const;
  void forceStage();
  void ringStage();
  void membraneStage();
  void substepMembrane(double dt, int nsub);
  void repulsionStage();
  void seedCells(std::vector<Vec2>& membrane_x, std::vector<std::int32_t>& membrane_cell);
  void jitterLattice(std::vector<Vec2>& fluid_x) const;
  bool healthStage();
  void saveGood();
  void copyState(DynamicState& s) const;
  // The fields of `s` that the Simulation keeps as they are, with where it keeps them:
  // f(s.member, live member) for each. x_at_build (the lists' build positions) and cell_energy
  // (in cells_) are copied and restored apart.
  template <class State, class Self, class F>
  static void pairState(State& s, Self& sim, F f);
  Failure describe(std::size_t i, const std::string& reason) const;
  double wallDistance(std::size_t i, int side) const;
  bool insideWall(const Vec2& x) const;
  PairAccel pairAccel(std::size_t i, std::uint32_t j, const Vec2& d, double r2) const;

  SceneSpec spec_;
  Derived d_;
  Box box_;
  CubicSpline2D kernel_;
  Particles p_;
  NeighborList nl_;
  std::vector<Cell> cells_;
  std::vector<std::vector<Vec2>> cell_polygons_;  // rest shapes placed at t = 0, unwrapped [m]
  double repulsion_d_ = 0, repulsion_r0_ = 0;     // paper Eq. 8: D [m^2/s^2], r0 [m]
  std::array<Vec2, 4> wall_velocity_{};  // by side: left, right, bottom, top [m/s]
  // The fluid-fluid pairs as cluster pairs (solver/step/cluster_pairs.hpp), and what their passes
  // read and write. Per slot, each step, its particle's fields in single precision (slot s =
  // kM c + b of cluster c), which a cluster pair expands to its lanes (lane l = kM b + a pairs
  // i slot b with j slot a): the i side by a permute (rowLanes), the j side by a broadcast
  // (tileLanes). The fields: position relative to the cluster's reference in units of h, and
  // the force pass's (forceStage). Per cluster pair, the kernel factors f, g of its kLanes
  // particle pairs (density stage, kept for forces).
  ClusterPairs cl_;
  struct SlotFields {
    std::vector<float> x, y;  // position / h relative to the cluster's reference (padding: far)
    std::vector<float> vx, vy;       // v* relative to the cluster's first particle's [m/s]
    std::vector<float> m, ph, vol, mu, kappa;  // mass, p/rho^2, m/rho, mu, kappa (scaled, forceStage)
    void resize(std::size_t n);
    std::size_t bytes() const;
  };
  SlotFields slot_;
  std::vector<Vec2> v_ref_;               // per cluster: its velocity reference [m/s]
  std::vector<float> pair_f_, pair_g_;    // per cluster pair and lane: kernel factors f, g
  std::vector<double> acc_[4];            // chunk buffers of the pair passes (ClusterPairs)
  std::vector<double> sum_w_;             // per fluid particle: sigma sum_j W_ij [1/m^2]
  std::vector<Vec2> v_eval_;             // velocities the forces see: v*(n+1) [m/s], (n)
  std::vector<Vec2> grad_c_;             // per fluid particle: concentration gradient [1/m], (n)
  std::vector<Vec2> transport_a_;        // per fluid particle: background-pressure acceleration [m/s^2]
  std::vector<Vec2> ring_a_;             // per membrane node: ring-force acceleration [m/s^2], (n)
  std::vector<Vec2> slow_a_;             // per membrane node: a(n) without the ring's, sub-stepping
  bool ring_current_ = false;            // ring_a_ is already of the nodes' present positions
  // Per step, what the force stage's wall pairs read of a wall particle (forceStage).
  struct PairSource {
    double x, y, vx, vy;  // position [m], velocity v* [m/s]
    double mass, pr, vol;  // [kg/m], p/rho^2 [Pa m^6/kg^2], m/rho [m^2]
    double mu, kappa;      // viscosity [Pa s], viscous normalisation [-]
  };
  std::vector<PairSource> src_;
  double eta2_ = 0;                      // Morris regulariser 0.01 h^2 [m^2]
  double skin_ = 0;                      // Verlet skin [m]

  double t_ = 0;
  std::uint64_t step_ = 0;
  double last_dt_ = 0;
  DtLimit last_limit_ = DtLimit::Fixed;
  double vmax_ = 0;  // largest fluid speed after the last step [m/s]

  std::optional<Failure> failure_;
  DynamicState last_good_;
  std::vector<StageTime> stages_;
};

}  // namespace rbcflow
