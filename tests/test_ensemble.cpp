// Replicas and their ensemble summary (app/studies/ensemble.hpp): the statistics on known numbers,
// ensemble.h5 as written, and runs that are not replicas of one scene refused.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cmath>
#include <filesystem>

#include "app/studies/ensemble.hpp"

using namespace rbcflow;
using namespace rbcflow::app;
namespace fs = std::filesystem;

namespace {

// A run of two cells with three rows; every series of cell c is base + c + row.
render::RunDiagnostics run(const std::string& name, double base) {
  render::RunDiagnostics d;
  d.name = name;
  d.t = {0.0, 0.1, 0.2};
  for (int c = 0; c < 2; ++c) {
    render::RunDiagnostics::Cell cell;
    cell.role = c == 0 ? "trailing" : "leading";
    for (int k = 0; k < 3; ++k) {
      const double v = base + c + k;
      cell.di.push_back(v);
      cell.velocity_x.push_back(v);
      cell.next_distance.push_back(v);
      cell.dp.push_back(v);
      cell.centroid_x.push_back(v);
      cell.inclination.push_back(v);
    }
    d.cells.push_back(cell);
  }
  return d;
}

}  // namespace

// Three replicas offset by 0, 1 and 5: mean +2, min +0, max +5, sample std sqrt(7) (deviations
// -2, -1, 3: 14 / 2). Exact in binary up to the rounding of the square root.
TEST(Ensemble, MeanMinMaxAndSampleDeviationPerRow) {
  const Ensemble e = summariseReplicas({run("replica_0", 0), run("replica_1", 1), run("replica_2", 5)});
  ASSERT_EQ(e.replicas(), 3u);
  ASSERT_EQ(e.t.size(), 3u);
  ASSERT_EQ(e.cells.size(), 2u);
  EXPECT_EQ(e.cells[1].role, "leading");
  for (std::size_t k = 0; k < 3; ++k) {
    const double base = 1.0 + double(k);  // cell 1, row k
    EXPECT_DOUBLE_EQ(e.cells[1].di.mean[k], base + 2);
    EXPECT_DOUBLE_EQ(e.cells[1].velocity_x.min[k], base);
    EXPECT_DOUBLE_EQ(e.cells[1].dp.max[k], base + 5);
    EXPECT_DOUBLE_EQ(e.cells[1].next_distance.std[k], std::sqrt(7.0));
  }
  const render::RunDiagnostics spread = ensembleSpread(e, "x");
  EXPECT_DOUBLE_EQ(spread.cells[0].di[2], 5.0);
  const render::RunDiagnostics mean = ensembleMean(e, "x");
  EXPECT_DOUBLE_EQ(mean.cells[0].centroid_x[0], 2.0);
  // One replica: its own values, no spread.
  const Ensemble one = summariseReplicas({run("replica_0", 0)});
  EXPECT_EQ(one.cells[0].di.std[1], 0.0);
  EXPECT_EQ(one.cells[0].di.max[1], one.cells[0].di.min[1]);
}

// A replica cut short limits the summary to the rows every replica has; a run with other cells or
// other output times is not a replica and is named.
TEST(Ensemble, RowsInCommonAndForeignRunsRefused) {
  render::RunDiagnostics shorter = run("replica_1", 1);
  shorter.t.pop_back();
  for (auto& c : shorter.cells) c.di.pop_back();
  EXPECT_EQ(summariseReplicas({run("replica_0", 0), shorter}).t.size(), 2u);

  render::RunDiagnostics fewer = run("other", 0);
  fewer.cells.pop_back();
  try {
    summariseReplicas({run("replica_0", 0), fewer});
    FAIL() << "a run of one cell was taken for a replica of a two-cell run";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("other: 1 cells, replica_0 has 2"), std::string::npos) << e.what();
  }
  render::RunDiagnostics later = run("later", 0);
  later.t[1] = 0.15;
  EXPECT_THROW(summariseReplicas({run("replica_0", 0), later}), std::runtime_error);
}

// ensemble.h5: SI units (velocities in m/s from the mm/s of RunDiagnostics), every statistic,
// the roles and the members.
TEST(Ensemble, FileHoldsEveryStatisticInSiUnits) {
  const fs::path dir = fs::temp_directory_path() / "rbcflow_ensemble";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Ensemble e = summariseReplicas({run("replica_0", 0), run("replica_1", 2)});
  writeEnsembleH5(dir / "ensemble.h5", e);
  EXPECT_FALSE(fs::exists(dir / "ensemble.h5.part"));
  H5::H5File f((dir / "ensemble.h5").string(), H5F_ACC_RDONLY);
  double v[3];
  f.openDataSet("/cells/cell_1/velocity_x/mean").read(v, H5::PredType::NATIVE_DOUBLE);
  EXPECT_DOUBLE_EQ(v[2], (1 + 2 + 1) * 1e-3);  // cell 1, row 2: mean of 3 and 5 mm/s
  f.openDataSet("/t").read(v, H5::PredType::NATIVE_DOUBLE);
  EXPECT_DOUBLE_EQ(v[1], 0.1e-3);
  for (const char* s : {"mean", "min", "max", "std"})
    for (const char* q : {"di", "velocity_x", "next_distance", "dp", "centroid_x"})
      EXPECT_TRUE(f.nameExists(std::string("/cells/cell_0/") + q + "/" + s)) << q << "/" << s;
  std::string members;
  H5::Attribute a = f.openAttribute("members");
  a.read(a.getStrType(), members);
  EXPECT_EQ(members, "replica_0,replica_1");
}

// Centres are wrapped into a periodic domain: a replica whose cell has crossed the edge (0.5 um
// past 50 um, stored as 0.5) is taken to the image next to replica 0's (49.9 um), so that the mean
// is 50.2 um and the range 0.6 um, not 25.2 and 49.4. Without a period the values are as stored.
TEST(Ensemble, CentresAcrossAPeriodicEdgeAreAveragedAsOnePosition) {
  render::RunDiagnostics a = run("replica_0", 0), b = run("replica_1", 0);
  a.cells[0].centroid_x = {49.9, 49.9, 49.9};
  b.cells[0].centroid_x = {49.8, 50.0 - 50.0, 0.5};
  const Ensemble e = summariseReplicas({a, b}, 50.0);
  EXPECT_DOUBLE_EQ(e.cells[0].centroid_x.mean[2], 50.2);
  EXPECT_NEAR(e.cells[0].centroid_x.max[2] - e.cells[0].centroid_x.min[2], 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(e.cells[0].centroid_x.mean[1], 49.95);
  EXPECT_DOUBLE_EQ(summariseReplicas({a, b}).cells[0].centroid_x.mean[2], 25.2);
  // The inclination is summarised too (the shear findings read it).
  EXPECT_EQ(e.cells[0].inclination.mean.size(), 3u);
}
