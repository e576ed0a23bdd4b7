// Cells in the fluid: seeding, rest, leaks, per-cell diagnostics (cells issue, acceptance b).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include <omp.h>

#include "solver/model/membrane.hpp"
#include "solver/scene/derived.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/step/simulation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

namespace {

// One healthy upright cell in a 12 x 10 um box of plasma at rest, periodic in x.
SceneSpec cellAtRest() {
  SceneSpec s;
  s.dx = 0.2e-6;
  s.length = 12e-6;
  s.height = 10e-6;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.expected_speed = 0.01;
  s.end_time = 1e-4;
  CellSpec c;
  c.center = {6e-6, 5e-6};
  c.orientation = 90;
  s.cells.push_back(c);
  return s;
}

}  // namespace

TEST(Cells, SeedingPutsCytoplasmInsideAndPlasmaOutside) {
  Simulation sim(cellAtRest());
  const Particles& p = sim.particles();
  EXPECT_EQ(p.n_membrane, 88u);
  std::size_t cyto = 0;
  for (std::size_t i = p.n_membrane; i < p.n_fluid; ++i) cyto += p.kind[i] == Kind::Cytoplasm;
  // the rest shape's area (13.30 um^2) over the lattice cell (0.04 um^2), less the band kept
  // clear of the membrane: between 250 and 333 particles
  EXPECT_GT(cyto, 250u);
  EXPECT_LT(cyto, 333u);
  EXPECT_EQ(sim.leaks(), 0u);
  // masses normalised to the initial number density: every particle starts at rho0
  EXPECT_LT(sim.diagnostics().max_density_deviation, 1e-12);
  // upright: DI = thickness / length of the rest shape = 2.117 / 7.618
  EXPECT_NEAR(sim.cellDiagnostics()[0].di, 2.117 / 7.618, 0.002);
}

// Acceptance (b): a healthy cell in fluid at rest keeps its place and shape over 0.1 ms:
// centroid drift < 0.01 um, area drift < 0.5 %.
// Also with the membrane sub-stepped (time.membrane_substeps = 0: here 3 sub-steps in a step at
// the viscous limit).
TEST(Cells, HealthyCellAtRestKeepsItsPlaceAndShape) {
  for (int substeps : {1, 0}) {
    SceneSpec spec = cellAtRest();
    spec.membrane_substeps = substeps;
    Simulation sim(spec);
    const CellDiagnostics d0 = sim.cellDiagnostics()[0];
    ASSERT_TRUE(sim.advanceTo(1e-4)) << sim.failure()->message();
    const CellDiagnostics d = sim.cellDiagnostics()[0];
    std::printf("sub-steps %d (%llu steps): centroid drift %.2g um, area drift %.2g, max density "
                "deviation %.2g\n",
                membraneSubsteps(spec, sim.derived().limits, sim.nextDt()),
                static_cast<unsigned long long>(sim.stepCount()),
                (d.centroid - d0.centroid).norm() * 1e6, d.area_drift,
                sim.diagnostics().max_density_deviation);
    EXPECT_LT((d.centroid - d0.centroid).norm(), 0.01e-6);
    EXPECT_LT(std::abs(d.area_drift), 0.005);
    EXPECT_EQ(sim.leaks(), 0u);
    EXPECT_LT(sim.diagnostics().max_density_deviation, 0.01);  // the 1 % of model.md §2
  }
}

// Membrane sub-steps (r-RESPA): a step of the pair terms may be several membrane limits long, the
// nodes taking as many velocity-Verlet sub-steps under their ring forces. With the sub-step held
// at one fixed length, the run must converge to the unsplit run at second order in the step:
// halving the step (4 sub-steps -> 2) divides the nodes' distance to the unsplit run by about 4.
// The scene: the shear box at 0.4 um (44 nodes, Table 1's K_l), whose membrane limit
// (8.4e-9 s) is 3.3x below the fluid's (2.8e-8 s), to a strain of 0.25, from rest, as the cell
// starts to deform. Without the scene's transport velocity: its drift x += dt dt_ac a_b(n) is
// an Euler step, first order in dt, and its error is 5-10 times the split's here (with it the
// ratio falls to 2.9-3.0; docs/model.md, "Membrane sub-steps").
TEST(Cells, MembraneSubstepsConvergeAtSecondOrderInTheStep) {
  const double sub = 6e-9;  // s, below the membrane limit
  auto nodesAfter = [&](int substeps) {
    const SceneSpec spec = test::shippedAt(
        "scenes/shear_s06.toml",
        {"cells[0].stretching_stiffness=5e-8", "time.dt=" + formatNumber(sub * substeps),
         "time.membrane_substeps=" + std::to_string(substeps), "sph.transport_velocity=0"},
        0.4e-6);
    Simulation sim(spec);
    EXPECT_TRUE(sim.advanceTo(3.5e-5));
    return sim.unwrappedNodes(sim.cells()[0]);
  };
  const std::vector<Vec2> ref = nodesAfter(1), two = nodesAfter(2), four = nodesAfter(4);
  auto distance = [&](const std::vector<Vec2>& u) {
    double m = 0;
    for (std::size_t k = 0; k < u.size(); ++k) m = std::max(m, (u[k] - ref[k]).norm());
    return m;
  };
  const double e2 = distance(two), e4 = distance(four);
  std::printf("largest node distance to the unsplit run: %.3g um (2 sub-steps), %.3g um (4)\n",
              e2 * 1e6, e4 * 1e6);
  // Second order gives a ratio of 4; 2.8 to 5.7 is order 1.5 to 2.5. First order (2) fails.
  EXPECT_GT(e4 / e2, 2.8);
  EXPECT_LT(e4 / e2, 5.7);
  // And the split itself is small: below a thousandth of the spacing at 4 sub-steps (measured
  // 6.7e-6 of it; 1.7e-6 of it with 2).
  EXPECT_LT(e4, 1e-3 * 0.4e-6);
}

