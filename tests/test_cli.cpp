// The rbcflow command end to end: exit codes, output files, Ctrl-C.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <chrono>
#include <cstdlib>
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
