// Off-screen frames, plots and the render/plot commands: golden-image comparisons and bad input.
//
// Image metric: both pictures are averaged over 4 x 4 pixel blocks, and a block counts as
// different when any channel of its mean differs by more than 40 of 255. A comparison passes when
// at most 0.25% of the blocks differ (40 of the 16,000 blocks of an 800 x 330 frame). Why: other
// llvmpipe builds (another LLVM, 128-bit instead of 256-bit vectors on a CPU without AVX2) or
// other Mesa drivers round blending by a level or two and rasterise anti-aliased edges (MSAA
// sample positions, point sprites) slightly differently, which moves single edge pixels; averaged
// over a block such a move stays well under 40 levels, and the few blocks where it does not are
// far fewer than 0.25%. What the look encodes changes many blocks strongly: a different colour
// map changes about 70% of all blocks, a missing membrane ring about 1% of them
// (both checked below, so the metric stays sensitive). Text comes from FreeType on the CPU and is
// the same wherever Debian 12's packages are; another font engine needs new goldens.
//
// The goldens are compared through both context backends: EGL surfaceless (the Render suite) and
// GLX on an Xvfb server the RenderGlx suite starts itself (same metric, same goldens).
//
// Regenerate the goldens after an intended change of the look:
//   RBCFLOW_UPDATE_GOLDEN=1 ./build/tests/rbcflow_tests --gtest_filter='Render.*Golden'
// then look at tests/golden/*.png and commit them.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPolyData.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <thread>

#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "render/plots.hpp"
#include "render/polydata.hpp"
#include "render/vtp_series.hpp"
#include "solver/io/h5_output.hpp"
#include "solver/io/snapshot.hpp"
#include "tests/test_xvfb.hpp"

namespace fs = std::filesystem;
using namespace rbcflow;
using namespace rbcflow::render;

namespace {

const fs::path kGolden = fs::path(RBCFLOW_SOURCE_DIR) / "tests" / "golden";
const fs::path kFailures = fs::path(RBCFLOW_TEST_BINARY_DIR) / "render_failures";
const std::string kBin = RBCFLOW_BINARY;

// A small frame: a 10 x 4 µm periodic box at dx = 0.25 µm, two elliptic cells (cell 1 across the
// periodic seam, so it is drawn on both sides), wall particles below and above, a pressure that
// falls along x and a shear flow. Everything is a closed-form function of the lattice index.
FrameSnapshot tinyFrame() {
  FrameSnapshot s;
  s.scene_name = "tiny_two_cells";
  s.scene_fingerprint = 1234;
  s.step = 600;
  s.t = 1.2e-4;
  s.length = 10e-6;
  s.height = 4e-6;
  s.dx = 0.25e-6;
  const double cx[2] = {3.5e-6, 9.6e-6}, cy = 2e-6, ax = 0.9e-6, ay = 1.5e-6;
  auto inside = [&](double x, double y) -> int {
    for (int c = 0; c < 2; ++c) {
      double dxp = x - cx[c];
      dxp -= s.length * std::round(dxp / s.length);  // periodic in x
      if (std::pow(dxp / ax, 2) + std::pow((y - cy) / ay, 2) < 0.85) return c;
    }
    return -1;
  };
  auto add = [&](Vec2 x, Kind k, int cell) {
    s.x.push_back(x);
    s.v.push_back({1e-3 * x.y() / s.height, 0});
    s.rho.push_back(1000);
    s.rho0.push_back(1000);
    s.p.push_back(200 * (1 - x.x() / s.length) + 20 * std::sin(x.y() / s.height * 6.3));
    s.kind.push_back(k);
    s.cell.push_back(cell);
  };
  // Membrane nodes first (solver order), then fluid, then three wall layers on each side.
  for (int c = 0; c < 2; ++c) {
    FrameSnapshot::Membrane m;
    for (int j = 0; j < 48; ++j) {
      const double a = 2 * M_PI * j / 48;
      const Vec2 x{cx[c] + ax * std::cos(a), cy + ay * std::sin(a) * (1 - 0.15 * std::cos(a))};
      m.x.push_back(x);
      m.v.push_back({1e-3, 0});
      add({x.x() - s.length * std::floor(x.x() / s.length), x.y()}, Kind::Membrane, c);
    }
    s.membranes.push_back(m);
  }
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 40; ++i) {
      const Vec2 x{(i + 0.5) * s.dx, (j + 0.5) * s.dx};
      const int c = inside(x.x(), x.y());
      add(x, c < 0 ? Kind::Plasma : Kind::Cytoplasm, c);
    }
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 40; ++i) {
      add({(i + 0.5) * s.dx, -(j + 0.5) * s.dx}, Kind::Wall, -1);
      add({(i + 0.5) * s.dx, s.height + (j + 0.5) * s.dx}, Kind::Wall, -1);
    }
  s.walls = {{{0, 0}, {s.length, 0}}, {{0, s.height}, {s.length, s.height}}};
  return s;
}