// A sub-stepped run is bitwise the same on 1 and 2 threads, and a run restored from its state
// continues bitwise: the ring accelerations that split a(n) are recomputed from the positions.
TEST(Cells, SubsteppedRunIsBitwiseForThreadsAndRestore) {
  SceneSpec spec = test::drivenCell();
  spec.membrane_substeps = 3;
  auto run = [&](int threads, bool restore) {
    omp_set_num_threads(threads);
    Simulation a(spec);
    for (int k = 0; k < 40; ++k) EXPECT_TRUE(a.step());
    if (restore) {
      Simulation b(spec);
      b.restore(a.dynamicState());
      for (int k = 0; k < 40; ++k) EXPECT_TRUE(b.step());
      return b.particles().x;
    }
    for (int k = 0; k < 40; ++k) EXPECT_TRUE(a.step());
    return a.particles().x;
  };
  const std::vector<Vec2> one = run(1, false), two = run(2, false), restored = run(2, true);
  omp_set_num_threads(omp_get_num_procs());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < one.size(); ++i) differ += one[i] != two[i] || two[i] != restored[i];
  EXPECT_EQ(differ, 0u);
  // The step is three membrane limits long where the fluid's limits allow it.
  const Simulation sim(spec);
  const DtLimits l = sim.derived().limits;
  EXPECT_EQ(l.membrane_substeps, 3);
  EXPECT_DOUBLE_EQ(sim.nextDt(), std::min({l.acoustic, l.viscous, l.body_force, 3 * l.membrane}));
  EXPECT_GT(sim.nextDt(), 2 * l.membrane);
}

TEST(Cells, NextCellDistanceIsMeasuredDownstreamAcrossThePeriodicBoundary) {
  SceneSpec s = cellAtRest();
  s.length = 20e-6;
  s.cells[0].center = {3e-6, 5e-6};
  CellSpec second = s.cells[0];
  second.center = {8e-6, 5e-6};
  s.cells.push_back(second);
  Simulation sim(s);
  const auto d = sim.cellDiagnostics();
  EXPECT_NEAR(d[0].next_distance, 5e-6, 1e-9);   // trailing -> leading
  EXPECT_NEAR(d[1].next_distance, 15e-6, 1e-9);  // leading -> trailing through x = L
}

// Live parameters change in place: same state, time and step; the bending energy of the same
// shape doubles with K_b (paper Eq. 2 is linear in K_b), viscosity reaches the particles. A
// geometric change is refused with its key and changes nothing.
TEST(Cells, LiveParametersApplyInPlaceAndGeometryIsRefused) {
  Simulation sim(cellAtRest());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(sim.step());
  const std::vector<Vec2> x = sim.particles().x;
  const double bend = sim.cells()[0].energy.bend, t = sim.time();
  const MembraneParams before = sim.cells()[0].params;
  SceneSpec s = sim.spec();
  s.cells[0].k_b *= 2;
  s.plasma.viscosity = 2e-3;
  sim.applyLiveParameters(s);
  EXPECT_EQ(sim.stepCount(), 3u);
  EXPECT_EQ(sim.time(), t);
  EXPECT_EQ(sim.particles().x, x);
  EXPECT_EQ(sim.cells()[0].params.k_b, s.cells[0].k_b);
  EXPECT_EQ(sim.cells()[0].params.l0, before.l0);  // the geometry's, as seeded
  EXPECT_EQ(sim.cells()[0].params.s_e, before.s_e);
  EXPECT_NEAR(sim.cells()[0].energy.bend / bend, 2.0, 1e-12);
  const Particles& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.kind[i] == Kind::Plasma) {
      ASSERT_EQ(p.mu[i], 2e-3) << i;
    }
  }

  SceneSpec moved = sim.spec();
  moved.cells[0].radius = 2e-6;
  moved.cells[0].k_b *= 2;
  try {
    sim.applyLiveParameters(moved);
    ADD_FAILURE() << "a radius change was applied in place";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cells[0].radius"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.cells()[0].params.k_b, s.cells[0].k_b);
  EXPECT_EQ(sim.spec().cells[0].radius, s.cells[0].radius);
}

