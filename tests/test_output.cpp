// Output: checkpoints and bitwise restart, the writer thread, the .vtp/.pvd series as VTK's own
// XML reader sees it (output issue, items 1-3 and 8).
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>

#include "tests/checkpoint_stamp.hpp"
#include "app/run/writer_thread.hpp"
#include "render/polydata.hpp"
#include "render/vtp_series.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/snapshot.hpp"
#include "solver/scene/scene_parse.hpp"
#include "solver/scene/scene_write.hpp"
#include "tests/test_scenes.hpp"

using namespace rbcflow;
namespace fs = std::filesystem;

namespace {

using test::drivenCell;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_output_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// Each field of a state (forEachField) as its name and its bytes.
std::vector<std::pair<std::string, std::string>> fieldBytes(const DynamicState& s) {
  std::vector<std::pair<std::string, std::string>> out;
  forEachField(s, [&](const StateField& field, const auto& value) {
    if constexpr (kStateArray<std::decay_t<decltype(value)>>)
      out.emplace_back(field.name, std::string(reinterpret_cast<const char*>(value.data()),
                                               value.size() * sizeof(value[0])));
    else
      out.emplace_back(field.name,
                       std::string(reinterpret_cast<const char*>(&value), sizeof value));
  });
  return out;
}

// Every field of `a` bit for bit that of `b`.
void expectSameState(const DynamicState& a, const DynamicState& b) {
  const auto fa = fieldBytes(a), fb = fieldBytes(b);
  for (std::size_t k = 0; k < fa.size(); ++k)
    EXPECT_TRUE(fa[k].second == fb[k].second) << fa[k].first << " differs";
}

// The attributes of an HDF5 object: name -> type class and size, and the value (a string's text).
std::map<std::string, std::string> attributesOf(const H5::H5Object& o) {
  std::map<std::string, std::string> out;
  for (int k = 0; k < o.getNumAttrs(); ++k) {
    H5::Attribute a = o.openAttribute(static_cast<unsigned>(k));
    const H5::DataType t = a.getDataType();
    std::string value;
    if (t.getClass() == H5T_STRING) {
      a.read(a.getStrType(), value);
    } else {
      value.resize(t.getSize());
      a.read(t, value.data());
    }
    out[a.getName()] =
        std::to_string(t.getClass()) + " " + std::to_string(t.getSize()) + ": " + value;
  }
  return out;
}

// A dataset's type class and size, shape and bytes.
std::string layoutOf(const H5::DataSet& d) {
  const H5::DataType t = d.getDataType();
  const H5::DataSpace space = d.getSpace();
  std::vector<hsize_t> dims(space.getSimpleExtentNdims());
  space.getSimpleExtentDims(dims.data());
  std::string out = std::to_string(t.getClass()) + " " + std::to_string(t.getSize()) + " (";
  for (hsize_t n : dims) out += std::to_string(n) + " ";
  std::string bytes(space.getSimpleExtentNpoints() * t.getSize(), '\0');
  if (!bytes.empty()) d.read(bytes.data(), t);
  return out + "): " + bytes;
}

std::string readError(const std::string& path) {
  try {
    readCheckpoint(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Item 3: a run stopped at step 40, written to disk, read back and continued, ends bitwise where
// the uninterrupted run ends (positions, velocities, densities, cell energies).
TEST(Checkpoint, RestoredRunContinuesBitwise) {
  const SceneSpec spec = drivenCell();
  Simulation whole(spec);
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(whole.step());

  Simulation first(spec);
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(first.step());
  const fs::path file = scratch("bitwise") / "checkpoint.h5";
  writeCheckpoint(file.string(), makeCheckpoint(first, writeSceneToml(spec), "periodic"));
  const Checkpoint c = readCheckpoint(file.string());
  EXPECT_EQ(c.status, "periodic");
  Simulation second(spec);
  restoreCheckpoint(second, c, file.string());
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(second.step());

  const DynamicState a = whole.dynamicState(), b = second.dynamicState();
  ASSERT_EQ(a.cell_energy.size(), 1u);
  expectSameState(a, b);
  // The state moved: the comparison is not between two copies of the initial state.
  EXPECT_GT(whole.particles().v[0].norm(), 0.0);
}

// Item 3: a damaged or foreign file is refused with what is wrong, never read as a state.
TEST(Checkpoint, DamagedOrForeignFilesAreRefusedWithTheReason) {
  const fs::path dir = scratch("damaged");
  const SceneSpec spec = drivenCell();
  Simulation sim(spec);
  const std::string good = (dir / "good.h5").string();
  writeCheckpoint(good, makeCheckpoint(sim, writeSceneToml(spec), "final"));

  std::ofstream((dir / "text.h5").string()) << "not hdf5\n";
  EXPECT_NE(readError((dir / "text.h5").string()).find("not an HDF5 file"), std::string::npos);

  fs::copy_file(good, dir / "truncated.h5");
  fs::resize_file(dir / "truncated.h5", fs::file_size(good) / 2);
  EXPECT_NE(readError((dir / "truncated.h5").string()).find("damaged"), std::string::npos);

  {
    H5::H5File f((dir / "foreign.h5").string(), H5F_ACC_TRUNC);
  }
  EXPECT_NE(readError((dir / "foreign.h5").string()).find("not an rbcflow checkpoint"),
            std::string::npos);

  fs::copy_file(good, dir / "missing.h5");
  {
    H5::H5File f((dir / "missing.h5").string(), H5F_ACC_RDWR);
    f.unlink("velocity");
  }
  // Edited outside rbcflow: the file's checksum says so first; stamped anew, the missing dataset.
  EXPECT_NE(readError((dir / "missing.h5").string()).find("does not match its checksum"),
            std::string::npos);
  restamp(dir / "missing.h5");
  EXPECT_NE(readError((dir / "missing.h5").string()).find("dataset 'velocity' missing"),
            std::string::npos);

  EXPECT_NE(readError((dir / "absent.h5").string()).find("no such checkpoint"), std::string::npos);

  // The file the fuzzer found that makes HDF5 1.10 read freed memory (H5Aexists on a damaged
  // object header) is refused by the checksum before HDF5 opens it.
  const std::string uaf = std::string(RBCFLOW_SOURCE_DIR) + "/tests/fuzz/corpus/checkpoint/hdf5_use_after_free.h5";
  EXPECT_NE(readError(uaf).find("not an rbcflow checkpoint of format version 2"), std::string::npos)
      << readError(uaf);
}

// A checkpoint an earlier rbcflow wrote (the fuzzer's seed) loads into its scene, and written
// again it has the same attributes and datasets: names, types, shapes, units, checksums, values.
TEST(Checkpoint, OneOfAnEarlierRbcflowLoadsAndIsWrittenAgainInTheSameLayout) {
  const std::string earlier =
      std::string(RBCFLOW_SOURCE_DIR) + "/tests/fuzz/corpus/checkpoint/couette.h5";
  const Checkpoint c = readCheckpoint(earlier);
  Simulation sim(parseSceneString(c.scene, "couette.h5").spec.value());
  restoreCheckpoint(sim, c, earlier);
  EXPECT_EQ(sim.stepCount(), c.state.step);

  const fs::path again = scratch("earlier") / "checkpoint.h5";
  writeCheckpoint(again.string(), c);
  expectSameState(readCheckpoint(again.string()).state, c.state);
  H5::H5File a(earlier, H5F_ACC_RDONLY), b(again.string(), H5F_ACC_RDONLY);
  EXPECT_EQ(attributesOf(a), attributesOf(b));
  ASSERT_EQ(a.getNumObjs(), b.getNumObjs());
  for (hsize_t k = 0; k < a.getNumObjs(); ++k) {
    const std::string name = a.getObjnameByIdx(k);
    const H5::DataSet da = a.openDataSet(name), db = b.openDataSet(name);
    EXPECT_TRUE(layoutOf(da) == layoutOf(db)) << name;
    EXPECT_EQ(attributesOf(da), attributesOf(db)) << name;
  }
}

// Item 3: the state of one scene does not go into the particles of another.
TEST(Checkpoint, StateOfAnotherSceneIsRefused) {
  const fs::path file = scratch("other") / "checkpoint.h5";
  SceneSpec spec = drivenCell();
  Simulation sim(spec);
  writeCheckpoint(file.string(), makeCheckpoint(sim, writeSceneToml(spec), "final"));
  spec.length = 12e-6;
  Simulation other(spec);
  try {
    restoreCheckpoint(other, readCheckpoint(file.string()), file.string());
    FAIL() << "a state of another scene was restored";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit the scene"), std::string::npos) << e.what();
  }
}

// Found by fuzz_checkpoint_state (inputs kept in tests/fuzz/corpus/checkpoint_state/): a state
// whose neighbour-list build positions lie far outside the domain is refused naming the dataset
// (restore rebuilds the lists from them: an integer overflow in the cell index before); and a
// state with a velocity of 1e300 m/s, finite and inside the domain, is restored and its first
// step ends as a reported failure of the health check, not in undefined behaviour.
TEST(Checkpoint, BuildPositionsOutsideAreRefusedAndARunawayStateFailsItsFirstStep) {
  const fs::path file = scratch("runaway") / "checkpoint.h5";
  const SceneSpec spec = drivenCell();
  Simulation sim(spec);
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(sim.step());
  Checkpoint c = makeCheckpoint(sim, writeSceneToml(spec), "periodic");
  c.state.x_at_build[0].x() = -3e168;
  writeCheckpoint(file.string(), c);
  Simulation fresh(spec);
  try {
    restoreCheckpoint(fresh, readCheckpoint(file.string()), file.string());
    FAIL() << "build positions outside the domain were restored";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("dataset 'x_at_build': particle 0 at"), std::string::npos) << e.what();
  }
  c = makeCheckpoint(sim, writeSceneToml(spec), "periodic");
  c.state.v[300].x() = 1e300;
  writeCheckpoint(file.string(), c);
  Simulation runaway(spec);
  restoreCheckpoint(runaway, readCheckpoint(file.string()), file.string());
  EXPECT_FALSE(runaway.step());
  ASSERT_TRUE(runaway.failure());
}

// Item 1: jobs run in order off the posting thread; a failing job's message comes back.
TEST(WriterThread, RunsJobsInOrderAndReportsTheFirstError) {
  app::WriterThread w(2);
  std::vector<int> seen;
  for (int k = 0; k < 10; ++k) w.post([&seen, k] { seen.push_back(k); });
  w.finish();
  ASSERT_EQ(seen.size(), 10u);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(seen[k], k);

  w.post([] { throw std::runtime_error("disk full"); });
  std::atomic<bool> ran{false};
  try {
    w.post([&] { ran = true; });
    w.finish();
    FAIL() << "the error was lost";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "disk full");
  }
  EXPECT_THROW(w.check(), std::runtime_error);
}

// The writer counts the CPU time its jobs take on its thread, not the time they wait.
TEST(WriterThread, CountsTheCpuTimeOfItsJobs) {
  app::WriterThread w;
  w.post([] { std::this_thread::sleep_for(std::chrono::milliseconds(100)); });
  w.finish();
  EXPECT_LT(w.cpuSeconds(), 0.02);
  w.post([] {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
    volatile double x = 0;
    while (std::chrono::steady_clock::now() < end) x = x + 1;
  });
  w.finish();
  // 100 ms of busy wall time; on a loaded machine the thread gets only part of it.
  EXPECT_GT(w.cpuSeconds(), 0.01);
  EXPECT_LT(w.cpuSeconds(), 0.15);
}

// Item 2: the series opens in VTK's XML reader (ParaView's) with every array, the membranes as
// closed polylines, the walls as lines, and the index's times.
TEST(VtpSeries, FramesReadBackWithArraysPolylinesAndTimes) {
  const fs::path dir = scratch("vtp");
  const SceneSpec spec = drivenCell();
  Simulation sim(spec);
  const std::uint64_t fp = sceneFingerprint(writeSceneToml(spec));
  render::VtpSeries series(dir, {"velocity", "pressure", "density"});
  series.write(takeSnapshot(sim, fp));
  for (int k = 0; k < 5; ++k) sim.step();
  const FrameSnapshot last = takeSnapshot(sim, fp);
  series.write(last);

  // The index lists both frames with their physical times.
  std::ifstream f(dir / "series.pvd");
  const std::string index((std::istreambuf_iterator<char>(f)), {});
  const std::regex entry(R"re(timestep="([^"]+)" part="0" file="([^"]+)")re");
  std::vector<std::pair<double, std::string>> frames;
  for (auto it = std::sregex_iterator(index.begin(), index.end(), entry); it != std::sregex_iterator(); ++it)
    frames.emplace_back(std::stod((*it)[1]), (*it)[2]);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[1].first, last.t);

  auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
  reader->SetFileName((dir / frames[1].second).c_str());
  reader->Update();
  vtkPolyData* pd = reader->GetOutput();
  const std::size_t ring = last.membranes.at(0).x.size();
  ASSERT_EQ(std::size_t(pd->GetNumberOfPoints()), last.size() + ring + 2 * 2);
  EXPECT_EQ(std::size_t(pd->GetNumberOfVerts()), last.size());
  EXPECT_EQ(pd->GetNumberOfLines(), 1 + 2);  // one membrane, two walls
  for (const char* name : {"kind", "cell", "velocity", "pressure", "density"})
    EXPECT_NE(pd->GetPointData()->GetArray(name), nullptr) << name;
  // A particle's values survive the round trip exactly (binary, lossless compression).
  vtkDataArray* v = pd->GetPointData()->GetArray("velocity");
  EXPECT_EQ(v->GetComponent(7, 0), last.v[7].x());
  // The membrane polyline is closed: it ends on its first point.
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  pd->GetLines()->InitTraversal();
  ASSERT_TRUE(pd->GetLines()->GetNextCell(npts, pts));
  EXPECT_EQ(std::size_t(npts), ring + 1);
  EXPECT_EQ(pts[0], pts[npts - 1]);
  render::FrameView view;
  std::string error;
  ASSERT_TRUE(render::readFrameView(pd, view, error)) << error;
  EXPECT_EQ(view.t, last.t);
  EXPECT_EQ(view.scene_fingerprint, std::to_string(fp));
  // No temporary file is left behind.
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".part") << e.path();
}