vtkSmartPointer<vtkPolyData> tinyPolyData() {
  return toPolyData(tinyFrame(), {"velocity", "speed", "pressure"});
}

FrameStyle testStyle(const std::string& color_by = "") {
  FrameStyle st;
  st.width = 800;
  st.color_by = color_by;
  return st;
}

// The fraction of 4 x 4 blocks whose mean differs by more than 40 levels in a channel (see the
// top of the file); 1 when the sizes differ. `diff` receives |a - b| per pixel, amplified.
double blockDifference(vtkImageData* a, vtkImageData* b, vtkImageData* diff) {
  int da[3], db[3];
  a->GetDimensions(da);
  b->GetDimensions(db);
  if (da[0] != db[0] || da[1] != db[1] || a->GetNumberOfScalarComponents() < 3 ||
      b->GetNumberOfScalarComponents() < 3)
    return 1.0;
  diff->SetDimensions(da[0], da[1], 1);
  diff->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto px = [](vtkImageData* im, int x, int y, int c) {
    return double(*(static_cast<unsigned char*>(im->GetScalarPointer(x, y, 0)) + c));
  };
  for (int y = 0; y < da[1]; ++y)
    for (int x = 0; x < da[0]; ++x)
      for (int c = 0; c < 3; ++c)
        *(static_cast<unsigned char*>(diff->GetScalarPointer(x, y, 0)) + c) =
            static_cast<unsigned char>(
                255 - std::min(255.0, 4 * std::abs(px(a, x, y, c) - px(b, x, y, c))));
  std::size_t blocks = 0, differing = 0;
  for (int by = 0; by + 4 <= da[1]; by += 4)
    for (int bx = 0; bx + 4 <= da[0]; bx += 4, ++blocks) {
      double worst = 0;
      for (int c = 0; c < 3; ++c) {
        double sa = 0, sb = 0;
        for (int y = by; y < by + 4; ++y)
          for (int x = bx; x < bx + 4; ++x) {
            sa += px(a, x, y, c);
            sb += px(b, x, y, c);
          }
        worst = std::max(worst, std::abs(sa - sb) / 16);
      }
      if (worst > 40) ++differing;
    }
  return blocks ? double(differing) / double(blocks) : 1.0;
}
constexpr double kMaxDifferingBlocks = 0.0025;

vtkSmartPointer<vtkImageData> readPng(const fs::path& file) {
  auto reader = vtkSmartPointer<vtkPNGReader>::New();
  reader->SetFileName(file.c_str());
  reader->Update();
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->DeepCopy(reader->GetOutput());
  return image;
}

