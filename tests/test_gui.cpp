// The interactive mode: the panel's model (spacings, slider ranges, plot history), the script
// parser, the view thread, several edits as one, and `rbcflow gui` end to end under Xvfb (a
// script and a real key press drive it; the screenshot and the solver's state are checked).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "app/interactive/gui_model.hpp"
#include "app/interactive/gui_script.hpp"
#include "app/interactive/sim_worker.hpp"
#include "app/interactive/view_renderer.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_parse.hpp"
#include "tests/test_scenes.hpp"
#include "tests/test_xvfb.hpp"

using namespace rbcflow;
using namespace rbcflow::app;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

// Long enough for a loaded machine; a passing test never waits this long.
constexpr auto kTimeout = 60s;

const std::string kBin = RBCFLOW_BINARY;
const std::string kScenes = std::string(RBCFLOW_SOURCE_DIR) + "/assets/scenes/";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_gui_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void writeFile(const fs::path& file, const std::string& s) {
  std::ofstream f(file);
  f << s;
}

SceneSpec parsed(const std::string& file, const std::vector<std::string>& overrides = {}) {
  ParseResult r = parseSceneFile(file, overrides);
  EXPECT_TRUE(r.ok());
  return *r.spec;
}

// Two small cells (r_c = 1.95 um) in a 20 x 7 um periodic channel driven by an inlet pressure:
// the two-cell set-up of the paper at a quarter of its particles, for tests that run a window.
const char* kTwoSmallCells = R"(
[scene]
name = "gui_two_small_cells"
[domain]
length = 2e-5
height = 7e-6
dx = 2e-7
[boundary.left]
type = "periodic"
[boundary.right]
type = "periodic"
[boundary.bottom]
type = "wall"
[boundary.top]
type = "wall"
[drive]
mode = "inlet_band"
pressure_drop = 200.0
band_width = 1e-6
[sph]
expected_speed = 0.03
[time]
end = 1e-3
dt = 0.0
[output]
interval = 1e-5
[[cells]]
center = [4e-6, 3.5e-6]
radius = 1.95e-6
[[cells]]
center = [9e-6, 3.5e-6]
radius = 1.95e-6
)";

}  // namespace

// l1 is the first centre's x, l2 the centre distance; the assignments move only cells that
// change and read back to exactly the spacings asked for.
TEST(GuiModel, SpacingsAndTheAssignmentsThatSetThem) {
  const SceneSpec s = parsed(kScenes + "capillary_two_cells.toml");
  const std::vector<double> l = cellSpacings(s);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_DOUBLE_EQ(l[0], 3e-6);
  EXPECT_DOUBLE_EQ(l[1], 5e-6);
  EXPECT_TRUE(spacingAssignments(s, l).empty());

  const std::vector<std::string> a = spacingAssignments(s, {3e-6, 4e-6});
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], "cells[1].center=[7e-06, 4.8e-06]");
  const SceneSpec moved = parsed(kScenes + "capillary_two_cells.toml", a);
  EXPECT_DOUBLE_EQ(cellSpacings(moved)[1], 4e-6);

  // Moving the first cell moves the second with it (the spacing l2 is kept).
  const std::vector<std::string> b = spacingAssignments(s, {4e-6, 5e-6});
  ASSERT_EQ(b.size(), 2u);
  const SceneSpec both = parsed(kScenes + "capillary_two_cells.toml", b);
  EXPECT_DOUBLE_EQ(both.cells[0].center.x(), 4e-6);
  EXPECT_DOUBLE_EQ(both.cells[1].center.x(), 9e-6);
  EXPECT_EQ(assignment("cells[1].bending_stiffness", 2.5e-8), "cells[1].bending_stiffness=2.5e-08");
}

