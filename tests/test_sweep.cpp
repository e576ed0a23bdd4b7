// rbcflow sweep and rbcflow report end to end, on coarse studies (0.4 um, 20-60 us of the
// paper's capillary): MPI ranks against one process bitwise, a killed sweep continued, failures
// recorded, shared runs, and the report in a real headless browser.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <tuple>

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

const std::string kBin = RBCFLOW_BINARY;
const std::string kScene = std::string(RBCFLOW_SOURCE_DIR) + "/assets/scenes/capillary_two_cells.toml";
// Coarse and short: every run of a study takes a few seconds on one thread.
const std::string kCoarse =
    " --dx 0.4e-6 --set output.interval=2e-6 --set output.plots=false --threads 1";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_sweep_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A spacing study of three gaps (paper §3.3) on the shipped two-cell scene.
fs::path spacingStudy(const fs::path& dir) {
  const fs::path p = dir / "spacing.toml";
  std::ofstream(p) << "title = \"coarse spacing\"\nfindings = \"3.3\"\nscene = \"" << kScene << "\"\n"
                   << "[[variation]]\nname = \"l2_3um\"\nset = [\"cells[1].center=[6e-6, 4.8e-6]\"]\n"
                   << "[[variation]]\nname = \"l2_5um\"\nset = [\"cells[1].center=[8e-6, 4.8e-6]\"]\n"
                   << "[[variation]]\nname = \"l2_7um\"\nset = [\"cells[1].center=[10e-6, 4.8e-6]\"]\n";
  return p;
}

json readJson(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

// Every dataset of an HDF5 file, by path, as raw bytes.
std::map<std::string, std::string> datasets(const fs::path& file) {
  std::map<std::string, std::string> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << file;
  if (f < 0) return out;
  H5Ovisit(
      f, H5_INDEX_NAME, H5_ITER_NATIVE,
      [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        if (info->type != H5O_TYPE_DATASET) return 0;
        const hid_t ds = H5Dopen2(root, name, H5P_DEFAULT);
        const hid_t type = H5Dget_type(ds);
        const hid_t space = H5Dget_space(ds);
        const std::size_t bytes = H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space));
        std::string buf(bytes, '\0');
        if (bytes) H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
        (*static_cast<std::map<std::string, std::string>*>(data))[name] = buf;
        H5Sclose(space);
        H5Tclose(type);
        H5Dclose(ds);
        return 0;
      },
      &out);
  H5Fclose(f);
  return out;
}

// The two run folders hold the same diagnostics and final checkpoint, dataset by dataset.
void expectSameRun(const fs::path& a, const fs::path& b) {
  for (const char* file : {"diagnostics.h5", "checkpoint.h5"}) {
    const auto da = datasets(a / file), db = datasets(b / file);
    ASSERT_FALSE(da.empty()) << a / file;
    ASSERT_EQ(da.size(), db.size()) << a / file;
    for (const auto& [name, bytes] : da) {
      ASSERT_TRUE(db.count(name)) << b / file << ": no " << name;
      EXPECT_TRUE(bytes == db.at(name)) << file << ": " << name << " differs between " << a << " and " << b;
    }
  }
}

std::string statusOf(const json& sweep, const std::string& variation) {
  for (const json& v : sweep["variations"])
    if (v["variation"] == variation) return v["status"];
  return "";
}

}  // namespace

// The "done when": the same sweep under mpirun with two ranks and in one process gives
// bitwise the same datasets in every run folder, and the ranks share the work.
TEST(Sweep, MpiRanksGiveTheSameRunsBitwiseAsOneProcess) {
#ifndef RBCFLOW_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = scratch("mpi");
  const fs::path study = spacingStudy(dir);
  const std::string args = " sweep " + study.string() + kCoarse + " --set time.end=2e-5";
  ASSERT_EQ(sh(kBin + args + " --out " + (dir / "serial").string() + " 2>" + (dir / "serial.log").string()), 0);
  // Open MPI runs as root only when told so; --oversubscribe in case the machine has one core.
  // A hang (MPI_Finalize waiting on a rank) fails the test after 5 minutes instead of holding CI.
  ASSERT_EQ(sh("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 timeout 300 mpirun --oversubscribe "
               "-np 2 " + kBin + args + " --out " + (dir / "mpi").string() + " >" +
               (dir / "mpi.log").string() + " 2>&1"), 0)
      << "see " << dir / "mpi.log";
  const json sweep = readJson(dir / "mpi" / "sweep.json");
  EXPECT_EQ(sweep["ranks"], 2);
  std::set<int> ranks;
  for (const json& v : sweep["variations"]) {
    EXPECT_EQ(v["status"], "complete") << v.dump();
    ranks.insert(v["rank"].get<int>());
    expectSameRun(dir / "serial" / v["dir"].get<std::string>(), dir / "mpi" / v["dir"].get<std::string>());
  }
  // Rank 0 runs one itself while it hands the others out: both ranks ran some.
  EXPECT_EQ(ranks, (std::set<int>{0, 1}));
#endif
}

// The pid of the process of MPI rank `rank` whose command line mentions `needle`, or -1.
pid_t rankPid(const std::string& needle, int rank) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream cmd(e.path() / "cmdline"), env(e.path() / "environ");
    const std::string c((std::istreambuf_iterator<char>(cmd)), std::istreambuf_iterator<char>());
    const std::string v((std::istreambuf_iterator<char>(env)), std::istreambuf_iterator<char>());
    if (c.find(needle) != std::string::npos && c.find("mpirun") == std::string::npos &&
        v.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') != std::string::npos)
      return pid_t(std::stoi(name));
  }
  return -1;
}