// The leak counter (cells issue, item 4): a cytoplasm particle moved out of its cell, a plasma
// particle moved in, and a deliberately broken membrane, an arc of nodes pushed through the cell
// to beyond its far face. Positions only: the counter is geometric.
TEST(Cells, LeakCounterCatchesABrokenMembraneAndStrayParticles) {
  Simulation sim(cellAtRest());
  Particles& p = sim.state();
  const Vec2 centre(6e-6, 5e-6);
  ASSERT_EQ(sim.leaks(), 0u);

  // A cytoplasm particle 4 um left of the centre: outside the 2.1 um thick upright cell.
  std::size_t cyto = p.n_membrane;
  while (p.kind[cyto] != Kind::Cytoplasm) ++cyto;
  const Vec2 home = p.x[cyto];
  p.x[cyto] = centre + Vec2(-4e-6, 0);
  EXPECT_EQ(sim.leaks(), 1u);
  // A plasma particle at the centre: inside the cell.
  std::size_t plasma = p.n_membrane;
  while (p.kind[plasma] != Kind::Plasma) ++plasma;
  p.x[plasma] = centre;
  EXPECT_EQ(sim.leaks(), 2u);
  p.x[cyto] = home;
  p.x[plasma] = Vec2(0.1e-6, 0.1e-6);  // back in the plasma, at the box corner
  ASSERT_EQ(sim.leaks(), 0u);

  // The broken membrane: the right face's nodes within 1 um of the middle (the upright cell's
  // thin direction is x) moved past the left face, 1.2 um left of the centre. The ring then no
  // longer encloses the middle of the cell: its cytoplasm, a band 2 um tall and 0.7 to 2.1 um
  // wide (about 20 to 100 lattice points), is outside the ring and counted.
  const Cell& cell = sim.cells()[0];
  std::size_t moved = 0;
  for (std::size_t k = 0; k < cell.count; ++k) {
    Vec2& x = p.x[cell.first + k];
    if (x.x() > centre.x() && std::abs(x.y() - centre.y()) < 1e-6) {
      x.x() = centre.x() - 1.2e-6;
      ++moved;
    }
  }
  ASSERT_GT(moved, 5u);
  EXPECT_GT(sim.leaks(), 20u);
}

// atResolution keeps the physics and changes the discretisation: nodes scale with 1/dx, K_b with
// the node count and K_l with its inverse (model.md §3), so the rest shape stays the same as the
// ring is refined. Measured against 176 nodes with converged shapes (Newton): length 0.08 % and
// 0.015 %, thickness 1.03 % and 0.12 % at 44 and 88 nodes. The bounds are those with about a
// third to spare: 88 nodes (the paper's) within 0.2 % in length and thickness, 44 nodes within
// 0.2 % in length and 1.5 % in thickness (the thickness is the nodes' extent across the rims,
// sampled at 44 points; an earlier minimiser that stopped short at 176 nodes had hidden this as
// 0.40 % and put 88 nodes at 0.92 %).
TEST(Cells, AtResolutionScalesNodesAndStiffnessesAndKeepsTheShape) {
  const SceneSpec fine = cellAtRest();
  const SceneSpec coarse = atResolution(fine, 0.4e-6);
  ASSERT_EQ(coarse.cells.size(), 1u);
  EXPECT_EQ(coarse.dx, 0.4e-6);
  EXPECT_EQ(coarse.cells[0].nodes, 44);
  EXPECT_DOUBLE_EQ(coarse.cells[0].k_b, fine.cells[0].k_b / 2);
  EXPECT_DOUBLE_EQ(coarse.cells[0].k_l, fine.cells[0].k_l * 2);
  EXPECT_EQ(coarse.cells[0].k_s, fine.cells[0].k_s);
  EXPECT_TRUE(checkScene(coarse).empty());
  auto shape = [](const CellSpec& c) {
    return restShape(c.radius, c.area_ratio, membraneParams(c), std::size_t(c.nodes));
  };
  const RestShape s44 = shape(coarse.cells[0]), s88 = shape(fine.cells[0]),
                  s176 = shape(atResolution(fine, 0.1e-6).cells[0]);
  const double dl44 = std::abs(s44.length / s176.length - 1), dl88 = std::abs(s88.length / s176.length - 1);
  const double dt44 = std::abs(s44.thickness / s176.thickness - 1),
               dt88 = std::abs(s88.thickness / s176.thickness - 1);
  std::printf("rest shape vs 176 nodes: length %.4f / %.4f %%, thickness %.4f / %.4f %% (44 / 88)\n",
              100 * dl44, 100 * dl88, 100 * dt44, 100 * dt88);
  for (double d : {dl44, dl88, dt88}) EXPECT_LT(d, 0.002);
  EXPECT_LT(dt44, 0.015);
  // The simulation seeds the coarse ring with its own node count.
  Simulation sim(coarse);
  EXPECT_EQ(sim.particles().n_membrane, 44u);
  EXPECT_EQ(sim.leaks(), 0u);
}