// Every slider lies inside its key's range, so no slider position is a value the scene file
// would reject for that key; K_b spans 0.001 to 50 x the healthy value on a log scale.
TEST(GuiModel, SliderRangesLieInsideTheKeyRanges) {
  int sliders = 0;
  for (const ParamInfo& p : sceneParams()) {
    if (!p.slider.valid()) continue;
    ++sliders;
    EXPECT_EQ(p.type, ParamType::Double) << p.key;
    EXPECT_TRUE(p.range.contains(p.slider.min)) << p.key;
    EXPECT_TRUE(p.range.contains(p.slider.max)) << p.key;
    EXPECT_FALSE(checkParamValue(p, p.slider.min)) << p.key;
    EXPECT_FALSE(checkParamValue(p, p.slider.max)) << p.key;
  }
  EXPECT_GE(sliders, 4);
  const ParamInfo* kb = findSceneParam("cells[].bending_stiffness");
  EXPECT_TRUE(kb->slider.log);
  EXPECT_DOUBLE_EQ(kb->slider.min, 1e-3 * kHealthyBendingStiffness);
  EXPECT_DOUBLE_EQ(kb->slider.max, 50 * kHealthyBendingStiffness);
  EXPECT_TRUE(findSceneParam("cells[].radius")->slider.valid());
  EXPECT_TRUE(findSceneParam("cells[].area_ratio")->slider.valid());
  EXPECT_TRUE(findSceneParam("drive.pressure_drop")->slider.valid());
}

// The plot history keeps one sample per time, starts afresh on a rebuild or a reset, and past
// its capacity halves its density while keeping the first and the newest sample.
TEST(GuiModel, HistoryIsPerBuildAndBounded) {
  CellHistory h(8);
  FrameSnapshot f;
  f.cells.resize(2);
  for (int i = 0; i < 20; ++i) {
    f.t = i * 1e-6;
    f.cells[0].di = i;
    f.cells[1].velocity = {2.0 * i, 0};
    h.add(1, f);
    h.add(1, f);  // a second publish of the same state adds nothing
  }
  ASSERT_EQ(h.cells(), 2u);
  EXPECT_LE(h.t().size(), 8u);
  EXPECT_GE(h.t().size(), 4u);
  EXPECT_DOUBLE_EQ(h.t().front(), 0.0);
  EXPECT_DOUBLE_EQ(h.t().back(), 19e-6);
  EXPECT_DOUBLE_EQ(h.di(0).back(), 19.0);
  EXPECT_DOUBLE_EQ(h.u(1).back(), 38.0);
  for (std::size_t i = 0; i < h.t().size(); ++i) EXPECT_DOUBLE_EQ(h.di(0)[i], h.t()[i] * 1e6);

  f.t = 0;
  h.add(2, f);  // rebuilt
  EXPECT_EQ(h.t().size(), 1u);
  f.t = 5e-6;
  h.add(2, f);
  f.t = 1e-6;
  h.add(2, f);  // reset within the same build: time went back
  EXPECT_EQ(h.t().size(), 1u);
}

TEST(GuiScript, ParsesEveryActionAndNamesBadLines) {
  const ScriptResult ok = parseGuiScriptString(
      "# demo\nrun\nwait 0.5\nwait_time 2e-6\nset cells[1].bending_stiffness=2.5e-8  # x50\n"
      "spacing 3e-6 4e-6\ncolor_by pressure\nscreenshot a.png\nrecord_start rec\nrecord_stop\n"
      "save_scene s.toml\ndiagnostics d.json\npause\nstep\nreset\nquit\n",
      "demo.txt");
  ASSERT_TRUE(ok.ok()) << ok.errors[0].format();
  ASSERT_EQ(ok.actions.size(), 15u);
  EXPECT_EQ(ok.actions[0].verb, ScriptVerb::Run);
  EXPECT_EQ(ok.actions[0].name, "run");
  EXPECT_EQ(ok.actions[0].line, 2);
  EXPECT_DOUBLE_EQ(ok.actions[2].numbers[0], 2e-6);
  EXPECT_EQ(ok.actions[3].args[0], "cells[1].bending_stiffness=2.5e-8");
  EXPECT_EQ(ok.actions[4].numbers, (std::vector<double>{3e-6, 4e-6}));

  const ScriptResult bad = parseGuiScriptString(
      "run\nsett x=1\nwait\nwait soon\nset radius\nspacing 1e-6 -2e-6\nquit now\n", "bad.txt");
  ASSERT_EQ(bad.errors.size(), 6u);
  const std::vector<std::string> expected = {
      "bad.txt:2:1: unknown action 'sett'; expected one of",
      "bad.txt:3:1: wait takes 1 argument, got 0",
      "bad.txt:4:1: wait: 'soon' is not a non-negative number",
      "bad.txt:5:1: set expects KEY=VALUE, got 'radius'",
      "bad.txt:6:1: spacing: '-2e-6' is not a non-negative number",
      "bad.txt:7:1: quit takes 0 arguments, got 1",
  };
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(bad.errors[i].format().rfind(expected[i], 0), 0u) << bad.errors[i].format();
  EXPECT_EQ(parseGuiScript("/nonexistent/script.txt").errors.at(0).format(),
            "/nonexistent/script.txt: cannot read the script file: No such file or directory");
}

