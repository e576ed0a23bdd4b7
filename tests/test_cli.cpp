// The rbcflow command end to end: exit codes, output files, Ctrl-C.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace fs = std::filesystem;

namespace {

const std::string kBin = RBCFLOW_BINARY;
const std::string kScenes = std::string(RBCFLOW_SOURCE_DIR) + "/assets/scenes/";

int run(const std::string& args) {
  const int status = std::system((kBin + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_cli_" + name);
  fs::remove_all(p);
  return p;
}

std::string rootAttribute(const fs::path& file, const char* name) {
  H5::H5File f(file.string(), H5F_ACC_RDONLY);
  H5::Attribute a = f.openAttribute(name);
  std::string s;
  a.read(a.getStrType(), s);
  return s;
}

// Start `rbcflow args...` with stderr to `log`; optionally limit the size of any file it writes.
pid_t start(const std::vector<std::string>& args, const fs::path& log, rlim_t max_file = 0) {
  fs::create_directories(log.parent_path());
  const pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(log.c_str(), "w", stderr)) _exit(126);
    if (max_file > 0) {
      // Writes past the limit fail with EFBIG, as on a full disk (the signal is ignored).
      signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{max_file, max_file};
      setrlimit(RLIMIT_FSIZE, &limit);
    }
    std::vector<char*> argv{const_cast<char*>(kBin.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kBin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int exitCode(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string text(const fs::path& file) {
  std::ifstream f(file);
  return {std::istreambuf_iterator<char>(f), {}};
}

// The raw bytes of a dataset.
std::vector<char> datasetBytes(const fs::path& file, const char* name) {
  H5::H5File f(file.string(), H5F_ACC_RDONLY);
  H5::DataSet d = f.openDataSet(name);
  std::vector<char> bytes(d.getStorageSize());
  d.read(bytes.data(), d.getDataType());
  return bytes;
}

}  // namespace

TEST(Cli, RunWritesResolvedSceneAndDiagnosticsAndExitsZero) {
  const fs::path out = scratch("run");
  ASSERT_EQ(run("run " + kScenes + "couette.toml --set time.end=0.05 --out " + out.string()), 0);
  EXPECT_TRUE(fs::exists(out / "scene.resolved.toml"));
  ASSERT_TRUE(fs::exists(out / "diagnostics.h5"));
  EXPECT_EQ(rootAttribute(out / "diagnostics.h5", "status"), "complete");
  // The resolved scene repeats the run: it passes the checker as it is.
  EXPECT_EQ(run("check " + (out / "scene.resolved.toml").string()), 0);
}

// check names every step limit at rest, not only the binding one: in the default scene the
// membrane (2.963e-9 s) and acoustic (2.965e-9 s) limits are within 0.1 % of each other, the
// viscous one 2.5 times above (model values: 0.5 sqrt(m l0^2 / K_l), 0.35 h / (c0 + U),
// 0.125 h^2 rho / mu).
TEST(Cli, CheckPrintsEveryStepLimit) {
  const fs::path log = scratch("check_limits") / "log";
  fs::create_directories(log.parent_path());
  auto check = [&](const std::string& scene) {
    const int status = std::system((kBin + " check " + kScenes + scene + " > " + log.string()).c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(check("capillary_two_cells.toml"), 0);
  EXPECT_NE(text(log).find("  dt limits at rest [s]: acoustic 2.965e-09, viscous 7.38e-09, "
                           "body_force 1.732e-07, membrane 2.963e-09\n"),
            std::string::npos)
      << text(log);
  // The stenosis takes the acoustic step with the membrane in sub-steps; a fixed step is named.
  EXPECT_EQ(check("stenosis_two_cells.toml"), 0);
  EXPECT_NE(text(log).find("dt limit 3.86408e-09 s [acoustic]"), std::string::npos) << text(log);
  EXPECT_NE(text(log).find("membrane 2.963e-09 (x 2 sub-steps)\n"), std::string::npos) << text(log);
  EXPECT_EQ(check("stenosis_two_cells.toml --set time.dt=1e-9 --set time.membrane_substeps=1"), 0);
  EXPECT_NE(text(log).find("membrane 2.963e-09; time.dt = 1e-09 fixed"), std::string::npos) << text(log);
  // With membrane sub-steps the step follows the fluid's limits, and the count is printed.
  EXPECT_EQ(check("shear_s06.toml --set cells[0].stretching_stiffness=5e-8"), 0);
  EXPECT_NE(text(log).find("dt limit 7.38e-09 s [viscous]"), std::string::npos) << text(log);
  EXPECT_NE(text(log).find("viscous 7.38e-09, membrane 2.963e-09 (x 3 sub-steps)\n"),
            std::string::npos)
      << text(log);
}

TEST(Cli, BadSceneExitsTwoBeforeWritingAnything) {
  const fs::path out = scratch("bad");
  EXPECT_EQ(run("run " + kScenes + "couette.toml --set domain.dx=-1 --out " + out.string()), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("check /nonexistent/scene.toml"), 2);
  EXPECT_EQ(run("run"), 2);  // missing argument
}

// An unstable time step cannot be set from a scene (the checker rejects it), so the numerical
// failure is provoked by a density threshold below the deviation a starting flow produces.
TEST(Cli, NumericalFailureExitsThreeAndKeepsTheLastGoodState) {
  const fs::path out = scratch("diverge");
  const std::string set =
      " --set health.max_density_deviation=1e-12 --set health.check_interval=1";
  ASSERT_EQ(run("run " + kScenes + "couette.toml --set time.end=0.05" + set + " --out " +
                out.string()), 3);
  ASSERT_TRUE(fs::exists(out / "last_good.h5"));
  ASSERT_TRUE(fs::exists(out / "diagnostics.h5"));
  EXPECT_EQ(rootAttribute(out / "diagnostics.h5", "status").rfind("diverged: density deviation", 0),
            0u);
  // The message says what usually cures it, with this scene's values.
  EXPECT_NE(rootAttribute(out / "diagnostics.h5", "status").find("try: a stiffer fluid, sph.sound_speed_factor above"),
            std::string::npos) << rootAttribute(out / "diagnostics.h5", "status");
  // The last good state passes the checks a restart makes (every value finite, densities > 0):
  // the restart runs, and fails again as the first run did (exit 3, not 2).
  EXPECT_EQ(run("run --restart " + (out / "last_good.h5").string() + set), 3);
}

TEST(Cli, CtrlCStopsCleanlyWithValidFiles) {
  const fs::path out = scratch("sigint");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    freopen("/dev/null", "w", stderr);
    execl(kBin.c_str(), kBin.c_str(), "run", (kScenes + "poiseuille.toml").c_str(), "--set",
          "time.end=1000", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the run has started writing, then interrupt it.
  for (int k = 0; k < 200 && !fs::exists(out / "diagnostics.h5.part"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  ASSERT_TRUE(fs::exists(out / "diagnostics.h5"));
  EXPECT_FALSE(fs::exists(out / "diagnostics.h5.part"));
  EXPECT_EQ(rootAttribute(out / "diagnostics.h5", "status").rfind("interrupted", 0), 0u);
}

TEST(Cli, ValidateJsonPrintsOneObjectPerRow) {
  const std::string cmd = kBin + " validate couette --json --resolutions 20";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[1024];
  int rows = 0;
  bool steady = false;
  while (fgets(line, sizeof line, p)) {
    const std::string s(line);
    EXPECT_NE(s.find("\"case\":\"couette\""), std::string::npos) << s;
    EXPECT_NE(s.find("\"l2_rel\""), std::string::npos) << s;
    steady |= s.find("\"t\":\"steady\"") != std::string::npos;
    ++rows;
  }
  EXPECT_EQ(pclose(p), 0);
  EXPECT_EQ(rows, 5);  // four listed times and the steady state
  EXPECT_TRUE(steady);
}

// rbcflow shape --nodes: the rest shape at another node count, as cells[].nodes seeds it. At 44
// and 176 nodes the healthy shape's length stays within 1 % of the 88-node 7.62 um (measured:
// the rest shapes agree to 0.06 % in length, Cells.AtResolutionScalesNodesAndStiffnessesAndKeepsTheShape).
TEST(Cli, ShapeAtAnotherNodeCountReportsItsNodes) {
  for (int n : {44, 176}) {
    const std::string cmd = kBin + " shape --json --nodes " + std::to_string(n);
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    char line[1024];
    ASSERT_NE(fgets(line, sizeof line, p), nullptr);
    EXPECT_EQ(pclose(p), 0);
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["nodes"], n);
    EXPECT_NEAR(j["length"].get<double>(), 7.62e-6, 0.0762e-6) << n;
  }
  EXPECT_EQ(run("shape --nodes 8"), 2);  // bad input: below the 16 nodes cells[].nodes allows
}

// Output issue item 3: a run interrupted by Ctrl-C and continued with --restart ends bitwise
// where the uninterrupted run ends, with the same diagnostics rows and the same .vtp frames.
TEST(Cli, RestartAfterCtrlCGivesTheUninterruptedRunBitwise) {
  const fs::path whole = scratch("whole"), cut = scratch("cut");
  const std::string scene = kScenes + "poiseuille.toml";
  ASSERT_EQ(run("run " + scene + " --set time.end=1.2 --out " + whole.string()), 0);

  const pid_t pid = start({"run", scene, "--set", "time.end=1.2", "--out", cut.string()},
                          scratch("cut_log") / "log");
  for (int k = 0; k < 400 && !fs::exists(cut / "series.pvd"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGINT);
  ASSERT_EQ(exitCode(pid), 130) << "the run ended before it could be interrupted";
  ASSERT_EQ(rootAttribute(cut / "checkpoint.h5", "status"), "interrupted");
  ASSERT_EQ(run("run --restart " + (cut / "checkpoint.h5").string()), 0);

  for (const char* d : {"position", "velocity", "density", "pressure"})
    EXPECT_EQ(datasetBytes(whole / "checkpoint.h5", d), datasetBytes(cut / "checkpoint.h5", d)) << d;
  for (const char* d : {"/global/step", "/global/t", "/global/kinetic_energy", "/global/flow_rate"})
    EXPECT_EQ(datasetBytes(whole / "diagnostics.h5", d), datasetBytes(cut / "diagnostics.h5", d)) << d;
  EXPECT_EQ(text(whole / "series.pvd"), text(cut / "series.pvd"));
  for (const auto& e : fs::directory_iterator(whole / "vtk"))
    EXPECT_EQ(text(e.path()), text(cut / "vtk" / e.path().filename())) << e.path();
}

// SIGTERM (a batch system's stop, mpirun) and SIGHUP (a closed terminal) stop a run as Ctrl-C
// does: files closed and valid, checkpoint written, exit 130.
TEST(Cli, SigtermAndSighupStopARunLikeCtrlC) {
  for (int sig : {SIGTERM, SIGHUP}) {
    const fs::path cut = scratch("signal_" + std::to_string(sig));
    const pid_t pid = start({"run", kScenes + "poiseuille.toml", "--set", "time.end=1.2", "--out",
                             cut.string()}, scratch("signal_log") / "log");
    for (int k = 0; k < 400 && !fs::exists(cut / "series.pvd"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(pid, sig);
    ASSERT_EQ(exitCode(pid), 130) << "signal " << sig;
    EXPECT_EQ(rootAttribute(cut / "checkpoint.h5", "status"), "interrupted");
    EXPECT_EQ(rootAttribute(cut / "diagnostics.h5", "status").rfind("interrupted at", 0), 0u);
    EXPECT_FALSE(fs::exists(cut / "diagnostics.h5.part"));
  }
}

// After SIGKILL nothing is closed: the diagnostics journal written with each checkpoint keeps
// every row before it, so the restart from that checkpoint ends with every row of a run that was
// never stopped, bitwise.
TEST(Cli, RestartAfterSigkillKeepsEveryRowBeforeTheCheckpoint) {
  const fs::path whole = scratch("kill_whole"), cut = scratch("kill_cut");
  const std::string scene = kScenes + "poiseuille.toml";
  const std::vector<std::string> set = {"--set", "time.end=1.2", "--set", "output.checkpoint_interval=100"};
  std::string set_args;
  for (const std::string& a : set) set_args += " " + a;
  ASSERT_EQ(run("run " + scene + set_args + " --out " + whole.string()), 0);

  std::vector<std::string> args = {"run", scene, "--out", cut.string()};
  args.insert(args.end(), set.begin(), set.end());
  const pid_t pid = start(args, scratch("kill_log") / "log");
  for (int k = 0; k < 2000 && !fs::exists(cut / "checkpoint.h5"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  kill(pid, SIGKILL);
  ASSERT_EQ(exitCode(pid), -1) << "the run ended before it was killed";
  ASSERT_FALSE(fs::exists(cut / "diagnostics.h5"));  // never closed
  ASSERT_TRUE(fs::exists(cut / "diagnostics.h5.ckpt"));
  ASSERT_EQ(run("run --restart " + (cut / "checkpoint.h5").string()), 0);

  for (const char* d : {"/global/step", "/global/t", "/global/kinetic_energy", "/global/flow_rate"})
    EXPECT_EQ(datasetBytes(whole / "diagnostics.h5", d), datasetBytes(cut / "diagnostics.h5", d)) << d;
  EXPECT_EQ(text(whole / "series.pvd"), text(cut / "series.pvd"));
  EXPECT_FALSE(fs::exists(cut / "diagnostics.h5.ckpt"));  // a closed run needs no journal
}

// A run continued to a later end from its final checkpoint keeps every row, also the last one,
// written at time.end where k * output.interval misses it by a rounding error (3 x 0.15 < 0.45;
// before 2026-12-24 that row was lost), and its rows are those of the run straight to the later end up
// to that rounding in t.
TEST(Cli, RunContinuedPastItsEndKeepsItsLastRow) {
  const fs::path ext = scratch("extend"), whole = scratch("extend_whole");
  const std::string scene = kScenes + "poiseuille.toml --set output.interval=0.15";
  ASSERT_EQ(run("run " + scene + " --set time.end=0.45 --out " + ext.string()), 0);
  ASSERT_EQ(run("run --restart " + (ext / "checkpoint.h5").string() + " --set time.end=0.9"), 0);
  ASSERT_EQ(run("run " + scene + " --set time.end=0.9 --out " + whole.string()), 0);
  auto times = [](const fs::path& file) {
    H5::DataSet d = H5::H5File(file.string(), H5F_ACC_RDONLY).openDataSet("/global/t");
    std::vector<double> t(d.getSpace().getSimpleExtentNpoints());
    d.read(t.data(), H5::PredType::NATIVE_DOUBLE);
    return t;
  };
  const std::vector<double> a = times(ext / "diagnostics.h5"), b = times(whole / "diagnostics.h5");
  ASSERT_EQ(a.size(), 7u) << "rows lost or repeated";
  ASSERT_EQ(b.size(), 7u);
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_NEAR(a[i], b[i], 1e-12 * b[i]) << "row " << i;  // k x interval against time.end, rounded
}

// Output issue item 3: --restart refuses what is not a checkpoint, before writing anything.
TEST(Cli, RestartFromADamagedCheckpointExitsTwoWithTheReason) {
  const fs::path dir = scratch("restart_bad");
  fs::create_directories(dir);
  std::ofstream(dir / "checkpoint.h5") << "garbage";
  const fs::path log = dir / "log";
  EXPECT_EQ(exitCode(start({"run", "--restart", (dir / "checkpoint.h5").string()}, log)), 2);
  EXPECT_NE(text(log).find("checkpoint.h5: not an HDF5 file"), std::string::npos) << text(log);
  EXPECT_FALSE(fs::exists(dir / "diagnostics.h5"));
}

// Output issue item 8: an output folder that cannot be made is named, with exit 1.
TEST(Cli, UnwritableOutputFolderIsNamed) {
  const fs::path log = scratch("unwritable") / "log";
  fs::create_directories(log.parent_path());
  std::ofstream(log.parent_path() / "file") << "x";
  const fs::path out = log.parent_path() / "file" / "out";  // below a regular file
  EXPECT_EQ(exitCode(start({"run", kScenes + "couette.toml", "--out", out.string()}, log)), 1);
  EXPECT_NE(text(log).find(out.string()), std::string::npos) << text(log);
}

// Output issue item 8: a write that fails as on a full disk stops the run with exit 1 and a
// message naming the file. Files that were written completely keep their final names and stay
// valid (the index lists only complete frames); a file whose own write failed keeps its
// temporary name. The limits are measured sizes of this run's files: diagnostics.h5 46 kB,
// .vtp frames 8-17 kB, checkpoint.h5 58 kB.
TEST(Cli, FullDiskStopsTheRunAndLeavesValidFiles) {
  const std::vector<std::string> args = {"run", kScenes + "couette.toml", "--set", "time.end=0.05",
                                         "--out"};
  {
    // 50 kB: everything fits but the final checkpoint.
    const fs::path out = scratch("full_ckpt"), log = scratch("full_ckpt_log") / "log";
    auto a = args;
    a.push_back(out.string());
    EXPECT_EQ(exitCode(start(a, log, 50000)), 1);
    EXPECT_NE(text(log).find("checkpoint.h5.part: cannot write checkpoint"), std::string::npos)
        << text(log);
    ASSERT_TRUE(fs::exists(out / "diagnostics.h5"));
    EXPECT_EQ(rootAttribute(out / "diagnostics.h5", "status").rfind("output error", 0), 0u);
    EXPECT_FALSE(fs::exists(out / "checkpoint.h5"));
    const std::string index = text(out / "series.pvd");
    for (const auto& e : fs::directory_iterator(out / "vtk"))
      EXPECT_NE(index.find(e.path().filename().string()), std::string::npos) << e.path();
  }
  {
    // 20 kB: the diagnostics file itself cannot grow; it never takes its final name.
    const fs::path out = scratch("full_diag"), log = scratch("full_diag_log") / "log";
    auto a = args;
    a.push_back(out.string());
    EXPECT_EQ(exitCode(start(a, log, 20000)), 1);
    EXPECT_NE(text(log).find("diagnostics.h5.part: cannot write diagnostics"), std::string::npos)
        << text(log);
    EXPECT_FALSE(fs::exists(out / "diagnostics.h5"));
  }
}

// Output issue item 8: a restart does not continue the files of another scene's folder.
TEST(Cli, RestartIntoAnotherScenesFolderIsRefused) {
  const fs::path a = scratch("scene_a"), b = scratch("scene_b");
  ASSERT_EQ(run("run " + kScenes + "couette.toml --set time.end=0.03 --out " + a.string()), 0);
  ASSERT_EQ(run("run " + kScenes + "poiseuille.toml --set time.end=0.03 --set domain.length=5e-4 --out " + b.string()), 0);
  const fs::path log = scratch("scene_log") / "log";
  const std::string b_scene = text(b / "scene.resolved.toml");
  // Another run's folder: refused before anything is written, naming both runs.
  EXPECT_EQ(exitCode(start({"run", "--restart", (a / "checkpoint.h5").string(), "--set",
                            "time.end=0.06", "--out", b.string()}, log)), 2);
  EXPECT_NE(text(log).find("holds the output of run " + rootAttribute(b / "diagnostics.h5", "run_id")),
            std::string::npos) << text(log);
  EXPECT_NE(text(log).find(rootAttribute(a / "checkpoint.h5", "run_id")), std::string::npos) << text(log);
  // Even with --overwrite, files of another scene are not continued.
  EXPECT_EQ(exitCode(start({"run", "--restart", (a / "checkpoint.h5").string(), "--set",
                            "time.end=0.06", "--out", b.string(), "--overwrite"}, log)), 1);
  EXPECT_NE(text(log).find("written by another scene"), std::string::npos) << text(log);
  // The other run's files are untouched.
  EXPECT_EQ(rootAttribute(b / "diagnostics.h5", "status"), "complete");
  EXPECT_EQ(text(b / "scene.resolved.toml"), b_scene);
  // Its own folder refuses a changed fixed key (the edit policy of the table: the repulsion
  // range decides which lattice points are seeded), and continues with a later end time.
  EXPECT_EQ(exitCode(start({"run", "--restart", (a / "checkpoint.h5").string(), "--set",
                            "time.end=0.06", "--set", "repulsion.range=1e-6"}, log)), 1);
  EXPECT_NE(text(log).find("written by another scene (repulsion.range = 0.0 there, 1e-06 in the restart)"),
            std::string::npos) << text(log);
  EXPECT_EQ(run("run --restart " + (a / "checkpoint.h5").string() + " --set time.end=0.06"), 0);
}

// A run folder belongs to its run: a second run of the same scene, or a restart of another run
// of it, into a folder that holds a run is refused with exit 2 naming both, and its files are
// left as they were; --overwrite replaces it. Every file of a run carries its id.
TEST(Cli, AFolderHoldingAnotherRunOfTheSameSceneIsRefused) {
  const fs::path r1 = scratch("own_r1"), k2 = scratch("own_k2");
  const std::string scene = kScenes + "couette.toml --set time.end=0.03";
  ASSERT_EQ(run("run " + scene + " --out " + r1.string()), 0);
  ASSERT_EQ(run("run " + scene + " --out " + k2.string()), 0);
  const std::string id1 = rootAttribute(r1 / "diagnostics.h5", "run_id");
  const std::string id2 = rootAttribute(k2 / "diagnostics.h5", "run_id");
  EXPECT_NE(id1, id2);
  EXPECT_EQ(rootAttribute(r1 / "checkpoint.h5", "run_id"), id1);
  EXPECT_EQ(text(r1 / "scene.resolved.toml").rfind("# Run " + id1 + "\n", 0), 0u);
  const auto rows = datasetBytes(k2 / "diagnostics.h5", "/global/step");
  const fs::path log = scratch("own_log") / "log";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", "--restart", (r1 / "checkpoint.h5").string(), "--set",
                                 "time.end=0.06", "--out", k2.string()},
        std::vector<std::string>{"run", kScenes + "couette.toml", "--set", "time.end=0.03", "--out", k2.string()}}) {
    EXPECT_EQ(exitCode(start(args, log)), 2);
    EXPECT_NE(text(log).find("holds the output of run " + id2), std::string::npos) << text(log);
    EXPECT_EQ(datasetBytes(k2 / "diagnostics.h5", "/global/step"), rows);
    EXPECT_EQ(rootAttribute(k2 / "diagnostics.h5", "run_id"), id2);
  }
  // Its own folder continues; --overwrite replaces another's.
  EXPECT_EQ(run("run --restart " + (r1 / "checkpoint.h5").string() + " --set time.end=0.06"), 0);
  EXPECT_EQ(rootAttribute(r1 / "diagnostics.h5", "run_id"), id1);
  EXPECT_EQ(run("run " + scene + " --out " + k2.string() + " --overwrite"), 0);
  EXPECT_NE(rootAttribute(k2 / "diagnostics.h5", "run_id"), id2);
}

// Output issue, "done when": a run with cells and --movie leaves a .pvd series, diagnostics.h5,
// PNG frames, an .mp4 and the plots; a restart continues the frame numbering.
TEST(Cli, MovieRunWritesFramesMovieAndPlotsAndRestartContinuesThem) {
  const fs::path out = scratch("movie_run");
  fs::create_directories(out);
  // A small cell (r_c = 1.95 um) in a 10 x 7 um channel, driven by a body force.
  std::ofstream(out / "cell.toml") << R"(
[scene]
name = "small_cell"
[domain]
length = 1e-5
height = 7e-6
dx = 2e-7
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[drive]
body_force = [2e4, 0.0]
[sph]
expected_speed = 0.02
[time]
end = 2e-6
[output]
interval = 5e-7
[[cells]]
center = [5e-6, 3.5e-6]
radius = 1.95e-6
)";
  const fs::path log = out / "log";
  ASSERT_EQ(exitCode(start({"run", (out / "cell.toml").string(), "--movie", "--out",
                            (out / "run").string()}, log)), 0) << text(log);
  const fs::path run_dir = out / "run";
  for (const char* f : {"series.pvd", "diagnostics.h5", "movie.mp4", "checkpoint.h5",
                        "plots/di.png", "plots/velocity.png", "plots/dp.png"})
    EXPECT_TRUE(fs::exists(run_dir / f)) << f;
  // One cell has no next cell: no distance plot, and the run says so.
  EXPECT_FALSE(fs::exists(run_dir / "plots/distance.png"));
  EXPECT_NE(text(log).find("distance.png not written"), std::string::npos) << text(log);
  // Rows at t = 0, 0.5, 1, 1.5, 2 us: five frames, numbered from 0.
  EXPECT_TRUE(fs::exists(run_dir / "frames/frame_000004.png"));
  EXPECT_FALSE(fs::exists(run_dir / "frames/frame_000005.png"));
  // Continued to 3 us: frames 5 and 6 follow (the row at 2 us is written again as frame 4).
  ASSERT_EQ(exitCode(start({"run", "--restart", (run_dir / "checkpoint.h5").string(), "--set",
                            "time.end=3e-6"}, log)), 0) << text(log);
  EXPECT_TRUE(fs::exists(run_dir / "frames/frame_000006.png"));
  EXPECT_FALSE(fs::exists(run_dir / "frames/frame_000007.png"));
}

// Cells issue, "speed against error": one row per spacing, each cell rescaled with it, and the
// differences taken to the finest spacing (zero there). 2 us of the single-cell capillary, a
// sweep of one run per spacing in --out.
TEST(Cli, BenchConvergencePrintsOneRowPerSpacingWithDifferencesToTheFinest) {
  const fs::path out = scratch("bench_convergence");
  const std::string cmd = kBin + " bench --convergence --dx 4e-7 3e-7 --end 2e-6 --json --threads 1 --out " +
                          out.string() + " 2>" + out.string() + ".log";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[4096];
  std::vector<nlohmann::json> rows;
  while (fgets(line, sizeof line, p)) rows.push_back(nlohmann::json::parse(line));
  EXPECT_EQ(pclose(p), 0);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["case"], "convergence");
  EXPECT_EQ(rows[0]["nodes"], 44);  // 88 x 0.2 / 0.4
  EXPECT_EQ(rows[1]["nodes"], 59);  // 88 x 0.2 / 0.3 = 58.7
  EXPECT_GT(rows[1]["particles"].get<int>(), rows[0]["particles"].get<int>());
  for (int k = 0; k < 2; ++k) {
    // At 1 and 2 us the cell still stands upright: DI near its rest value 0.28.
    EXPECT_NEAR(rows[0]["di"][k].get<double>(), 0.28, 0.03);
    EXPECT_EQ(rows[1]["di_diff"][k].get<double>(), 0.0);
    EXPECT_EQ(rows[1]["velocity_diff"][k].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(rows[0]["di_diff"][k].get<double>(),
                     rows[0]["di"][k].get<double>() - rows[1]["di"][k].get<double>());
  }
  EXPECT_EQ(rows[0]["leaks"], 0);
  // Each spacing is a run folder of the sweep, with its record.
  EXPECT_TRUE(fs::is_regular_file(out / "dx_0.4um" / "diagnostics.h5"));
  EXPECT_TRUE(fs::is_regular_file(out / "sweep.json"));
}

// The timing's JSON: every stage's seconds and nanoseconds per fluid particle-step, and the
// pairs per particle. The stages are timed inside the step, so their sum is at most the step's
// total. On the lattice a cluster of 2 x 2 particles (2 dx wide) meets the 8 clusters around it
// within 2h + skin = 2.7 dx and none beyond, so it lists half of them and itself: 5 cluster pairs
// of 16 lanes per 4 particles, 20 per particle; columns that do not split the channel into whole
// clusters move that a little either way, 16 to 26 allowed. The Verlet lists of a channel without
// cells hold only wall neighbours: on the lattice the first row of 50 lists 8 of its wall, the
// second 3, so 0.44 per particle, and the skin adds the next ones (0.9 measured).
TEST(Cli, BenchJsonGivesEachStagesCostPerParticleStepAndThePairsPerParticle) {
  const std::string cmd = kBin + " bench --steps 10 --threads 1 --output-every 0 --no-capillary --json";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char line[8192];
  ASSERT_NE(fgets(line, sizeof line, p), nullptr);
  const nlohmann::json j = nlohmann::json::parse(line);
  while (fgets(line, sizeof line, p)) {
  }
  EXPECT_EQ(pclose(p), 0);
  ASSERT_EQ(j["case"], "poiseuille-12800");
  ASSERT_EQ(j["stage_ns_per_particle_step"].size(), j["stages"].size());
  double sum = 0;
  for (const auto& [name, ns] : j["stage_ns_per_particle_step"].items()) {
    EXPECT_GE(ns.get<double>(), 0.0) << name;
    EXPECT_DOUBLE_EQ(ns.get<double>(), 1e9 * j["stages"][name].get<double>() / (12800.0 * 10)) << name;
    sum += ns.get<double>();
  }
  EXPECT_LE(sum, j["ns_per_particle_step"].get<double>());
  EXPECT_GT(j["pairs_per_particle"].get<double>(), 16.0);
  EXPECT_LT(j["pairs_per_particle"].get<double>(), 26.0);
  EXPECT_GT(j["list_pairs_per_particle"].get<double>(), 0.3);
  EXPECT_LT(j["list_pairs_per_particle"].get<double>(), 2.0);
}

// A spacing that does not divide the channel is named with the scene check's reason, exit 2.
TEST(Cli, BenchConvergenceRefusesASpacingThatDoesNotFitTheChannel) {
  const fs::path log = scratch("bench_bad_dx") / "log";
  EXPECT_EQ(exitCode(start({"bench", "--convergence", "--dx", "3.5e-7", "--end", "1e-6"}, log)), 2);
  const std::string err = text(log);
  EXPECT_NE(err.find("dx = 3.5e-07 m"), std::string::npos) << err;
  EXPECT_NE(err.find("height / dx = 27.43"), std::string::npos) << err;
  EXPECT_NE(err.find("not a whole number"), std::string::npos) << err;
}

// rbcflow run --dx: the scene at another spacing, its membrane rescaled (atResolution), and the
// resolved scene says so, so that the run can be repeated from it.
TEST(Cli, RunAtAnotherSpacingRescalesTheCellsInTheResolvedScene) {
  const fs::path out = scratch("run_dx");
  ASSERT_EQ(run("run " + kScenes + "capillary_one_cell.toml --dx 4e-7 --set time.end=1e-6 --set output.interval=0 --out " +
                out.string()),
            0);
  const std::string resolved = text(out / "scene.resolved.toml");
  EXPECT_NE(resolved.find("dx = 4e-07"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("nodes = 44"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("bending_stiffness = 2.5e-10"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("stretching_stiffness = 1e-07"), std::string::npos) << resolved;
  EXPECT_EQ(run("check " + (out / "scene.resolved.toml").string()), 0);
  EXPECT_EQ(run("run --restart " + (out / "checkpoint.h5").string() + " --dx 2e-7"), 2);
}

namespace {

// Wait until `file` names its holder (the first writer has taken its folder's lock); false after
// 60 s.
bool waitForHolder(const fs::path& file) {
  for (int k = 0; k < 600; ++k) {
    if (!text(file).empty()) return true;
    usleep(100000);
  }
  return false;
}

}  // namespace

// One writer per folder: while a run writes a folder, a second run into it is refused with exit
// 2 naming the first (host, pid), before it writes anything; the first's output is then the same,
// dataset for dataset, as a run alone. Before, the second truncated the first's diagnostics.
TEST(Cli, ASecondRunIntoAFolderBeingWrittenIsRefusedNamingTheFirst) {
  const fs::path dir = scratch("lock_run");
  const std::vector<std::string> scene = {"run", kScenes + "capillary_two_cells.toml", "--dx", "4e-7",
                                          "--set", "time.end=4e-5", "--set", "output.interval=1e-5",
                                          "--set", "output.vtk=false", "--set", "output.plots=false"};
  auto into = [&](const fs::path& out) {
    std::vector<std::string> a = scene;
    a.insert(a.end(), {"--out", out.string()});
    return a;
  };
  const pid_t first = start(into(dir / "shared"), dir / "first.log");
  ASSERT_TRUE(waitForHolder(dir / "shared" / ".rbcflow.lock")) << text(dir / "first.log");
  const pid_t second = start(into(dir / "shared"), dir / "second.log");
  EXPECT_EQ(exitCode(second), 2);
  const std::string err = text(dir / "second.log");
  EXPECT_NE(err.find("is being written by another rbcflow (run on "), std::string::npos) << err;
  EXPECT_NE(err.find("pid " + std::to_string(first)), std::string::npos) << err;
  ASSERT_EQ(exitCode(first), 0) << text(dir / "first.log");
  // The lock is released with the run: a run alone, then the same into the shared folder again.
  EXPECT_TRUE(text(dir / "shared" / ".rbcflow.lock").empty());
  ASSERT_EQ(exitCode(start(into(dir / "alone"), dir / "alone.log")), 0);
  for (const char* name : {"/cells/cell_0/di", "/cells/cell_1/velocity_x", "/global/flow_rate"})
    EXPECT_EQ(datasetBytes(dir / "shared" / "diagnostics.h5", name),
              datasetBytes(dir / "alone" / "diagnostics.h5", name)) << name;
}

// The same for sweeps: a second sweep into a sweep folder that another is writing is refused,
// naming it; the first completes. A lock file left by a process that died is taken over.
TEST(Cli, ASecondSweepIntoAFolderBeingWrittenIsRefused) {
  const fs::path dir = scratch("lock_sweep");
  fs::create_directories(dir);
  std::ofstream(dir / "st.toml") << "scene = \"" << kScenes << "capillary_two_cells.toml\"\n"
                                 << "[[variation]]\nname = \"a\"\nset = [\"time.end=4e-5\", "
                                    "\"output.vtk=false\", \"output.plots=false\"]\n";
  const std::vector<std::string> sweep = {"sweep", (dir / "st.toml").string(), "--dx", "4e-7",
                                          "--threads", "1", "--out", (dir / "out").string()};
  const pid_t first = start(sweep, dir / "first.log");
  ASSERT_TRUE(waitForHolder(dir / "out" / ".rbcflow.lock")) << text(dir / "first.log");
  EXPECT_EQ(exitCode(start(sweep, dir / "second.log")), 2);
  const std::string err = text(dir / "second.log");
  EXPECT_NE(err.find("is being written by another rbcflow (sweep on "), std::string::npos) << err;
  ASSERT_EQ(exitCode(first), 0) << text(dir / "first.log");
  EXPECT_NE(text(dir / "out" / "sweep.json").find("\"complete\""), std::string::npos);
  // A holder that is gone (its line left behind, nobody holding the lock) is taken over.
  std::ofstream(dir / "out" / ".rbcflow.lock") << "sweep on elsewhere, pid 1, since then\n";
  EXPECT_EQ(exitCode(start(sweep, dir / "third.log")), 0);
  EXPECT_NE(text(dir / "third.log").find("took over the folder's lock of sweep on elsewhere"),
            std::string::npos) << text(dir / "third.log");
}
