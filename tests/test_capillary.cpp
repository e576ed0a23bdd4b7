// The paper's capillary and stenosis studies at a coarse resolution (dx = 0.4 um, 44 membrane
// nodes, moduli kept by atResolution; 0.3 um for the largest cell): the two-cell result of paper
// §3.1 and the stability of the hard cases of its studies (cells issue, acceptance d and f).
// Each case runs to 0.4 ms, about 45 s on one core.
// The full-resolution runs are in the closing notes; these keep every case in CI.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "app/studies/study.hpp"
#include "solver/model/eos.hpp"
#include "solver/model/kernel.hpp"
#include "solver/step/simulation.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;

namespace {

constexpr double kCoarseDx = 0.4e-6;  // [m], twice the paper's spacing: 1/8 of its cost

std::string asset(const std::string& path) {
  return std::string(RBCFLOW_SOURCE_DIR) + "/assets/" + path;
}

// The shipped scene at a coarse spacing, with extra overrides.
SceneSpec coarse(const std::string& scene, const std::vector<std::string>& overrides,
                 double dx = kCoarseDx) {
  return test::shippedAt(scene, overrides, dx);
}

// The overrides of one variation of a shipped study, so that the tests run the study's cases.
std::vector<std::string> variation(const std::string& study, const std::string& name) {
  const StudyResult r = parseStudyFile(asset("studies/" + study));
  EXPECT_TRUE(r.ok());
  for (const Variation& v : r.study.variations)
    if (v.name == name) return v.overrides;
  ADD_FAILURE() << name << " is not a variation of " << study;
  return {};
}

// One row per output interval of a run to the scene's end.
struct Row {
  double t = 0;
  std::vector<CellDiagnostics> cells;
  std::size_t leaks = 0;
};

// Runs to the end, one row per output interval; stops at a failure (reported by the caller).
std::vector<Row> runRows(Simulation& sim) {
  std::vector<Row> rows;
  const SceneSpec& s = sim.spec();
  const int n = int(std::lround(s.end_time / s.output_interval));
  for (int k = 1; k <= n; ++k) {
    if (!sim.advanceTo(k * s.output_interval)) break;
    rows.push_back({sim.time(), sim.cellDiagnostics(), sim.leaks()});
  }
  return rows;
}

// The stability criteria of acceptance f at every row: the run reaches the end, no leak, and
// every cell's area and perimeter within 1 % of their start.
void expectStableTo04ms(Simulation& sim, const std::vector<Row>& rows) {
  ASSERT_FALSE(sim.failure()) << sim.failure()->message();
  ASSERT_NEAR(sim.time(), 4e-4, 1e-12);
  for (const Row& r : rows) {
    EXPECT_EQ(r.leaks, 0u) << "t = " << r.t;
    for (std::size_t c = 0; c < r.cells.size(); ++c) {
      EXPECT_LT(std::abs(r.cells[c].area_drift), 0.01) << "cell " << c << ", t = " << r.t;
      EXPECT_LT(std::abs(r.cells[c].perimeter_drift), 0.01) << "cell " << c << ", t = " << r.t;
    }
  }
}

}  // namespace

// Paper §3.1 at the coarse spacing: from 0.1 ms on the leading cell (cells[1]) is more deformed
// and faster than the trailing one (cells[0]). At dx = 0.4 um, DI reaches 0.62 (trailing) and
// 0.86 (leading) at 0.4 ms, against 0.62 and 0.89 at the paper's 0.2 um.
TEST(Capillary, CoarseLeadingCellIsMoreDeformedAndFasterThanTrailing) {
  Simulation sim(coarse("scenes/capillary_two_cells.toml", {}));
  const std::vector<Row> rows = runRows(sim);
  expectStableTo04ms(sim, rows);
  // At rest both cells stand upright: DI = thickness / length of the rest shape, about 0.28.
  EXPECT_NEAR(rows.front().cells[0].di, 0.28, 0.03);
  for (const Row& r : rows) {
    if (r.t < 1e-4 - 1e-12) continue;
    EXPECT_GT(r.cells[1].di, r.cells[0].di) << "t = " << r.t;
    EXPECT_GT(r.cells[1].velocity.x(), r.cells[0].velocity.x()) << "t = " << r.t;
  }
  // Both cells turned into parachutes (DI well above the upright 0.28) and moved downstream.
  EXPECT_GT(rows.back().cells[0].di, 0.5);
  EXPECT_GT(rows.back().cells[1].di, 0.7);
}

// Membrane nodes take the pressure of the plasma and cytoplasm around them (sph.density =
// "membrane_from_fluid", docs/model.md "Membrane-node pressure"), computed here by brute force
// over every particle: the kernel-weighted mean pressure of the fluid within the support, and the
// Tait density of that pressure.
TEST(Capillary, CoarseMembraneNodesTakeTheSurroundingFluidPressure) {
  Simulation sim(coarse("scenes/capillary_two_cells.toml", {"time.end=5e-6", "output.interval=0"}));
  ASSERT_TRUE(sim.advanceTo(5e-6));
  const Particles& p = sim.particles();
  const CubicSpline2D k(sim.derived().h);
  double largest = 0;
  for (std::size_t i = 0; i < p.n_membrane; ++i) {
    double sw = 0, spw = 0;
    for (std::size_t j = p.n_membrane; j < p.n_fluid; ++j) {
      const double r = sim.box().separation(p.x[i], p.x[j]).norm();
      if (r >= k.support) continue;
      sw += k.w(r);
      spw += k.w(r) * p.p[j];
    }
    ASSERT_GT(sw, 0) << "node " << i;
    // Summed in another order than the solver's: a few ulps of the pressure.
    EXPECT_NEAR(p.p[i], spw / sw, 1e-9 * (std::abs(spw / sw) + 1)) << "node " << i;
    EXPECT_NEAR(p.rho[i], taitDensity(p.p[i], p.rho0[i], p.eos_b[i]), 1e-12 * p.rho0[i]);
    largest = std::max(largest, std::abs(p.p[i]));
  }
  // The flow has started: the nodes carry pressures, not the zero of the rest state.
  EXPECT_GT(largest, 1.0);
}