// A script is read as a scene file is: a regular file of at most 4 MB (/dev/zero was read until
// memory ran out, a FIFO hung the window, a folder was an empty script), and a wait is bounded
// (1e10 s overflowed the clock's nanoseconds and was skipped at once).
TEST(GuiScript, OnlyARegularFileIsReadAndAWaitIsBounded) {
  for (const char* path : {"/dev/zero", "/tmp"}) {
    const ScriptResult r = parseGuiScript(path);
    ASSERT_EQ(r.errors.size(), 1u) << path;
    EXPECT_NE(r.errors[0].format().find("cannot read the script file: "), std::string::npos) << path;
  }
  const std::string fifo = "/tmp/rbcflow_gui_script_fifo";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(parseGuiScript(fifo).errors.size(), 1u);  // refused without opening it: no hang
  ::unlink(fifo.c_str());
  const ScriptResult r = parseGuiScriptString("wait 3600\nwait 1e10\n", "w.txt");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].format(), "w.txt:2:1: wait: 1e10 s is more than the 3600 s a script may wait");
  EXPECT_EQ(r.actions.size(), 1u);
}

// One table of verbs: every ScriptVerb has exactly one row, and each row's name parses back to
// its verb (the window's switch names every ScriptVerb, or the build fails: -Werror=switch).
TEST(GuiScript, EveryVerbHasOneRowAndParsesToItself) {
  std::set<int> seen;
  for (const ScriptVerbInfo& v : scriptVerbs()) {
    EXPECT_TRUE(seen.insert(int(v.verb)).second) << v.name;
    std::string line = v.name;
    for (int k = 0; k < std::max(v.words, 1) && v.words != 0; ++k) line += v.verb == ScriptVerb::Set ? " a=1" : " 1";
    const ScriptResult r = parseGuiScriptString(line + "\n", "verbs.txt");
    ASSERT_TRUE(r.ok()) << line << ": " << r.errors[0].format();
    EXPECT_EQ(r.actions.at(0).verb, v.verb) << v.name;
  }
  EXPECT_EQ(seen.size(), std::size_t(ScriptVerb::Quit) + 1);
}

// Moving two cells is judged on where both end up: moving the trailing cell onto the leading
// one's place alone is refused (overlap); moving both in one edit is one rebuild.
TEST(Worker, SeveralAssignmentsAreOneEdit) {
  const fs::path dir = scratch("several");
  writeFile(dir / "scene.toml", kTwoSmallCells);
  SimWorker w(parsed((dir / "scene.toml").string()));
  const CommandResult alone = w.set("cells[0].center=[9e-6, 3.5e-6]").get();
  EXPECT_FALSE(alone.ok);
  EXPECT_EQ(w.latest()->build, 1u);

  const CommandResult both = w.set(std::vector<std::string>{"cells[0].center=[9e-6, 3.5e-6]",
                                                            "cells[1].center=[1.4e-5, 3.5e-6]"})
                                 .get();
  ASSERT_TRUE(both.ok) << both.errors.at(0).format();
  EXPECT_TRUE(both.rebuilt);
  const auto p = w.waitFor(both.sequence, kTimeout);
  EXPECT_EQ(p->build, 2u);
  EXPECT_DOUBLE_EQ(p->scene->cells[0].center.x(), 9e-6);
  EXPECT_DOUBLE_EQ(p->scene->cells[1].center.x(), 1.4e-5);
  EXPECT_NEAR(p->frame.cells[0].centroid.x(), 9e-6, 1e-9);
}

