// The bounds a scene, the command line and a loaded checkpoint are held to (docs/cli.md, "Errors and bounds"):
// each hostile input of the robustness issue is refused with exit 2 and a message naming the key
// or dataset, before anything runs, instead of hanging, crashing or filling the disk.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "app/studies/study.hpp"
#include "solver/scene/scene_check.hpp"
#include "solver/scene/scene_parse.hpp"
#include "tests/checkpoint_stamp.hpp"

using namespace rbcflow;
namespace fs = std::filesystem;

namespace {

const std::string kBin = RBCFLOW_BINARY;
const std::string kScenes = std::string(RBCFLOW_SOURCE_DIR) + "/assets/scenes/";

// The errors of a shipped scene with one override.
std::vector<SceneError> errorsWith(const std::string& scene, const std::string& set) {
  const ParseResult p = parseSceneFile(kScenes + scene, {set});
  if (!p.ok()) return p.errors;
  return checkScene(*p.spec);
}

// The one error of `set` on `scene` names `key` and says `words`.
void expectRefused(const std::string& scene, const std::string& set, const std::string& key,
                   const std::string& words) {
  const auto errors = errorsWith(scene, set);
  ASSERT_FALSE(errors.empty()) << set << " passed the checker";
  bool found = false;
  for (const SceneError& e : errors) found = found || (e.key == key && e.reason.find(words) != std::string::npos);
  EXPECT_TRUE(found) << set << ": " << errors[0].format();
}

struct Result {
  int code;
  std::string err;
};
Result runBin(const std::string& args, const std::string& env = "") {
  // A log of this process's own: ctest runs the tests of this file side by side.
  const fs::path log = fs::temp_directory_path() / ("rbcflow_bounds_" + std::to_string(getpid()) + ".log");
  const int status = std::system((env + " " + kBin + " " + args + " >/dev/null 2>" + log.string()).c_str());
  std::ifstream f(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1,
          std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>())};
}

}  // namespace

TEST(Bounds, OutputRowsAndFramesAreBounded) {
  // 1.5e15 rows would write until the disk is full.
  expectRefused("poiseuille.toml", "output.interval=1e-15", "output.interval", "diagnostics rows");
  // 1e6 frames (rows within their bound).
  expectRefused("poiseuille.toml", "output.interval=1.5e-6", "output.frame_every", "frames");
}

TEST(Bounds, ALatticeTooLargeToCountOrToHoldIsRefused) {
  // 53687 m at 25 um: length / dx overflows an int.
  expectRefused("poiseuille.toml", "domain.length=53687.09", "domain", "too large to build");
  // 40 x 25,000,000 particles: fits an int, not this machine's memory (or the index bound).
  expectRefused("poiseuille.toml", "domain.length=625", "domain.dx", "particles");
}

TEST(Bounds, DerivedSpeedsAndStepsMustBeFiniteAndAdvanceTime) {
  expectRefused("poiseuille.toml", "sph.expected_speed=1e308", "sph.expected_speed", "finite");
  // 1e-17 s steps cannot move t past 1.5 s in double precision.
  expectRefused("poiseuille.toml", "time.dt=1e-17", "time.dt", "stop advancing");
}

TEST(Bounds, DuplicateFieldsAndCentresOutsideAPeriodicDomainAreRefused) {
  expectRefused("poiseuille.toml", "output.fields=velocity,velocity", "output.fields", "twice");
  expectRefused("capillary_two_cells.toml", "cells[0].center=[1e-3, 4.8e-6]", "cells[0].center",
                "outside the periodic length");
}