// Item 8: a frame of another scene is refused; the series written so far stays valid.
TEST(VtpSeries, FrameOfAnotherSceneIsRefused) {
  const fs::path dir = scratch("vtp_other");
  Simulation sim(drivenCell());
  render::VtpSeries series(dir, {});
  series.write(takeSnapshot(sim, 1));
  EXPECT_THROW(series.write(takeSnapshot(sim, 2)), std::runtime_error);
  EXPECT_EQ(series.frames(), 1u);
}

// The field table: every field yields its components per particle, in particle order.
TEST(ParticleFields, EveryFieldHasItsComponentsPerParticle) {
  Simulation sim(drivenCell());
  sim.step();
  const FrameSnapshot s = takeSnapshot(sim, 0);
  for (const FieldInfo& f : particleFields())
    EXPECT_EQ(fieldValues(s, f.name).size(), s.size() * f.components) << f.name;
  const std::vector<double> dev = fieldValues(s, "density_deviation");
  EXPECT_EQ(dev[3], s.rho[3] / s.rho0[3] - 1.0);
  EXPECT_THROW(fieldValues(s, "vorticity"), std::invalid_argument);
  EXPECT_EQ(splitFieldList(" velocity,pressure , ,density"),
            (std::vector<std::string>{"velocity", "pressure", "density"}));
}

// The snapshot's membrane ring is contiguous even when the cell straddles the periodic seam.
TEST(Snapshot, MembraneRingIsContiguousAcrossThePeriodicSeam) {
  SceneSpec spec = drivenCell();
  spec.cells[0].center = {0.5e-6, 3.5e-6};  // the ring crosses x = 0
  Simulation sim(spec);
  const FrameSnapshot s = takeSnapshot(sim, 0);
  ASSERT_EQ(s.membranes.size(), 1u);
  const auto& ring = s.membranes[0].x;
  double longest = 0;
  for (std::size_t k = 0; k < ring.size(); ++k)
    longest = std::max(longest, (ring[(k + 1) % ring.size()] - ring[k]).norm());
  // Springs are about 2 pi r_c / 88 = 0.14 um long; a jump across the box would be ~10 um.
  EXPECT_LT(longest, 0.5e-6);
  EXPECT_EQ(s.walls.size(), 2u);
}