// The view thread draws each new snapshot of a running worker in order; a style change redraws;
// a recording writes one PNG per snapshot and encodes them into a movie on stop.
TEST(ViewRenderer, FollowsTheWorkerAndRecordsAMovie) {
  SimWorkerOptions wo;
  wo.publish_interval = 0.05;
  SimWorker w(test::drivenCell(), wo);
  std::unique_ptr<ViewRenderer> view;
  try {
    view = std::make_unique<ViewRenderer>(w, ViewStyle{320, ""});
  } catch (const render::OffscreenError& e) {
    GTEST_SKIP() << e.what();  // no GL context can be made here at all
  }
  auto waitImage = [&](auto pred) {
    const auto until = std::chrono::steady_clock::now() + kTimeout;
    while (std::chrono::steady_clock::now() < until) {
      if (auto img = view->latest(); img && pred(*img)) return img;
      std::this_thread::sleep_for(5ms);
    }
    return view->latest();
  };
  const auto first = waitImage([](const ViewImage&) { return true; });
  ASSERT_TRUE(first) << view->error();
  EXPECT_EQ(first->width, 320);
  EXPECT_GT(first->height, 0);
  EXPECT_EQ(first->rgb.size(), std::size_t(first->width) * first->height * 3);

  const fs::path dir = scratch("record");
  view->startRecording(dir);
  ASSERT_TRUE(w.run().get().ok);
  std::vector<std::uint64_t> seen;
  double t = 0;
  for (int i = 0; i < 4; ++i) {
    const std::uint64_t after = seen.empty() ? first->sequence : seen.back();
    const auto img = waitImage([after](const ViewImage& v) { return v.sequence > after; });
    ASSERT_GT(img->sequence, after);
    EXPECT_GE(img->t, t);  // in order: time never goes back while running
    t = img->t;
    seen.push_back(img->sequence);
  }
  EXPECT_GT(t, 0.0);
  view->stopRecording(10);
  ASSERT_TRUE(w.pause().get().ok);
  const auto until = std::chrono::steady_clock::now() + kTimeout;
  while (view->recordingStatus().rfind("encoding", 0) == 0 &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  EXPECT_EQ(view->recordingStatus().rfind("movie written", 0), 0u) << view->recordingStatus();
  int frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    frames += e.path().extension() == ".png";
  EXPECT_GE(frames, 4);
  EXPECT_GT(fs::file_size(dir / "movie.mp4"), 0u);

  // A new width redraws the same snapshot at that width.
  const std::uint64_t drawn = view->rendered();
  view->setStyle(ViewStyle{480, "pressure"});
  const auto wide = waitImage([](const ViewImage& v) { return v.width == 480; });
  EXPECT_EQ(wide->width, 480);
  EXPECT_GT(view->rendered(), drawn);
  EXPECT_TRUE(view->error().empty()) << view->error();
}

// The window tests need the GUI build (RBCFLOW_GUI).
#ifdef RBCFLOW_HAVE_GUI

namespace {

std::string text(const fs::path& file) {
  std::ifstream f(file);
  return {std::istreambuf_iterator<char>(f), {}};
}

int sh(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Pixels of `image` within `tol` of `rgb` in the column range [x0, x1).
int countColour(vtkImageData* image, int x0, int x1, std::array<int, 3> rgb, int tol) {
  int dims[3];
  image->GetDimensions(dims);
  int n = 0;
  for (int y = 0; y < dims[1]; ++y)
    for (int x = x0; x < std::min(x1, dims[0]); ++x) {
      const auto* p = static_cast<unsigned char*>(image->GetScalarPointer(x, y, 0));
      if (std::abs(p[0] - rgb[0]) <= tol && std::abs(p[1] - rgb[1]) <= tol &&
          std::abs(p[2] - rgb[2]) <= tol)
        ++n;
    }
  return n;
}

std::array<int, 3> paletteRgb(std::size_t k) {
  const auto& c = render::kCellPalette[k];
  return {int(std::lround(c[0] * 255)), int(std::lround(c[1] * 255)), int(std::lround(c[2] * 255))};
}

}  // namespace

TEST(GuiCli, WithoutADisplayItSaysHowToUseXvfb) {
  const fs::path dir = scratch("nodisplay");
  const int code = sh("env -u DISPLAY " + kBin + " gui " + kScenes + "capillary_two_cells.toml 2>" +
                      (dir / "err").string());
  EXPECT_EQ(code, 1);
  EXPECT_NE(text(dir / "err").find("xvfb-run"), std::string::npos) << text(dir / "err");
}

TEST(GuiCli, BadScriptOrSceneExitsTwoNamingTheLine) {
  const fs::path dir = scratch("badscript");
  writeFile(dir / "s.txt", "run\nwait forever\n");
  EXPECT_EQ(sh(kBin + " gui " + kScenes + "capillary_two_cells.toml --script " +
               (dir / "s.txt").string() + " 2>" + (dir / "err").string()),
            2);
  EXPECT_NE(text(dir / "err").find("s.txt:2:1: wait: 'forever' is not a non-negative number"),
            std::string::npos)
      << text(dir / "err");
  EXPECT_EQ(sh(kBin + " gui " + kScenes + "capillary_two_cells.toml --set cells[0].radius=-1 2>" +
               (dir / "err2").string()),
            2);
  EXPECT_NE(text(dir / "err2").find("cells[0].radius"), std::string::npos) << text(dir / "err2");
}

// The whole window under Xvfb: a script runs the solver, makes the leading cell 50x stiffer
// and moves it closer, and takes screenshots; a real key press (xdotool, F12) takes another.
// Checked: the screenshots show the panel and both cells; the solver steps with the new K_b
// and spacing; the saved scene is one `rbcflow check` accepts, with the edits in it.
TEST(GuiCli, ScriptAndKeyPressDriveTheWindowEndToEnd) {
  test::Xvfb x;
  ASSERT_FALSE(x.display().empty()) << x.error();
  const fs::path dir = scratch("e2e");
  writeFile(dir / "scene.toml", kTwoSmallCells);
  writeFile(dir / "script.txt",
            "run\n"
            "wait_time 2e-7\n"
            "screenshot " +
                (dir / "before.png").string() +
                "\n"
                "set cells[1].bending_stiffness=2.5e-8\n"
                "spacing 4e-6 4e-6\n"
                "run\n"
                "wait_time 1e-7\n"
                "diagnostics " +
                (dir / "after.json").string() +
                "\n"
                "screenshot " +
                (dir / "after.png").string() +
                "\n"
                "save_scene " +
                (dir / "saved.toml").string() +
                "\n"
                "wait 600\n");  // until the key press below has been seen; the test closes it
  const std::string env = "DISPLAY=" + x.display() + " ";
  const pid_t gui = fork();
  if (gui == 0) {
    if (!freopen((dir / "gui.log").c_str(), "w", stderr)) _exit(126);
    setenv("DISPLAY", x.display().c_str(), 1);
    execl(kBin.c_str(), kBin.c_str(), "gui", (dir / "scene.toml").c_str(), "--script",
          (dir / "script.txt").c_str(), "--out", (dir / "out").c_str(), "--threads", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // A failed check must not leave the window running.
  struct Reaper {
    pid_t pid;
    ~Reaper() {
      if (pid > 0 && waitpid(pid, nullptr, WNOHANG) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
  } reaper{gui};
  // Wait for the scripted part (the saved scene is its last file).
  const auto until = std::chrono::steady_clock::now() + 4min;
  while (!fs::exists(dir / "saved.toml") && std::chrono::steady_clock::now() < until) {
    int status = 0;
    if (waitpid(gui, &status, WNOHANG) == gui)
      FAIL() << "gui exited early:\n" << text(dir / "gui.log");
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(fs::exists(dir / "saved.toml")) << text(dir / "gui.log");

  // A real key press: F12 takes a numbered screenshot into the output folder.
  EXPECT_EQ(sh(env + "xdotool search --sync --name 'rbcflow gui' windowfocus --sync key F12"), 0);
  const fs::path keyed = dir / "out" / "screenshot_001.png";
  while (!fs::exists(keyed) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(100ms);
  EXPECT_TRUE(fs::exists(keyed)) << text(dir / "gui.log");
  // Ctrl+Q ends the program normally (exit 0, the frame-rate line printed).
  EXPECT_EQ(sh(env + "xdotool search --sync --name 'rbcflow gui' windowfocus --sync key ctrl+q"),
            0);
  int status = 0;
  waitpid(gui, &status, 0);
  reaper.pid = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << text(dir / "gui.log");
  std::printf("%s", text(dir / "gui.log").c_str());

  // (a) The screenshots show the panel (its buttons on the right) and both cells (their
  // membrane colours in the view on the left). A membrane is a 3 px line about 12 um long at
  // ~50 px/um: thousands of pixels; 200 is far above anti-aliasing noise from other colours.
  for (const fs::path& png : {dir / "before.png", dir / "after.png", keyed}) {
    vtkNew<vtkPNGReader> reader;
    reader->SetFileName(png.c_str());
    reader->Update();
    vtkImageData* img = reader->GetOutput();
    int dims[3];
    img->GetDimensions(dims);
    ASSERT_EQ(dims[0], 1600) << png;
    ASSERT_EQ(dims[1], 900) << png;
    const int panel_x = 1600 - 430;
    EXPECT_GT(countColour(img, 0, panel_x, paletteRgb(0), 30), 200) << png;
    EXPECT_GT(countColour(img, 0, panel_x, paletteRgb(1), 30), 200) << png;
    // ImGui's light style: buttons are a light blue (0.26, 0.59, 0.98) at 40 % over the panel
    // grey; a button row is a few thousand such pixels.
    EXPECT_GT(countColour(img, panel_x, 1600, {158, 195, 241}, 30), 1000) << png;
  }

  // (b) The change reached the solver: it steps with the new K_b, from the new spacing.
  const nlohmann::json j = nlohmann::json::parse(text(dir / "after.json"));
  EXPECT_GE(j["build"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(j["cells"][1]["bending_stiffness"].get<double>(), 2.5e-8);
  EXPECT_DOUBLE_EQ(j["cells"][0]["bending_stiffness"].get<double>(), 5e-10);
  EXPECT_DOUBLE_EQ(j["spacings"][0].get<double>(), 4e-6);
  EXPECT_DOUBLE_EQ(j["spacings"][1].get<double>(), 4e-6);
  // At t ~ 0.1 us after the rebuild the cells have moved by ~1 nm (u ~ 1e-2 m/s): the centroid
  // distance is the new spacing to 0.05 um.
  const double d =
      j["cells"][1]["centroid"][0].get<double>() - j["cells"][0]["centroid"][0].get<double>();
  EXPECT_NEAR(d, 4e-6, 5e-8);
  EXPECT_GT(j["t"].get<double>(), 0.0);

  // The saved scene runs as it is and holds the edits.
  EXPECT_EQ(sh(kBin + " check " + (dir / "saved.toml").string() + " >/dev/null 2>&1"), 0);
  const SceneSpec saved = parsed((dir / "saved.toml").string());
  EXPECT_DOUBLE_EQ(saved.cells[1].k_b, 2.5e-8);
  EXPECT_DOUBLE_EQ(saved.cells[1].center.x(), 8e-6);
}

#endif  // RBCFLOW_HAVE_GUI