// With the node pressure taken from the fluid, the pressure around the cells is that of the
// flow, not of the sound speed. Measured at this spacing (20 us, the mean node pressure): with
// summation, 190 Pa at sound-speed factor 20 and 257 Pa at 80 (+35 %; at 0.4 ms 427 against
// 1554 Pa); taken from the fluid, 162 and 150 Pa (-7.7 %). The bound of 15 % is the size of the
// acoustic start-up waves still in the channel at 20 us (period L / c0 = 3.5 us at factor 20),
// which move the fluid's own pressure between the two factors; summation's 35 % is far outside.
TEST(Capillary, CoarseCellsSitInTheFlowsPressureAtAnySoundSpeed) {
  auto meanNodePressure = [](double factor) {
    Simulation sim(coarse("scenes/capillary_two_cells.toml",
                          {"time.end=2e-5", "output.interval=0",
                           "sph.sound_speed_factor=" + std::to_string(factor)}));
    EXPECT_TRUE(sim.advanceTo(2e-5));
    const Particles& p = sim.particles();
    double sum = 0;
    for (std::size_t i = 0; i < p.n_membrane; ++i) sum += p.p[i];
    return sum / double(p.n_membrane);
  };
  const double p20 = meanNodePressure(20), p80 = meanNodePressure(80);
  // Positive: the cells sit upstream of the channel's middle, where the drive's linear pressure
  // profile is above its mean (about +200 Pa at x = 3 to 8 um of 50 um, for 512.5 Pa).
  EXPECT_GT(p20, 50.0);
  EXPECT_LT(std::abs(p80 - p20), 0.15 * p20) << "factor 20: " << p20 << " Pa, 80: " << p80 << " Pa";
}

// The hard cases of the paper's studies named by acceptance f, each a variation of a shipped
// study, or the stenosis scene.
struct HardCase {
  const char* name;                    // test name
  const char* study;                   // study file, empty for a scene alone
  const char* scene;                   // scene file when there is no study
  std::vector<std::string> overrides;  // besides the variation's
  double dx = kCoarseDx;               // [m]
};

void PrintTo(const HardCase& h, std::ostream* os) {
  *os << h.name;
}

class HardCases : public ::testing::TestWithParam<HardCase> {};

TEST_P(HardCases, RunTo04msWithoutLeaksOrDrift) {
  const HardCase& h = GetParam();
  std::vector<std::string> sets =
      *h.study ? variation(h.study, h.name) : std::vector<std::string>{};
  sets.insert(sets.end(), h.overrides.begin(), h.overrides.end());
  Simulation sim(coarse(*h.study ? "scenes/capillary_two_cells.toml" : h.scene, sets, h.dx));
  const std::vector<Row> rows = runRows(sim);
  expectStableTo04ms(sim, rows);
}

INSTANTIATE_TEST_SUITE_P(
    Coarse, HardCases,
    ::testing::Values(
        HardCase{"kb_leading_x50", "stiffness_leading.toml", "", {}},
        HardCase{"kb_leading_x0.01", "stiffness_leading.toml", "", {}},
        HardCase{"kb_trailing_x0.001", "stiffness_trailing.toml", "", {}},
        // The study runs to 0.7 ms (its finding h); the hard case is its first 0.4 ms.
        HardCase{"l2_3um", "spacing.toml", "", {"time.end=4e-4"}},
        // The 9.03 um cell leaves 0.31 um to each wall of the 9.6 um channel, less than the
        // 0.4 um spacing the wall check asks for; at 0.3 um it fits, and the channel is made
        // 50.1 um long (167 spacings; 50 um is not a multiple of 0.3 um).
        HardCase{"rc_leading_3.3um", "size_leading.toml", "", {"domain.length=5.01e-5"}, 0.3e-6},
        HardCase{"rc_leading_1.95um", "size_leading.toml", "", {}},
        // Both cells through the throat by 0.4 ms, at the scene's adaptive step (the acoustic
        // limit of its sound-speed factor 28, 7.7e-9 s at this spacing): 5.2e4 steps, where the
        // paper's fixed 1e-9 s would take 4e5. Here the springs' limit (8e-9 s) is above the
        // step, so "as many sub-steps as needed" would take one; 2, as at the scene's 0.2 um,
        // puts the sub-stepped membrane through the constriction too.
        HardCase{"stenosis_two_cells",
                 "",
                 "scenes/stenosis_two_cells.toml",
                 {"time.end=4e-4", "time.membrane_substeps=2"}}),
    [](const auto& info) {
      std::string n = info.param.name;
      for (char& c : n)
        if (c == '.') c = '_';
      return n;
    });