// Compare `image` with tests/golden/`name`.png and print the difference; on a failure write the
// actual image and the diff under build/tests/render_failures/ as `label`_actual.png and
// `label`_diff.png and say so.
void expectMatches(vtkImageData* image, const std::string& name, const std::string& label) {
  const fs::path golden = kGolden / (name + ".png");
  ASSERT_TRUE(fs::exists(golden)) << golden << " missing; run with RBCFLOW_UPDATE_GOLDEN=1";
  auto diff = vtkSmartPointer<vtkImageData>::New();
  const double d = blockDifference(image, readPng(golden), diff);
  std::printf("%s: %.3f%% of 4x4 blocks differ from %s\n", label.c_str(), 100 * d, golden.c_str());
  if (d > kMaxDifferingBlocks) {
    fs::create_directories(kFailures);
    writePngAtomically(image, kFailures / (label + "_actual.png"));
    if (diff->GetNumberOfPoints() > 0) writePngAtomically(diff, kFailures / (label + "_diff.png"));
  }
  EXPECT_LE(d, kMaxDifferingBlocks) << label << ": " << 100 * d << "% of 4x4 blocks differ from "
                                    << golden << "; actual and diff images in " << kFailures;
}

// expectMatches, or with RBCFLOW_UPDATE_GOLDEN=1 rewrite the golden from `image`.
void expectMatchesGolden(vtkImageData* image, const std::string& name) {
  if (const char* u = std::getenv("RBCFLOW_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    const fs::path golden = kGolden / (name + ".png");
    fs::create_directories(kGolden);
    writePngAtomically(image, golden);
    std::printf("golden rewritten: %s\n", golden.c_str());
    return;
  }
  expectMatches(image, name, name);
}

// One GL context for the whole suite, as RBCFLOW_GL chooses (auto when unset). Every test skips
// with the reason if auto finds none at all; a backend chosen by name must work.
class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    try {
      context_ = new OffscreenContext();
      std::printf("OpenGL: %s\n", context_->describe().c_str());
    } catch (const OffscreenError& e) {
      skip_reason_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
  }
  void SetUp() override {
    if (context_) return;
    if (glChoiceFromEnvironment() != GlChoice::Auto) FAIL() << skip_reason_;
    GTEST_SKIP() << skip_reason_;
  }
  static OffscreenContext* context_;
  static std::string skip_reason_;
};
OffscreenContext* Render::context_ = nullptr;
std::string Render::skip_reason_;

