// Cells in the fluid: seeding, rest, leaks, per-cell diagnostics (cells issue, acceptance b).
#include <gtest/gtest.h>

#include <cstdlib>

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

namespace {

// Plasma in a 20 um long periodic channel, 9.6 um wide, narrowing to 5.6 um over 10 um at
// x = 10 um (the paper's stenosis shape, shortened), driven as the paper drives it: an inlet
// pressure band (615 Pa over 60 um in the paper, here the same gradient over 20 um).
SceneSpec stenosedChannel() {
  SceneSpec s;
  s.dx = 0.2e-6;
  s.length = 20e-6;
  s.height = 9.6e-6;
  s.left = s.right = {SideType::Periodic, {0, 0}};
  s.drive_mode = DriveMode::InletBand;
  s.pressure_drop = 205;
  s.band_width = 1e-6;
  s.expected_speed = 0.05;
  s.end_time = 1;
  s.stenosis_throat = 5.6e-6;
  s.stenosis_length = 10e-6;
  s.stenosis_center = 10e-6;
  if (const char* c = std::getenv("CFL")) s.cfl = std::atof(c);
  return s;
}

// Volume flux per unit depth through a slab of width 2 dx around x [m^2/s].
double fluxAt(const Simulation& sim, double x) {
  const Particles& p = sim.particles();
  double q = 0;
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    if (std::abs(p.x[i].x() - x) < sim.spec().dx) q += p.mass[i] / p.rho[i] * p.v[i].x();
  return q / (2 * sim.spec().dx);
}

}  // namespace

TEST(Stenosis, WallsFollowTheConstrictionAndNoFluidStartsInsideThem) {
  Simulation sim(stenosedChannel());
  const Particles& p = sim.particles();
  double throat_lo = HUGE_VAL, throat_hi = -HUGE_VAL;
  for (std::size_t i = 0; i < p.n_fluid; ++i)
    if (std::abs(p.x[i].x() - 10e-6) < 0.2e-6) {
      throat_lo = std::min(throat_lo, p.x[i].y());
      throat_hi = std::max(throat_hi, p.x[i].y());
    }
  // fluid rows at the throat span the 5.6 um gap less half a spacing at each wall
  EXPECT_NEAR(throat_lo, 2.0e-6 + 0.1e-6, 0.11e-6);
  EXPECT_NEAR(throat_hi, 7.6e-6 - 0.1e-6, 0.11e-6);
  EXPECT_EQ(sim.leaks(), 0u);
}

// Mass conservation through the constriction: once the flow has developed, the flux through the
// throat equals the flux in the wide channel, and the fluid is faster in the throat.
TEST(Stenosis, FluxIsTheSameThroughTheThroatAsInTheWideChannel) {
  Simulation sim(stenosedChannel());
  for (double t : {1e-5, 2e-5, 4e-5, 6e-5, 8e-5}) { if (!sim.advanceTo(t)) std::printf("FAIL %s\n", sim.failure()->message().c_str()); std::printf("t %g ratio %g rho %g\n", t, fluxAt(sim, 10e-6)/fluxAt(sim, 1e-6), sim.diagnostics().max_density_deviation); }
  const double wide = fluxAt(sim, 1e-6), throat = fluxAt(sim, 10e-6);
  std::printf("flux wide %g throat %g ratio %g leaks %zu rho %g\n", wide, throat, throat / wide, sim.leaks(), sim.diagnostics().max_density_deviation);
  EXPECT_GT(wide, 0);
  EXPECT_NEAR(throat / wide, 1.0, 0.05);
  EXPECT_EQ(sim.leaks(), 0u);
}
