// diagnostics.h5: rows, units, and the temporary-name-then-rename rule.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <filesystem>

#include "solver/io/h5_output.hpp"
#include "solver/step/validation.hpp"

using namespace rbcflow;
namespace fs = std::filesystem;

TEST(H5Output, DiagnosticsAreCompleteOnlyAfterClose) {
  const fs::path dir = fs::temp_directory_path() / "rbcflow_test_h5";
  fs::create_directories(dir);
  const fs::path path = dir / "diagnostics.h5";
  fs::remove(path);
  Simulation sim(morrisScene(ValidationCase::Couette, 20));
  {
    DiagnosticsFile f(path.string(), "[scene]\nname = \"x\"\n");
    for (int k = 0; k < 3; ++k) {
      sim.step();
      f.append(sim.diagnostics());
    }
    EXPECT_FALSE(fs::exists(path));  // still under its .part name
    EXPECT_TRUE(fs::exists(path.string() + ".part"));
    f.close("complete");
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));

  H5::H5File f(path.string(), H5F_ACC_RDONLY);
  H5::DataSet t = f.openDataSet("/global/t");
  hsize_t dims[1];
  t.getSpace().getSimpleExtentDims(dims);
  EXPECT_EQ(dims[0], 3u);
  std::string unit;
  H5::Attribute a = t.openAttribute("unit");
  a.read(a.getStrType(), unit);
  EXPECT_EQ(unit, "s");
  std::vector<double> ts(3);
  t.read(ts.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(ts[2], sim.time());
  for (const char* name : {"dt", "binding_limit", "kinetic_energy", "max_density_deviation",
                           "flow_rate"})
    EXPECT_TRUE(f.nameExists(std::string("/global/") + name)) << name;
}

// A restart from a checkpoint older than every row of the folder's file (a second restart from
// the same checkpoint) keeps no row and starts the series again, cell groups included.
TEST(H5Output, ResumeBeforeTheFirstRowStartsTheSeriesAgain) {
  const fs::path dir = fs::temp_directory_path() / "rbcflow_test_h5_resume";
  fs::create_directories(dir);
  const fs::path path = dir / "diagnostics.h5";
  fs::remove(path);
  const std::string scene = "[scene]\nname = \"x\"\n";
  auto row = [](std::uint64_t step, double di) {
    GlobalDiagnostics g;
    g.step = step;
    CellDiagnostics c;
    c.di = di;
    return std::pair{g, std::vector<CellDiagnostics>{c}};
  };
  {
    DiagnosticsFile f(path.string(), scene);
    for (std::uint64_t s : {10u, 20u, 30u}) {
      const auto [g, cells] = row(s, 0.3);
      f.append(g, cells);
    }
    f.close("complete");
  }
  {
    DiagnosticsFile f(path.string(), scene, 5);
    for (std::uint64_t s : {5u, 15u}) {
      const auto [g, cells] = row(s, 0.5);
      ASSERT_NO_THROW(f.append(g, cells));
    }
    f.close("complete");
  }
  H5::H5File f(path.string(), H5F_ACC_RDONLY);
  std::vector<std::uint64_t> steps(2);
  H5::DataSet step = f.openDataSet("/global/step");
  hsize_t dims[1];
  step.getSpace().getSimpleExtentDims(dims);
  ASSERT_EQ(dims[0], 2u);
  step.read(steps.data(), H5::PredType::NATIVE_UINT64);
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{5, 15}));
  H5::DataSet di = f.openDataSet("/cells/cell_0/di");
  di.getSpace().getSimpleExtentDims(dims);
  ASSERT_EQ(dims[0], 2u);
  std::vector<double> dis(2);
  di.read(dis.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(dis, (std::vector<double>{0.5, 0.5}));
}
