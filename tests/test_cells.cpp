// Cells in the fluid: seeding, rest, leaks, per-cell diagnostics (cells issue, acceptance b).
#include <gtest/gtest.h>

#include "solver/simulation.hpp"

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
TEST(Cells, HealthyCellAtRestKeepsItsPlaceAndShape) {
  Simulation sim(cellAtRest());
  const CellDiagnostics d0 = sim.cellDiagnostics()[0];
  ASSERT_TRUE(sim.advanceTo(1e-4)) << sim.failure()->message();
  const CellDiagnostics d = sim.cellDiagnostics()[0];
  EXPECT_LT((d.centroid - d0.centroid).norm(), 0.01e-6);
  EXPECT_LT(std::abs(d.area_drift), 0.005);
  EXPECT_EQ(sim.leaks(), 0u);
  EXPECT_LT(sim.diagnostics().max_density_deviation, 0.01);  // the 1 % of model.md §2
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