// Run the rbcflow binary (with `env` assignments before it); its stderr goes to `err`.
int runCli(const std::string& args, std::string* err = nullptr, const std::string& env = "") {
  // One log per test: ctest runs tests in parallel processes.
  const fs::path log =
      fs::temp_directory_path() /
      ("rbcflow_render_" +
       std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".log");
  const int status =
      std::system((env + " " + kBin + " " + args + " >/dev/null 2>" + log.string()).c_str());
  if (err) {
    std::ifstream f(log);
    *err = std::string(std::istreambuf_iterator<char>(f), {});
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rbcflow_render_" + name);
  fs::remove_all(p);
  return p;
}

// A series of three tiny frames in `dir`, as a run writes it.
void writeTinySeries(const fs::path& dir) {
  VtpSeries series(dir, {"velocity", "speed", "pressure"});
  FrameSnapshot s = tinyFrame();
  for (int k = 0; k < 3; ++k) {
    s.step = 600 + 100 * k;
    s.t = 1.2e-4 + 2e-5 * k;
    series.write(s);
  }
}

std::string fileBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST_F(Render, PhaseColoursMatchTheGolden) {
  FrameRenderer r(*context_);
  expectMatchesGolden(r.render(tinyPolyData(), testStyle()), "tiny_phase");
}

TEST_F(Render, PressureColoursMatchTheGolden) {
  FrameRenderer r(*context_);
  expectMatchesGolden(r.render(tinyPolyData(), testStyle("pressure")), "tiny_pressure");
}

// Same size on purpose (the colour bar makes the derived height taller): the metric itself must
// see the other colour map, not a size mismatch.
TEST_F(Render, AChangedColourMapFailsTheComparison) {
  FrameRenderer r(*context_);
  FrameStyle phase = testStyle(), pressure = testStyle("pressure");
  phase.height = pressure.height = 360;
  auto diff = vtkSmartPointer<vtkImageData>::New();
  const double d =
      blockDifference(r.render(tinyPolyData(), pressure), r.render(tinyPolyData(), phase), diff);
  std::printf("changed colour map: %.2f%% of blocks differ\n", 100 * d);
  EXPECT_GT(d, 10 * kMaxDifferingBlocks);
}

TEST_F(Render, AMissingMembraneFailsTheComparison) {
  FrameSnapshot s = tinyFrame();
  s.membranes.pop_back();  // cell 1's ring is gone; its particles stay
  FrameRenderer r(*context_);
  auto diff = vtkSmartPointer<vtkImageData>::New();
  const double d = blockDifference(r.render(toPolyData(s, {"pressure"}), testStyle()),
                                   readPng(kGolden / "tiny_phase.png"), diff);
  std::printf("missing membrane: %.2f%% of blocks differ\n", 100 * d);
  EXPECT_GT(d, 2 * kMaxDifferingBlocks);
}

// The same frame gives the same bytes, live or read back from its .vtp file.
TEST_F(Render, LiveAndSavedFramesGiveIdenticalPngBytes) {
  const fs::path dir = scratch("bytes");
  writeTinySeries(dir);
  const auto entries = readSeriesIndex(dir / "series.pvd");
  ASSERT_TRUE(entries && entries->size() == 3);
  FrameSnapshot s = tinyFrame();
  FrameRenderer r(*context_);
  r.writePng(toPolyData(s, {"velocity", "speed", "pressure"}), testStyle(), dir / "live.png");
  r.writePng(toPolyData(s, {"velocity", "speed", "pressure"}), testStyle(), dir / "again.png");
  r.writePng(readFrameFile(dir / (*entries)[0].file), testStyle(), dir / "saved.png");
  EXPECT_EQ(fileBytes(dir / "live.png"), fileBytes(dir / "again.png"));
  EXPECT_EQ(fileBytes(dir / "live.png"), fileBytes(dir / "saved.png"));
  EXPECT_FALSE(fs::exists(dir / "live.png.part"));
}

namespace {

// Render the tiny frame on a thread of its own, with a context made there (as a run's writer
// thread does); the image, or `error` set.
vtkSmartPointer<vtkImageData> renderOnAnotherThread(GlChoice choice,
                                                    std::optional<std::string>& error) {
  vtkSmartPointer<vtkImageData> image;
  std::thread worker([&] {
    try {
      OffscreenContext own(choice);
      FrameRenderer r(own);
      image = r.render(tinyPolyData(), testStyle());
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  worker.join();
  return image;
}

}  // namespace

// The writer thread of a run owns its context: made, used and destroyed there.
TEST_F(Render, AContextOnAWorkerThreadRendersTheSameFrame) {
  std::optional<std::string> error;
  const vtkSmartPointer<vtkImageData> image =
      renderOnAnotherThread(glChoiceFromEnvironment(), error);
  ASSERT_FALSE(error) << *error;
  auto diff = vtkSmartPointer<vtkImageData>::New();
  EXPECT_EQ(blockDifference(image, readPng(kGolden / "tiny_phase.png"), diff), 0.0);
}

// An x-window frames only that range: the derived height follows the window's aspect, and the
// picture is not the whole-domain one.
TEST_F(Render, AnXWindowFramesOnlyThatRange) {
  FrameRenderer r(*context_);
  FrameStyle window = testStyle();
  window.x_min = 2e-6;
  window.x_max = 6e-6;
  auto whole = r.render(tinyPolyData(), testStyle());
  auto part = r.render(tinyPolyData(), window);
  int dw[3], dp[3];
  whole->GetDimensions(dw);
  part->GetDimensions(dp);
  EXPECT_EQ(dp[0], 800);
  EXPECT_GT(dp[1], 2 * dw[1] - 60);  // 4 µm instead of 10 µm wide: over twice as tall
  EXPECT_EQ(dw[1] % 2, 0);  // derived heights are even, as video encoders need
  EXPECT_EQ(dp[1] % 2, 0);
}

TEST_F(Render, BadFramesAndStylesAreRejectedWithAReason) {
  FrameRenderer r(*context_);
  auto empty = vtkSmartPointer<vtkPolyData>::New();
  EXPECT_THROW(r.render(empty, testStyle()), std::invalid_argument);
  try {
    r.render(tinyPolyData(), testStyle("colour"));
    ADD_FAILURE() << "unknown colour field accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'colour'"), std::string::npos) << e.what();
  }
  try {
    r.render(tinyPolyData(), testStyle("density"));  // a known field the frame lacks
    ADD_FAILURE() << "missing point array accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'density'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(checkColorBy("speed"), "");
  EXPECT_NE(checkColorBy("kind"), "");
}

TEST_F(Render, RenderCommandWritesOnePngPerFrame) {
  const fs::path dir = scratch("cli");
  writeTinySeries(dir);
  std::string err;
  ASSERT_EQ(runCli("render " + dir.string() + " --width 400", &err), 0) << err;
  // Nothing from VTK or GLEW on stderr (GLEW's GLX complaint is handled by the window).
  EXPECT_EQ(err.find("GLEW"), std::string::npos) << err;
  EXPECT_EQ(err.find("ERR"), std::string::npos) << err;
  EXPECT_NE(err.find("(OpenGL "), std::string::npos) << err;  // which backend drew
  for (const char* f : {"frame_000000.png", "frame_000001.png", "frame_000002.png"})
    EXPECT_GT(fs::file_size(dir / "frames" / f), 1000u) << f;
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_000003.png"));
  // Only the frame asked for, coloured by a field.
  fs::remove_all(dir / "frames");
  ASSERT_EQ(runCli("render " + dir.string() + " --frame 1 --color-by speed --width 400"), 0);
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000001.png"));
  EXPECT_FALSE(fs::exists(dir / "frames" / "frame_000000.png"));
}

TEST_F(Render, RenderCommandBadInputExitsNonZeroNamingTheCause) {
  const fs::path dir = scratch("cli_bad");
  std::string err;
  // Bad arguments: exit 2.
  EXPECT_EQ(runCli("render " + (dir / "nowhere").string(), &err), 2);
  EXPECT_NE(err.find("nowhere"), std::string::npos) << err;
  writeTinySeries(dir);
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 3", &err), 2);
  EXPECT_NE(err.find("--frame 3"), std::string::npos) << err;
  EXPECT_EQ(runCli("render " + dir.string() + " --color-by colour", &err), 2);
  EXPECT_NE(err.find("colour"), std::string::npos) << err;
  EXPECT_EQ(runCli("render " + dir.string() + " --color-by density", &err), 2);
  EXPECT_NE(err.find("density"), std::string::npos) << err;
  EXPECT_EQ(runCli("render", &err), 2);
  // Missing or damaged files: exit 1.
  const auto entries = readSeriesIndex(dir / "series.pvd");
  ASSERT_TRUE(entries && entries->size() == 3);
  const fs::path second = dir / (*entries)[1].file, third = dir / (*entries)[2].file;
  fs::resize_file(third, fs::file_size(third) / 2);
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 2", &err), 1);
  EXPECT_NE(err.find(third.filename().string()), std::string::npos) << err;
  {
    std::ofstream garbage(dir / (*entries)[0].file);
    garbage << "garbage";
  }
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0", &err), 1);
  EXPECT_NE(err.find(fs::path((*entries)[0].file).filename().string()), std::string::npos) << err;
  EXPECT_EQ(err.find("vtkXMLParser"), std::string::npos) << err;  // our message, not VTK's
  fs::remove(second);
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 1", &err), 1);
  EXPECT_NE(err.find(second.filename().string()), std::string::npos) << err;
  // No GL context (GLVND finds no EGL vendor, no X display): a message listing each attempt and
  // the way out, not a crash.
  const std::string no_gl = "__EGL_VENDOR_LIBRARY_FILENAMES=/none.json DISPLAY=";
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0", &err, no_gl), 1);
  EXPECT_NE(err.find("no off-screen OpenGL context (RBCFLOW_GL=auto)"), std::string::npos) << err;
  EXPECT_NE(err.find("egl: eglInitialize"), std::string::npos) << err;
  EXPECT_NE(err.find("glx: not tried, $DISPLAY is not set"), std::string::npos) << err;
  EXPECT_NE(err.find("xvfb-run"), std::string::npos) << err;
  // GLX chosen without a display; an unknown backend in RBCFLOW_GL or --gl.
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0", &err, no_gl + " RBCFLOW_GL=glx"), 1);
  EXPECT_NE(err.find("glx: XOpenDisplay failed: no X server at DISPLAY=(unset)"),
            std::string::npos) << err;
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0", &err, "RBCFLOW_GL=osmesa"), 1);
  EXPECT_NE(err.find("RBCFLOW_GL=osmesa: unknown OpenGL backend"), std::string::npos) << err;
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0 --gl osmesa", &err), 2);
  EXPECT_NE(err.find("--gl"), std::string::npos) << err;
  fs::remove(dir / "series.pvd");
  EXPECT_EQ(runCli("render " + dir.string(), &err), 1);
  EXPECT_NE(err.find("series.pvd"), std::string::npos) << err;
}

namespace {

// A diagnostics.h5 with `cells` cells whose DI, velocity, distance and dP vary with time.
void writeTinyDiagnostics(const fs::path& dir, int cells, double speed) {
  fs::create_directories(dir);
  DiagnosticsFile f((dir / "diagnostics.h5").string(), "name = \"tiny\"\n");
  for (int i = 0; i <= 20; ++i) {
    GlobalDiagnostics g;
    g.step = std::uint64_t(100 * i);
    g.t = 1e-5 * i;
    std::vector<CellDiagnostics> cs(static_cast<std::size_t>(cells));
    for (int c = 0; c < cells; ++c) {
      cs[c].di = 0.3 + 0.05 * c + 0.02 * i * speed;
      cs[c].velocity = {speed * 1e-3 * (1 - std::exp(-0.3 * i)) * (1 + 0.1 * c), 0};
      cs[c].next_distance = c + 1 < cells ? 5e-6 + 1e-7 * i : 0;
      cs[c].dp = 40 * speed * (1 - 0.3 * c) * (1 - std::exp(-0.2 * i));
    }
    f.append(g, cs);
  }
  f.close("complete");
}

}  // namespace

TEST_F(Render, PlotsOverlayRunsAndSkipRunsWithoutCells) {
  const fs::path a = scratch("plot_a"), b = scratch("plot_b"), none = scratch("plot_none");
  writeTinyDiagnostics(a, 2, 1.0);
  writeTinyDiagnostics(b, 2, 0.7);
  writeTinyDiagnostics(none, 0, 1.0);
  const auto notes = writeRunPlots({a, b, none}, a);
  for (const std::string& f : plotFileNames())
    EXPECT_GT(fs::file_size(a / "plots" / f), 5000u) << f;
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("plot_none"), std::string::npos) << notes[0];
  // Only runs without cells, or a folder without diagnostics: an error naming the file.
  EXPECT_THROW(writeRunPlots({none}, none), std::runtime_error);
  try {
    writeRunPlots({scratch("plot_empty")}, a);
    ADD_FAILURE() << "missing diagnostics.h5 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("plot_empty/diagnostics.h5"), std::string::npos)
        << e.what();
  }
}

TEST_F(Render, PlotCommandExitCodes) {
  const fs::path a = scratch("plotcli_a"), out = scratch("plotcli_out"),
                 bare = scratch("plotcli_bare");
  writeTinyDiagnostics(a, 2, 1.0);
  fs::create_directories(bare);
  std::string err;
  EXPECT_EQ(runCli("plot " + a.string() + " --out " + out.string(), &err), 0) << err;
  EXPECT_TRUE(fs::exists(out / "plots" / "dp.png"));
  EXPECT_EQ(runCli("plot " + (a / "nowhere").string(), &err), 2);
  EXPECT_EQ(runCli("plot " + bare.string(), &err), 1);
  EXPECT_NE(err.find("diagnostics.h5"), std::string::npos) << err;
}


// The GLX backend on an Xvfb server of the suite's own: the same goldens, the same metric. No
// skip: CI installs xvfb (deps.sh), and a missing server or GLX is a failure.
class RenderGlx : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    xvfb_ = new test::Xvfb();
    if (!xvfb_->error().empty()) {
      error_ = xvfb_->error();
      return;
    }
    const char* old = std::getenv("DISPLAY");
    old_display_ = old ? std::optional<std::string>(old) : std::nullopt;
    setenv("DISPLAY", xvfb_->display().c_str(), 1);
    try {
      context_ = new OffscreenContext(GlChoice::Glx);
      std::printf("OpenGL: %s on DISPLAY=%s\n", context_->describe().c_str(),
                  xvfb_->display().c_str());
    } catch (const OffscreenError& e) {
      error_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
    delete xvfb_;
    xvfb_ = nullptr;
    if (old_display_) setenv("DISPLAY", old_display_->c_str(), 1);
    else unsetenv("DISPLAY");
  }
  void SetUp() override {
    if (!context_) FAIL() << "no GLX context on Xvfb: " << error_;
  }
  static test::Xvfb* xvfb_;
  static OffscreenContext* context_;
  static std::string error_;
  static std::optional<std::string> old_display_;
};
test::Xvfb* RenderGlx::xvfb_ = nullptr;
OffscreenContext* RenderGlx::context_ = nullptr;
std::string RenderGlx::error_;
std::optional<std::string> RenderGlx::old_display_;

TEST_F(RenderGlx, TheContextIsGlx) {
  EXPECT_EQ(context_->backend(), "glx");
  EXPECT_FALSE(context_->rendererName().empty());
}

TEST_F(RenderGlx, PhaseColoursMatchTheGolden) {
  FrameRenderer r(*context_);
  expectMatches(r.render(tinyPolyData(), testStyle()), "tiny_phase", "tiny_phase_glx");
}

TEST_F(RenderGlx, PressureColoursMatchTheGolden) {
  FrameRenderer r(*context_);
  expectMatches(r.render(tinyPolyData(), testStyle("pressure")), "tiny_pressure",
                "tiny_pressure_glx");
}

// A run's writer thread makes its context there: a second X connection on another thread.
TEST_F(RenderGlx, AContextOnAWorkerThreadRendersTheSameFrame) {
  std::optional<std::string> error;
  const vtkSmartPointer<vtkImageData> image = renderOnAnotherThread(GlChoice::Glx, error);
  ASSERT_FALSE(error) << *error;
  expectMatches(image, "tiny_phase", "tiny_phase_glx_thread");
}

// auto falls back to GLX when EGL cannot make a context (GLVND finds no EGL vendor), and the
// command says which backend drew; --gl egl then fails, listing the attempt.
TEST_F(RenderGlx, AutoFallsBackToGlxAndTheCommandSaysSo) {
  const fs::path dir = scratch("glx_fallback");
  writeTinySeries(dir);
  const std::string no_egl = "__EGL_VENDOR_LIBRARY_FILENAMES=/none.json DISPLAY=" + xvfb_->display();
  std::string err;
  ASSERT_EQ(runCli("render " + dir.string() + " --frame 0 --width 400", &err, no_egl), 0) << err;
  EXPECT_NE(err.find("(OpenGL glx, "), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_000000.png"));
  EXPECT_EQ(runCli("render " + dir.string() + " --frame 0 --gl egl", &err, no_egl), 1);
  EXPECT_NE(err.find("RBCFLOW_GL=egl"), std::string::npos) << err;
  EXPECT_NE(err.find("egl: eglInitialize"), std::string::npos) << err;
  EXPECT_EQ(err.find("glx:"), std::string::npos) << err;
}