// Killing one rank (SIGKILL) under mpirun --enable-recovery loses only its current run back to
// its last checkpoint: rank 0 gives the silent rank up, the run continues on another rank from
// that checkpoint, and the rest of the sweep finishes.
TEST(Sweep, KilledRankLosesOnlyItsRunSinceItsLastCheckpoint) {
#ifndef RBCFLOW_HAVE_MPI
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = scratch("rank");
  const fs::path study = spacingStudy(dir);
  const fs::path log = dir / "log";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd =
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 exec timeout 300 mpirun --enable-recovery "
        "--oversubscribe -np 3 " + kBin + " sweep " + study.string() + kCoarse +
        " --set time.end=6e-5 --checkpoint-seconds 1 --rank-timeout 5 --out " +
        (dir / "out").string() + " >" + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Rank 2's run: the one whose folder gets a checkpoint while sweep.json says rank 2 runs it.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  std::string victim;
  while (std::chrono::steady_clock::now() < deadline && victim.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    try {
      const json sweep = readJson(dir / "out" / "sweep.json");
      for (const json& v : sweep["variations"])
        if (v["status"] == "running" && v.value("rank", -1) == 2 &&
            fs::exists(dir / "out" / v["dir"].get<std::string>() / "checkpoint.h5"))
          victim = v["variation"];
    } catch (const std::exception&) {  // not written yet, or being replaced
    }
  }
  ASSERT_FALSE(victim.empty()) << "rank 2 never checkpointed a run; see " << log;
  const pid_t rank2 = rankPid(study.string(), 2);
  ASSERT_GT(rank2, 0);
  kill(rank2, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "see " << log;
  const json sweep = readJson(dir / "out" / "sweep.json");
  for (const json& v : sweep["variations"]) {
    EXPECT_EQ(v["status"], "complete") << v.dump();
    if (v["variation"] != victim) continue;
    EXPECT_EQ(v["lost_on"].size(), 1u) << v.dump();
    ASSERT_EQ(v["starts"].size(), 1u) << v.dump();
    EXPECT_EQ(v["starts"][0].get<std::string>().rfind("resumed at step", 0), 0u) << v.dump();
    EXPECT_NE(v["rank"], 2);
  }
#endif
}

// A sweep killed (SIGKILL) during its second run and started again skips the complete run,
// continues the killed one from its checkpoint, and ends with the same data as a sweep that was
// never stopped: no variation is run twice from the start, and no row is lost.
TEST(Sweep, KilledSweepContinuesWithoutRunningAnyVariationTwiceFromTheStart) {
  const fs::path dir = scratch("kill");
  const fs::path study = spacingStudy(dir);
  const std::string args = " sweep " + study.string() + kCoarse +
                           " --set time.end=6e-5 --checkpoint-seconds 1 --out ";
  // Runs go longest first; all three cost the same, so they go in study order.
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen((dir / "k1.log").c_str(), "w", stderr)) _exit(126);
    execl(kBin.c_str(), kBin.c_str(), "sweep", study.c_str(), "--dx", "0.4e-6", "--set",
          "output.interval=2e-6", "--set", "output.plots=false", "--threads", "1", "--set",
          "time.end=6e-5", "--checkpoint-seconds", "1", "--out", (dir / "k").c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Kill it once the second run has written a checkpoint of its own.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool second_checkpointed = false;
  while (std::chrono::steady_clock::now() < deadline && !second_checkpointed) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    int running = 0, with_checkpoint = 0;
    for (const char* v : {"l2_3um", "l2_5um", "l2_7um"}) {
      const fs::path d = dir / "k" / "spacing" / v;
      if (fs::exists(d / "diagnostics.h5") || fs::exists(d / "diagnostics.h5.part")) ++running;
      if (fs::exists(d / "checkpoint.h5") && !fs::exists(d / "diagnostics.h5")) ++with_checkpoint;
    }
    second_checkpointed = running >= 2 && with_checkpoint >= 1;
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  ASSERT_TRUE(second_checkpointed) << "the sweep never reached its second run's checkpoint";

  ASSERT_EQ(sh(kBin + args + (dir / "k").string() + " 2>" + (dir / "k2.log").string()), 0);
  ASSERT_EQ(sh(kBin + args + (dir / "whole").string() + " 2>" + (dir / "whole.log").string()), 0);
  const json sweep = readJson(dir / "k" / "sweep.json");
  int resumed = 0;
  for (const json& v : sweep["variations"]) {
    EXPECT_EQ(v["status"], "complete") << v.dump();
    int fresh = 0;
    for (const json& s : v["starts"]) {
      fresh += s == "fresh";
      resumed += s.get<std::string>().rfind("resumed at step", 0) == 0;
    }
    EXPECT_LE(fresh, 1) << v.dump();
    expectSameRun(dir / "k" / v["dir"].get<std::string>(), dir / "whole" / v["dir"].get<std::string>());
  }
  EXPECT_EQ(resumed, 1) << sweep.dump(1);
}

// A variation that fails is recorded with its cause, left alone on a rerun, and run again from
// the start only with --retry-failed.
TEST(Sweep, FailedVariationIsRecordedAndRetriedOnlyOnRequest) {
  const fs::path dir = scratch("failed");
  const fs::path study = dir / "s.toml";
  std::ofstream(study) << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"ok\"\n"
                       << "[[variation]]\nname = \"bad\"\n"
                       << "set = [\"health.max_density_deviation=1e-9\"]\n";
  const std::string cmd = kBin + " sweep " + study.string() + kCoarse + " --set time.end=1e-5 --out " +
                          (dir / "out").string() + " 2>>" + (dir / "log").string();
  EXPECT_EQ(sh(cmd), 3);  // a numerical failure in a variation: the sweep's exit code says so
  json sweep = readJson(dir / "out" / "sweep.json");
  ASSERT_EQ(statusOf(sweep, "bad"), "failed");
  ASSERT_EQ(statusOf(sweep, "ok"), "complete");
  const json bad = sweep["variations"][1];
  EXPECT_NE(bad["cause"].get<std::string>().find("diverged"), std::string::npos) << bad.dump();
  EXPECT_EQ(bad["starts"].size(), 1u);

  EXPECT_EQ(sh(cmd), 3);
  sweep = readJson(dir / "out" / "sweep.json");
  EXPECT_EQ(sweep["variations"][1]["starts"].size(), 1u) << "a failed variation ran again";
  EXPECT_EQ(sweep["variations"][0]["starts"].size(), 1u) << "a complete variation ran again";

  EXPECT_EQ(sh(cmd + " --retry-failed"), 3);
  sweep = readJson(dir / "out" / "sweep.json");
  ASSERT_EQ(sweep["variations"][1]["starts"].size(), 2u);
  EXPECT_EQ(sweep["variations"][1]["starts"][1], "fresh");
}

// Two studies whose variations resolve to the same scene run it once; the second folder links
// to the first.
TEST(Sweep, VariationsOfTheSameSceneRunOnce) {
  const fs::path dir = scratch("shared");
  for (const char* name : {"a", "b"})
    std::ofstream(dir / (std::string(name) + ".toml"))
        << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"base_" << name << "\"\n"
        << "set = [\"cells[1].bending_stiffness=5e-10\"]\n";  // the shipped value
  ASSERT_EQ(sh(kBin + " sweep " + (dir / "a.toml").string() + " " + (dir / "b.toml").string() + kCoarse +
               " --set time.end=1e-5 --out " + (dir / "out").string() + " 2>" + (dir / "log").string()), 0);
  const json sweep = readJson(dir / "out" / "sweep.json");
  ASSERT_EQ(sweep["variations"].size(), 2u);
  EXPECT_EQ(sweep["variations"][1]["same_as"], "a/base_a");
  EXPECT_EQ(sweep["variations"][1]["status"], "complete");
  EXPECT_TRUE(fs::is_symlink(dir / "out" / "b" / "base_b"));
  EXPECT_TRUE(fs::exists(dir / "out" / "b" / "base_b" / "diagnostics.h5"));
}

// A study swept on its own into the folder of another that has run the same scene (the shared
// two-cell case, one study at a time) does not run it again: its folder links to that run, and
// sweep.json names it. So does a second sweep of the study.
TEST(Sweep, SceneRunByAStudyOutsideTheSweepIsNotRunAgain) {
  const fs::path dir = scratch("shared_elsewhere");
  std::ofstream(dir / "a.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"base_a\"\n";
  std::ofstream(dir / "b.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"base_b\"\n"
                                << "set = [\"cells[1].bending_stiffness=5e-10\"]\n"  // the shipped value
                                << "[[variation]]\nname = \"y\"\nset = [\"cells[1].bending_stiffness=1e-9\"]\n";
  const std::string tail = kCoarse + " --set time.end=1e-5 --out " + (dir / "out").string() + " 2>>" +
                           (dir / "log").string();
  ASSERT_EQ(sh(kBin + " sweep " + (dir / "a.toml").string() + tail), 0) << "see " << dir / "log";
  for (int pass = 0; pass < 2; ++pass) {
    ASSERT_EQ(sh(kBin + " sweep " + (dir / "b.toml").string() + tail), 0) << "see " << dir / "log";
    const json sweep = readJson(dir / "out" / "sweep.json");
    std::map<std::string, json> runs;
    for (const json& v : sweep["variations"]) runs[v["study"].get<std::string>() + "/" + v["variation"].get<std::string>()] = v;
    ASSERT_EQ(runs.size(), 3u) << sweep.dump(1);
    EXPECT_EQ(runs["b/base_b"]["same_as"], "a/base_a") << "pass " << pass;
    EXPECT_EQ(runs["b/base_b"]["status"], "complete");
    EXPECT_FALSE(runs["b/base_b"].contains("starts")) << "b/base_b ran: " << sweep.dump(1);
    EXPECT_EQ(runs["a/base_a"]["starts"].size(), 1u);
    EXPECT_EQ(runs["b/y"]["starts"].size(), 1u) << "b/y ran again on pass " << pass;
    EXPECT_TRUE(fs::is_symlink(dir / "out" / "b" / "base_b"));
    EXPECT_TRUE(fs::exists(dir / "out" / "b" / "base_b" / "diagnostics.h5"));
  }
}

// A study that now runs longer (a later time.end, here in its top-level set) continues each
// complete run from its end instead of starting it again, bitwise the run straight to the new
// end (each old end is a row time, as in the shipped scenes: 2 x 1e-5 = 2e-5). A run it shared
// with another study through a link is copied first: the other study's run stays as it was.
TEST(Sweep, StudyRunLongerExtendsItsRunsFromTheirEnds) {
  const fs::path dir = scratch("extend");
  const std::string interval = " --set output.interval=1e-5";
  auto study = [&](const char* name, const char* end) {
    std::ofstream(dir / (std::string(name) + ".toml"))
        << "scene = \"" << kScene << "\"\nset = [\"time.end=" << end << "\"]\n[[variation]]\nname = \"base_"
        << name << "\"\n";
  };
  auto sweep = [&](const char* name, const fs::path& out) {
    return sh(kBin + " sweep " + (dir / (std::string(name) + ".toml")).string() + kCoarse + interval +
              " --out " + out.string() + " 2>>" + (dir / "log").string());
  };
  study("a", "2e-5");
  study("b", "2e-5");
  ASSERT_EQ(sweep("a", dir / "out"), 0) << "see " << dir / "log";
  ASSERT_EQ(sweep("b", dir / "out"), 0) << "see " << dir / "log";
  ASSERT_TRUE(fs::is_symlink(dir / "out" / "b" / "base_b"));
  const auto a_before = datasets(dir / "out" / "a" / "base_a" / "diagnostics.h5");

  study("b", "4e-5");
  for (int pass = 0; pass < 2; ++pass) {
    ASSERT_EQ(sweep("b", dir / "out"), 0) << "see " << dir / "log";
    const json rec = readJson(dir / "out" / "sweep.json");
    json b;
    for (const json& v : rec["variations"])
      if (v["study"] == "b") b = v;
    EXPECT_EQ(b["status"], "complete") << rec.dump(1);
    EXPECT_FALSE(b.contains("same_as")) << rec.dump(1);
    ASSERT_EQ(b["starts"].size(), 1u) << "pass " << pass << ": " << rec.dump(1);
    EXPECT_EQ(b["starts"][0].get<std::string>().rfind("extended from its end", 0), 0u) << rec.dump(1);
    EXPECT_DOUBLE_EQ(b["t"].get<double>(), 4e-5);
  }
  EXPECT_FALSE(fs::is_symlink(dir / "out" / "b" / "base_b"));
  EXPECT_TRUE(datasets(dir / "out" / "a" / "base_a" / "diagnostics.h5") == a_before)
      << "the other study's run changed";
  ASSERT_EQ(sweep("b", dir / "straight"), 0) << "see " << dir / "log";
  expectSameRun(dir / "out" / "b" / "base_b", dir / "straight" / "b" / "base_b");
}

// A study whose variation no longer shares the other study's scene (here another K_b) runs it in
// a folder of its own: the link to the other study's run goes, and that run is neither cleared
// nor replaced through it (a sweep before 2026-12-24 removed its diagnostics and checkpoint).
TEST(Sweep, VariationThatNoLongerSharesARunGetsItsOwnFolder) {
  const fs::path dir = scratch("unshare");
  std::ofstream(dir / "a.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"base_a\"\n";
  auto b = [&](const char* kb) {
    std::ofstream(dir / "b.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"base_b\"\n"
                                  << "set = [\"cells[1].bending_stiffness=" << kb << "\"]\n";
  };
  const std::string tail = kCoarse + " --set time.end=1e-5 --out " + (dir / "out").string() + " 2>>" +
                           (dir / "log").string();
  ASSERT_EQ(sh(kBin + " sweep " + (dir / "a.toml").string() + tail), 0) << "see " << dir / "log";
  b("5e-10");  // the shipped value: the same scene as a's
  ASSERT_EQ(sh(kBin + " sweep " + (dir / "b.toml").string() + tail), 0) << "see " << dir / "log";
  ASSERT_TRUE(fs::is_symlink(dir / "out" / "b" / "base_b"));
  const fs::path a_run = dir / "out" / "a" / "base_a";
  const auto a_diag = datasets(a_run / "diagnostics.h5"), a_ckpt = datasets(a_run / "checkpoint.h5");
  b("1e-9");
  ASSERT_EQ(sh(kBin + " sweep " + (dir / "b.toml").string() + tail), 0) << "see " << dir / "log";
  EXPECT_FALSE(fs::is_symlink(dir / "out" / "b" / "base_b"));
  EXPECT_TRUE(fs::exists(dir / "out" / "b" / "base_b" / "diagnostics.h5"));
  EXPECT_TRUE(datasets(a_run / "diagnostics.h5") == a_diag) << "a's run changed";
  EXPECT_TRUE(datasets(a_run / "checkpoint.h5") == a_ckpt) << "a's checkpoint changed";
  const json sweep = readJson(dir / "out" / "sweep.json");
  for (const json& v : sweep["variations"])
    if (v["study"] == "b") {
      EXPECT_FALSE(v.contains("same_as")) << v.dump();
      EXPECT_EQ(v["status"], "complete");
    }
}

// A sweep of one study and a later sweep of it with another into the same folder share its
// runs (both write DIR/<study>/<variation>); a run in the one-study layout of earlier versions
// (DIR/<variation>) is moved there, not started again.
TEST(Sweep, OneStudyAndThenSeveralIntoOneFolderRunNothingTwice) {
  const fs::path dir = scratch("layout");
  // Variation a/a: named like its study, so that its old folder holds its new one.
  std::ofstream(dir / "a.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"a\"\n";
  std::ofstream(dir / "b.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"y\"\n"
                                << "set = [\"cells[1].bending_stiffness=1e-9\"]\n";
  const std::string tail = kCoarse + " --set time.end=1e-5 --out " + (dir / "out").string() + " 2>>" +
                           (dir / "log").string();
  const std::string a = kBin + " sweep " + (dir / "a.toml").string();
  const std::string ab = a + " " + (dir / "b.toml").string();
  ASSERT_EQ(sh(a + tail), 0) << "see " << dir / "log";
  ASSERT_TRUE(fs::exists(dir / "out" / "a" / "a" / "diagnostics.h5"));
  ASSERT_EQ(sh(ab + tail), 0);
  json sweep = readJson(dir / "out" / "sweep.json");
  ASSERT_EQ(sweep["variations"].size(), 2u);
  EXPECT_EQ(sweep["variations"][0]["starts"].size(), 1u) << "a/a ran again: " << sweep.dump(1);
  EXPECT_EQ(sweep["variations"][1]["status"], "complete");

  // The layout of earlier versions: a's run in out/a; and a record left by an interrupted
  // attempt at it (fewer steps), which the complete folder's numbers replace.
  fs::rename(dir / "out" / "a" / "a", dir / "out" / "old");
  fs::remove(dir / "out" / "a");
  fs::rename(dir / "out" / "old", dir / "out" / "a");
  const json steps = sweep["variations"][0]["steps"];
  sweep["variations"][0]["steps"] = 1;
  std::ofstream(dir / "out" / "sweep.json") << sweep.dump(1);
  ASSERT_EQ(sh(ab + tail), 0);
  sweep = readJson(dir / "out" / "sweep.json");
  EXPECT_EQ(sweep["variations"][0]["steps"], steps);
  EXPECT_EQ(sweep["variations"][0]["status"], "complete");
  EXPECT_EQ(sweep["variations"][0]["starts"].size(), 1u) << "the moved run ran again: " << sweep.dump(1);
  EXPECT_TRUE(fs::exists(dir / "out" / "a" / "a" / "diagnostics.h5"));
  EXPECT_FALSE(fs::exists(dir / "out" / "a" / "diagnostics.h5"));
}

// The old layout of a study s whose first variation o is not named like it: out/o and out/s.
// Moved one after the other, out/s/o would land inside the old run folder out/s and be buried
// in out/s/s when that moves; both must reach their places and run nothing again. A sweep of
// another study into the same folder then keeps their records in sweep.json.
TEST(Sweep, OldLayoutWithAVariationNamedLikeItsStudyMovesEveryRunIntoPlace) {
  const fs::path dir = scratch("layout_two");
  std::ofstream(dir / "s.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"o\"\n"
                                << "set = [\"cells[1].bending_stiffness=1e-9\"]\n"
                                << "[[variation]]\nname = \"s\"\n";
  std::ofstream(dir / "t.toml") << "scene = \"" << kScene << "\"\n[[variation]]\nname = \"z\"\n";
  const std::string tail = kCoarse + " --set time.end=1e-5 --out " + (dir / "out").string() + " 2>>" +
                           (dir / "log").string();
  const std::string s = kBin + " sweep " + (dir / "s.toml").string();
  ASSERT_EQ(sh(s + tail), 0) << "see " << dir / "log";
  const fs::path out = dir / "out";
  fs::rename(out / "s" / "o", out / "o");
  fs::rename(out / "s" / "s", out / "old");
  fs::remove(out / "s");
  fs::rename(out / "old", out / "s");
  ASSERT_EQ(sh(s + tail), 0);
  json sweep = readJson(out / "sweep.json");
  ASSERT_EQ(sweep["variations"].size(), 2u);
  for (const json& v : sweep["variations"]) {
    EXPECT_EQ(v["status"], "complete") << v.dump(1);
    EXPECT_EQ(v["starts"].size(), 1u) << "ran again: " << v.dump(1);
    EXPECT_EQ(v["versions"], json::array({sweep["version"]})) << "each start names its binary";
  }
  EXPECT_TRUE(fs::exists(out / "s" / "o" / "diagnostics.h5"));
  EXPECT_TRUE(fs::exists(out / "s" / "s" / "diagnostics.h5"));
  EXPECT_FALSE(fs::exists(out / "s" / "s" / "o"));
  EXPECT_FALSE(fs::exists(out / "s" / "diagnostics.h5"));

  ASSERT_EQ(sh(kBin + " sweep " + (dir / "t.toml").string() + tail), 0);
  sweep = readJson(out / "sweep.json");
  ASSERT_EQ(sweep["variations"].size(), 3u) << sweep.dump(1);
  ASSERT_EQ(sweep["studies"].size(), 2u) << sweep.dump(1);
  std::set<std::string> names;
  for (const json& v : sweep["variations"])
    names.insert(v["study"].get<std::string>() + "/" + v["variation"].get<std::string>());
  EXPECT_EQ(names, (std::set<std::string>{"s/o", "s/s", "t/z"}));
}

// Studies that gain replicas after their one runs completed: each one run is the scene of
// replica 0 (lattice seed 0) and becomes it, keeping its record; a variation of another study
// that shared it (a link) shares replica r of it instead. Nothing runs twice.
TEST(Replicas, StudyThatGainsReplicasKeepsItsOneRunsAsReplicaZero) {
  const fs::path dir = scratch("gain_replicas");
  auto write = [&](const std::string& replicas) {
    std::ofstream(dir / "a.toml") << replicas << "scene = \"" << kScene
                                  << "\"\n[[variation]]\nname = \"x\"\n[[variation]]\nname = \"y\"\n"
                                  << "set = [\"cells[1].bending_stiffness=1e-9\"]\n";
    std::ofstream(dir / "b.toml") << replicas << "scene = \"" << kScene
                                  << "\"\n[[variation]]\nname = \"base\"\n";
  };
  const fs::path out = dir / "out";
  const std::string cmd = kBin + " sweep " + (dir / "a.toml").string() + " " +
                          (dir / "b.toml").string() + kCoarse + " --set time.end=1e-5 --out " +
                          out.string() + " 2>>" + (dir / "log").string();
  write("");
  ASSERT_EQ(sh(cmd), 0) << "see " << dir / "log";
  ASSERT_TRUE(fs::is_symlink(out / "b" / "base"));
  const json before = readJson(out / "sweep.json");
  write("replicas = 2\n");
  ASSERT_EQ(sh(cmd), 0) << "see " << dir / "log";
  const json sweep = readJson(out / "sweep.json");
  std::map<std::string, json> runs;
  for (const json& v : sweep["variations"])
    runs[v["study"].get<std::string>() + "/" + v["variation"].get<std::string>() + "/" +
         std::to_string(v.value("replica", -1))] = v;
  ASSERT_EQ(runs.size(), 6u) << sweep.dump(1);
  for (const char* kept : {"a/x/0", "a/y/0"}) {
    EXPECT_EQ(runs[kept]["status"], "complete") << kept;
    EXPECT_EQ(runs[kept]["starts"].size(), 1u) << kept << " ran again: " << runs[kept].dump(1);
  }
  EXPECT_EQ(runs["a/x/0"]["steps"], before["variations"][0]["steps"]);
  for (const char* added : {"a/x/1", "a/y/1"}) {
    EXPECT_EQ(runs[added]["status"], "complete") << added;
    EXPECT_EQ(runs[added]["starts"], json::array({"fresh"})) << added;
  }
  EXPECT_EQ(runs["b/base/0"]["same_as"], "a/x/replica_0");
  EXPECT_EQ(runs["b/base/1"]["same_as"], "a/x/replica_1");
  EXPECT_TRUE(fs::exists(out / "a" / "x" / "replica_0" / "diagnostics.h5"));
  EXPECT_FALSE(fs::exists(out / "a" / "x" / "diagnostics.h5"));
  EXPECT_FALSE(fs::exists(out / "a" / "x" / "replica_0" / "replica_0"));
  EXPECT_TRUE(fs::exists(out / "a" / "x" / "ensemble.h5"));
  EXPECT_FALSE(fs::is_symlink(out / "b" / "base"));
  EXPECT_TRUE(fs::is_symlink(out / "b" / "base" / "replica_1"));
  EXPECT_TRUE(fs::exists(out / "b" / "base" / "replica_1" / "diagnostics.h5"));
}

// The velocity of cell `c` in every row of RUN/diagnostics.h5 [m/s].
std::vector<double> velocities(const fs::path& run, int c) {
  H5::H5File f((run / "diagnostics.h5").string(), H5F_ACC_RDONLY);
  H5::DataSet ds = f.openDataSet("/cells/cell_" + std::to_string(c) + "/velocity_x");
  std::vector<double> v(ds.getSpace().getSimpleExtentNpoints());
  ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
  return v;
}

// rbcflow run --replicas 3: three runs whose resolved scenes differ only in the lattice seed
// (0, 1, 2), whose trajectories differ, but by far less than the physics moves them; and their
// ensemble beside them.
TEST(Replicas, RunWritesEachReplicaAndTheirEnsemble) {
  const fs::path dir = scratch("run_replicas");
  ASSERT_EQ(sh(kBin + " run " + kScene + kCoarse + " --set time.end=1e-5 --replicas 3 --out " +
               (dir / "r").string() + " 2>" + (dir / "log").string()), 0) << "see " << dir / "log";
  std::vector<std::string> scenes;
  for (int r = 0; r < 3; ++r) {
    const fs::path run = dir / "r" / ("replica_" + std::to_string(r));
    std::ifstream f(run / "scene.resolved.toml");
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("lattice_seed = " + std::to_string(r)), std::string::npos) << run;
    // Less the run id and the seed, the scenes are the same.
    text = std::regex_replace(text, std::regex("# Run [^\n]*\n|lattice_seed = \\d+"), "");
    scenes.push_back(text);
  }
  EXPECT_EQ(scenes[0], scenes[1]);
  EXPECT_EQ(scenes[0], scenes[2]);
  const std::vector<double> u0 = velocities(dir / "r" / "replica_0", 0),
                            u1 = velocities(dir / "r" / "replica_1", 0);
  ASSERT_EQ(u0.size(), u1.size());
  EXPECT_NE(u0.back(), u1.back()) << "a replica ran the reference's exact trajectory";
  // 1e-6 dx of the lattice moves a cell's velocity after 10 us by about 1e-4 of it (measured
  // 0.01 % at 20 us); 1e-2 would mean the perturbation is not far below the physics.
  EXPECT_LT(std::abs(u1.back() - u0.back()), 1e-2 * std::abs(u0.back()));
  ASSERT_TRUE(fs::exists(dir / "r" / "ensemble.h5"));
  H5::H5File f((dir / "r" / "ensemble.h5").string(), H5F_ACC_RDONLY);
  int replicas = 0;
  f.openAttribute("replicas").read(H5::PredType::NATIVE_INT, &replicas);
  EXPECT_EQ(replicas, 3);
  H5::DataSet mx = f.openDataSet("/cells/cell_0/velocity_x/max");
  std::vector<double> hi(mx.getSpace().getSimpleExtentNpoints());
  mx.read(hi.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(hi.size(), u0.size());
  // The file's m/s went through RunDiagnostics' mm/s and back: 1e-12 of slack for that rounding.
  EXPECT_GE(hi.back(), std::max(u0.back(), u1.back()) * (1 - 1e-12));
}

// run --replicas into a folder whose replica_0 holds another scene's run: refused with exit 2,
// naming it, as rbcflow run refuses another run's folder; --overwrite replaces it.
TEST(Replicas, RunRefusesAReplicaFolderOfAnotherRunUnlessOverwrite) {
  const fs::path dir = scratch("run_replicas_other");
  const std::string poiseuille = RBCFLOW_SOURCE_DIR "/assets/scenes/poiseuille.toml";
  ASSERT_EQ(sh(kBin + " run " + poiseuille + " --set time.end=2e-5 --set output.interval=0 --out " +
               (dir / "r" / "replica_0").string() + " 2>/dev/null"), 0);
  const std::string replicas = kBin + " run " + kScene + kCoarse +
                               " --set time.end=2e-6 --replicas 2 --out " + (dir / "r").string();
  EXPECT_EQ(sh(replicas + " 2>" + (dir / "log").string()), 2);
  std::ifstream f(dir / "log");
  const std::string log((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("replica_0 holds the output of another run"), std::string::npos) << log;
  EXPECT_EQ(sh(replicas + " --overwrite 2>/dev/null"), 0);
  EXPECT_TRUE(fs::exists(dir / "r" / "ensemble.h5"));
}

// replicas = 2 in a study: each variation is two jobs in DIR/<study>/<variation>/replica_<r>,
// recorded with their index in sweep.json, and ensemble.h5 is written beside them; a rerun runs
// nothing, also when the replicas are in the one-study layout of earlier versions.
TEST(Replicas, StudyVariationsRunAsReplicasWithAnEnsembleEach) {
  const fs::path dir = scratch("study_replicas");
  const fs::path study = dir / "s.toml";
  std::ofstream(study) << "scene = \"" << kScene << "\"\nreplicas = 2\nfindings = \"3.3\"\n"
                       << "[[variation]]\nname = \"near\"\nset = [\"cells[1].center=[6e-6, 4.8e-6]\"]\n"
                       << "[[variation]]\nname = \"far\"\nset = [\"cells[1].center=[8e-6, 4.8e-6]\", "
                          "\"domain.lattice_seed=10\"]\n";
  const std::string cmd = kBin + " sweep " + study.string() + kCoarse + " --set time.end=1e-5 --out " +
                          (dir / "out").string() + " 2>>" + (dir / "log").string();
  ASSERT_EQ(sh(cmd), 0) << "see " << dir / "log";
  const json sweep = readJson(dir / "out" / "sweep.json");
  ASSERT_EQ(sweep["variations"].size(), 4u);
  std::set<std::pair<std::string, int>> jobs;
  for (const json& v : sweep["variations"]) {
    EXPECT_EQ(v["status"], "complete") << v.dump();
    jobs.insert({v["variation"], v["replica"].get<int>()});
    EXPECT_EQ(v["dir"], "s/" + v["variation"].get<std::string>() + "/replica_" +
                            std::to_string(v["replica"].get<int>()));
  }
  EXPECT_EQ(jobs, (std::set<std::pair<std::string, int>>{{"near", 0}, {"near", 1}, {"far", 0}, {"far", 1}}));
  // A variation's own seed is where its replicas' seeds start: far's are 10 and 11, near's 0, 1.
  for (const auto& [variation, r, seed] : std::vector<std::tuple<std::string, int, int>>{
           {"near", 0, 0}, {"near", 1, 1}, {"far", 0, 10}, {"far", 1, 11}}) {
    std::ifstream scene(dir / "out" / "s" / variation / ("replica_" + std::to_string(r)) / "scene.resolved.toml");
    const std::string text((std::istreambuf_iterator<char>(scene)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("lattice_seed = " + std::to_string(seed) + " "), std::string::npos)
        << variation << " replica " << r;
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "s" / "near" / "ensemble.h5"));
  EXPECT_TRUE(fs::exists(dir / "out" / "s" / "far" / "ensemble.h5"));
  ASSERT_EQ(sh(cmd), 0);
  // The earlier one-study layout of far's replicas (DIR/far/replica_<r>): moved back, not rerun.
  fs::rename(dir / "out" / "s" / "far", dir / "out" / "far");
  ASSERT_EQ(sh(cmd), 0);
  EXPECT_FALSE(fs::exists(dir / "out" / "far"));
  EXPECT_TRUE(fs::exists(dir / "out" / "s" / "far" / "replica_1" / "diagnostics.h5"));
  EXPECT_TRUE(fs::exists(dir / "out" / "s" / "far" / "ensemble.h5"));
  const json rerun = readJson(dir / "out" / "sweep.json");  // kept: the loop reads into it
  for (const json& v : rerun["variations"])
    EXPECT_EQ(v["starts"].size(), 1u) << "ran again: " << v.dump();
  // The report: each variation once (the mean of its replicas, plotted with their band), every
  // replica in the runs table, and the rule that replicas decide by.
  ASSERT_EQ(sh(kBin + " report " + (dir / "out").string() + " --out " + (dir / "page" / "r.html").string() +
               " 2>" + (dir / "report.log").string()), 0) << "see " << dir / "report.log";
  std::ifstream f(dir / "page" / "r.html");
  const std::string html((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  for (const char* text : {"<td>near replica 0</td>", "<td>near replica 1</td>", "<td>far replica 1</td>",
                           "when each of the 2 replica sets", "Frames of <b>near (replica 0)"})
    EXPECT_NE(html.find(text), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "page" / "r_files" / "s" / "plots" / "di.png"));
}

// rbcflow bench --sensitivity on a coarse, short capillary: one row per case (each knob value
// that differs from the scene's, a finer spacing, three replicas), the reference's differences
// zero, and the replica spread present; a rerun continues the sweep and runs nothing.
TEST(Sensitivity, TablesEveryKnobAgainstTheReferenceAndTheReplicaSpread) {
  const fs::path dir = scratch("sensitivity");
  const std::string cmd = kBin + " bench --sensitivity " + kScene + " --dx 0.4e-6 --end 1e-5 "
                          "--set output.interval=2.5e-6 --set output.plots=false --threads 1 "
                          "--json --out " + (dir / "s").string();
  ASSERT_EQ(sh(cmd + " >" + (dir / "table.json").string() + " 2>" + (dir / "log").string()), 0)
      << "see " << dir / "log";
  std::ifstream f(dir / "table.json");
  std::map<std::string, json> rows;
  json spread;
  for (std::string line; std::getline(f, line);) {
    const json j = json::parse(line);
    if (j["case"] == "sensitivity") rows[j["name"]] = j;
    else if (j["case"] == "sensitivity_spread") spread = j;
  }
  // The shipped scene: sound-speed factor 40, cfl 1, h_factor 1.2; 0.4 um refines to 0.2 um,
  // the largest spacing of at most 0.3 um that divides 50 x 9.6 um.
  for (const char* name : {"reference", "sound_speed_factor_20", "sound_speed_factor_80", "cfl_0.5",
                           "dx_0.2um", "h_factor_1.5", "replica_1", "replica_2", "replica_3"}) {
    ASSERT_TRUE(rows.count(name)) << name;
    EXPECT_EQ(rows[name]["status"], "complete") << name;
    ASSERT_EQ(rows[name]["cells"].size(), 2u) << name;
    ASSERT_EQ(rows[name]["t"].size(), 4u);
  }
  EXPECT_EQ(rows.size(), 9u);
  EXPECT_DOUBLE_EQ(rows["reference"]["t"][3].get<double>(), 1e-5);
  EXPECT_GT(rows["dx_0.2um"]["particles"].get<double>(), 3.5 * rows["reference"]["particles"].get<double>());
  EXPECT_GT(rows["cfl_0.5"]["steps"].get<double>(), 1.9 * rows["reference"]["steps"].get<double>());
  for (const json& c : rows["reference"]["cells"])
    for (const json& d : c["di_diff"]) EXPECT_EQ(d.get<double>(), 0.0);
  // The replicas differ from each other, and the spread says by how much.
  ASSERT_EQ(spread["replicas"], 4);
  EXPECT_GT(spread["cells"][0]["velocity_x"][3].get<double>(), 0.0);
  EXPECT_NE(rows["replica_1"]["cells"][0]["velocity_x_diff"][3].get<double>(), 0.0);
  ASSERT_EQ(sh(cmd + " >/dev/null 2>" + (dir / "log2").string()), 0);
  const json rerun = readJson(dir / "s" / "sweep.json");  // kept: the loop reads into it
  for (const json& v : rerun["variations"])
    EXPECT_EQ(v["starts"].size(), 1u) << "ran again: " << v.dump();
}

// The report of a coarse sweep opens from disk in headless Chromium: the page loads, every image
// decodes, and the findings table has one row per finding of the study.
TEST(Report, OpensInAHeadlessBrowserWithEveryImageAndFinding) {
  const fs::path dir = scratch("report");
  // A study file whose name has a space and a non-ASCII letter: the page's links to its figures
  // (in a folder named after the study) must be percent-encoded byte by byte.
  const fs::path study = dir / "my spacing \xc3\xa9.toml";
  fs::rename(spacingStudy(dir), study);
  ASSERT_EQ(sh(kBin + " sweep '" + study.string() + "'" +
               " --dx 0.4e-6 --set output.interval=4e-6 --threads 1 --set time.end=2e-5 --out " +
               (dir / "out").string() + " 2>" + (dir / "sweep.log").string()), 0);
  ASSERT_EQ(sh(kBin + " report " + (dir / "out").string() + " --out " + (dir / "page" / "r.html").string() +
               " 2>" + (dir / "report.log").string()), 0);
  const json findings = readJson(dir / "page" / "r.json");
  ASSERT_EQ(findings["studies"].size(), 1u);
  const std::size_t n = findings["studies"][0]["findings"].size();
  EXPECT_EQ(n, 8u);  // §3.3 a-h

  // The flags of a closed network (no background connections) and a fresh profile.
  const std::string chromium =
      "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" + (dir / "profile").string() + " --virtual-time-budget=10000 ";
  const fs::path dom = dir / "dom.html";
  ASSERT_EQ(sh(chromium + "--dump-dom file://" + (dir / "page" / "r.html").string() + " >" +
               dom.string() + " 2>" + (dir / "chromium.log").string()), 0) << "see " << dir / "chromium.log";
  std::ifstream f(dom);
  const std::string html((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, std::regex("data-images=\"(\\d+)/(\\d+)\"")))
      << "the page's load handler did not run: " << dom;
  EXPECT_EQ(m[1], m[2]) << "images that did not load";
  EXPECT_GE(std::stoi(m[2]), 4 + 6);  // four plots and six frames
  std::size_t rows = 0;
  for (std::size_t p = html.find("<tr class=\"finding\">"); p != std::string::npos;
       p = html.find("<tr class=\"finding\">", p + 1))
    ++rows;
  EXPECT_EQ(rows, n);
  // The runs table names the binary of each start.
  EXPECT_NE(html.find("fresh (rbcflow "), std::string::npos);
  // And a screenshot of it, as a reader would see it.
  ASSERT_EQ(sh(chromium + "--window-size=1200,2000 --screenshot=" + (dir / "page.png").string() +
               " file://" + (dir / "page" / "r.html").string() + " >/dev/null 2>&1"), 0);
  EXPECT_GT(fs::file_size(dir / "page.png"), 10000u);
}