// What is not a regular scene file of a sane size is not read (/dev/zero would be read until
// memory runs out).
TEST(Bounds, ScenesThatAreNotRegularFilesAreNotRead) {
  const ParseResult p = parseSceneFile("/dev/zero");
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_NE(p.errors[0].reason.find("not a regular file"), std::string::npos) << p.errors[0].reason;
  const Result r = runBin("check /dev/zero");
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST(Bounds, ThreadCountsAreBoundedOnTheCommandLineAndInTheEnvironment) {
  for (const char* cmd : {"run", "sweep", "bench"}) {
    const std::string args = std::string(cmd) + (std::string(cmd) == "bench" ? "" : " x.toml") +
                             " --threads 100000";
    const Result r = runBin(args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("from 1 to 256"), std::string::npos) << r.err;
  }
  // Also a value that only starts with a number ("2abc", "1e3").
  for (const char* value : {"100000", "2abc", "1e3"}) {
    const Result env = runBin("check " + kScenes + "poiseuille.toml", std::string("OMP_NUM_THREADS=") + value);
    EXPECT_EQ(env.code, 2) << value;
    EXPECT_NE(env.err.find("OMP_NUM_THREADS"), std::string::npos) << env.err;
  }
  EXPECT_EQ(runBin("check " + kScenes + "poiseuille.toml", "OMP_NUM_THREADS=2").code, 0);
  const Result dx = runBin("run " + kScenes + "poiseuille.toml --dx nan");
  EXPECT_EQ(dx.code, 2);
  EXPECT_NE(dx.err.find("not a finite number"), std::string::npos) << dx.err;
}

// A checkpoint is validated on load: a time that is not a time, a flipped byte in an array, and
// an end before the checkpoint's time are refused with exit 2 naming what is wrong.
TEST(Bounds, LoadedCheckpointsAreValidated) {
  const fs::path dir = fs::temp_directory_path() / "rbcflow_bounds_ckpt";
  fs::remove_all(dir);
  ASSERT_EQ(runBin("run " + kScenes + "couette.toml --set time.end=0.01 --set output.interval=0.005 --out " + dir.string()).code, 0);
  const fs::path good = dir / "checkpoint.h5";
  auto variant = [&](const std::string& name, const std::function<void(H5::H5File&)>& edit,
                     bool stamp = true) {
    const fs::path p = dir / (name + ".h5");
    fs::copy_file(good, p, fs::copy_options::overwrite_existing);
    {
      H5::H5File f(p.string(), H5F_ACC_RDWR);
      edit(f);
    }
    if (stamp) restamp(p);
    return p;
  };
  const fs::path nan_t = variant("nan_t", [](H5::H5File& f) {
    const double t = NAN;
    f.openAttribute("t").write(H5::PredType::NATIVE_DOUBLE, &t);
  });
  const fs::path negative_t = variant("negative_t", [](H5::H5File& f) {
    const double t = -1;
    f.openAttribute("t").write(H5::PredType::NATIVE_DOUBLE, &t);
  });
  const auto flip = [](H5::H5File& f) {
    H5::DataSet d = f.openDataSet("density");
    std::vector<double> v(d.getSpace().getSimpleExtentNpoints());
    d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    v[7] = std::nextafter(v[7], 2 * v[7]);  // one bit of one value
    d.write(v.data(), H5::PredType::NATIVE_DOUBLE);
  };
  const fs::path flipped = variant("flipped", flip);             // the file checksum re-stamped
  const fs::path flipped_raw = variant("flipped_raw", flip, false);  // as a damaged disk leaves it
  const fs::path truncated = dir / "truncated.h5";
  fs::copy_file(good, truncated, fs::copy_options::overwrite_existing);
  fs::resize_file(truncated, fs::file_size(good) / 2);
  const struct {
    fs::path file;
    std::string words;
  } cases[] = {{nan_t, "attribute 't'"}, {negative_t, "attribute 't'"},
               {flipped, "dataset 'density' does not match its checksum"},
               {flipped_raw, "the file does not match its checksum"},
               {truncated, "the file does not match its checksum"}};
  for (const auto& c : cases) {
    const Result r = runBin("run --restart " + c.file.string() + " --out " + (dir / "x").string());
    EXPECT_EQ(r.code, 2) << c.file;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << r.err;
  }
  const Result before = runBin("run --restart " + good.string() + " --set time.end=0.005 --out " +
                               (dir / "y").string());
  EXPECT_EQ(before.code, 2);
  EXPECT_NE(before.err.find("before the checkpoint's t"), std::string::npos) << before.err;
}

// A table header or dotted key 50,000 levels deep (100 KB) crashed toml++'s recursive parser
// (SIGSEGV, exit 139) in check, run and sweep --check: the scene and study parsers refuse such a
// line, with its place, before toml++ sees it; a --set value so deep is taken as a string and
// refused by its key's type. Dots inside strings and comments do not count.
TEST(Bounds, KeysNestedTooDeepForTheParserAreRefusedBeforeParsing) {
  std::string header = "[a";
  for (int k = 0; k < 50000; ++k) header += ".a";
  header += "]\n";
  const std::string scene = "name = \"deep\"\n" + header + "x = 1\n";
  const ParseResult p = parseSceneString(scene, "deep.toml");
  ASSERT_FALSE(p.ok());
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].line, 2);
  EXPECT_NE(p.errors[0].reason.find("more than 1000 dots on one line"), std::string::npos)
      << p.errors[0].format();
  // The same line as a dotted key, and in a study file.
  const fs::path dir = fs::temp_directory_path() / "rbcflow_bounds_deep";
  fs::create_directories(dir);
  std::ofstream(dir / "deep_study.toml") << "scene = \"x.toml\"\n" << header.substr(1, header.size() - 3)
                                         << " = 1\n";
  const StudyResult s = parseStudyFile((dir / "deep_study.toml").string());
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_EQ(s.errors[0].line, 2);
  // Through --set, a value nested that deep is a string, which the key refuses.
  std::string value = "[";
  for (int k = 0; k < 1200; ++k) value += "1.5,";
  value += "1.5]";
  const auto errors = errorsWith("capillary_two_cells.toml", "domain.dx=" + value);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key, "domain.dx");
  // A string or a comment full of dots is no key: the shipped scene with one still parses.
  std::ifstream f(kScenes + "capillary_two_cells.toml");
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  text = "# " + std::string(5000, '.') + "\nnotes_dots = \"" + std::string(5000, '.') + "\"\n" + text;
  const ParseResult dots = parseSceneString(text, "dots.toml");
  ASSERT_EQ(dots.errors.size(), 1u);  // the unknown key only, found after parsing
  EXPECT_EQ(dots.errors[0].key, "notes_dots") << dots.errors[0].format();
}
