// The subcommands of `rbcflow`. Each returns the process exit code.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "solver/membrane.hpp"
#include "solver/scene_error.hpp"
#include "solver/scene_spec.hpp"

namespace rbcflow::app {

// Exit codes shared by every command.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;      // I/O or other runtime error
constexpr int kExitBadInput = 2;     // the scene or the command line is wrong
constexpr int kExitNumerical = 3;    // the run diverged (health watchdog)
constexpr int kExitInterrupted = 130;  // Ctrl-C: stopped cleanly, files closed

// The most OpenMP threads --threads and OMP_NUM_THREADS may ask for.
constexpr int kMaxThreads = 256;

// Print scene errors, at most kMaxErrorsShown of them, then "... and N more".
constexpr std::size_t kMaxErrorsShown = 50;
void printErrors(const std::vector<SceneError>& errors, const std::string& prefix = "");

// A scene file with --set overrides, parsed and checked; every error is printed (file, line, key)
// and nothing returned.
std::optional<SceneSpec> loadScene(const std::string& path,
                                   const std::vector<std::string>& overrides);

struct RunOptions {
  std::string scene;    // empty with `restart`
  std::string restart;  // checkpoint to continue from (its scene is used)
  std::string out;      // empty: out/<scene file stem>, or the checkpoint's folder
  bool frames = false;  // render PNG frames (render.frames)
  bool movie = false;   // and encode movie.mp4 (render.movie)
  std::vector<std::string> overrides;
  int threads = 0;  // 0: OpenMP default
  double dx = 0;    // > 0: run at this particle spacing, cells rescaled (atResolution) [m]
  // For a run inside another command (rbcflow sweep):
  bool quiet = false;  // no progress line and no end-of-run summary
  // Called from the stepping thread about every second: (t - t_start) / (t_end - t_start), step.
  std::function<void(double fraction, std::uint64_t step)> on_progress;
  // When set, the run stops as on Ctrl-C once it is true, and no signal handler is installed
  // (the caller owns SIGINT/SIGTERM/SIGHUP).
  const std::atomic<bool>* stop = nullptr;
  double checkpoint_seconds = 0;  // > 0: also a checkpoint every this many wall seconds
  bool overwrite = false;  // replace another run's output in `out` (else exit 2 naming both)
  int replicas = 1;  // > 1: that many runs differing only by domain.lattice_seed, in
                     // OUT/replica_<r>, and their summary OUT/ensemble.h5 (app/ensemble.hpp)
};
int runCommand(const RunOptions& o);

int checkCommand(const std::string& scene, const std::vector<std::string>& overrides);

struct ValidateOptions {
  std::string which = "all";  // poiseuille | couette | all
  bool json = false;
  std::vector<int> resolutions = {20, 40, 80};
};
int validateCommand(const ValidateOptions& o);

struct BenchOptions {
  bool json = false;
  int steps = 1000;
  std::vector<int> threads = {1, 2};
  int output_every = 1000;  // steps between frames in the output-cost case; 0 = skip it
  bool capillary = true;    // also time the two-cell capillary (default and fixed dt)
  // --convergence: the single-cell capillary at each spacing instead of the timings.
  bool convergence = false;
  std::vector<double> dx = {0.4e-6, 0.3e-6, 0.2e-6, 0.15e-6};  // [m]
  double end = 2e-4;  // [s]; DI and velocity are reported at end/2 and end
};
int benchCommand(const BenchOptions& o);

// rbcflow bench --sensitivity [SCENE] (app/sensitivity.cpp).
struct SensitivityOptions {
  std::string scene;  // empty: assets/scenes/capillary_two_cells.toml
  std::string out;    // empty: out/sensitivity/<scene stem>
  std::vector<std::string> overrides;  // --set, in every run
  double dx = 0;   // > 0: the reference's spacing (atResolution); the dx knob is 3/4 of it [m]
  double end = 0;  // > 0: time.end of every run [s]
  int threads = 0;  // OpenMP threads per run; 0: all cores
  bool json = false;
};
int sensitivityCommand(const SensitivityOptions& o);

int keysCommand();

struct ShapeOptions {
  double radius = kHealthyRadius;         // initial circle radius r_c [m]
  double area_ratio = kHealthyAreaRatio;  // s* = target area / circle area [-]
  int nodes = kMembraneNodes;             // membrane nodes in the ring (cells[].nodes)
  bool json = false;
};
int shapeCommand(const ShapeOptions& o);

struct MovieOptions {
  std::string dir;  // a run's output folder
  int fps = 0;      // 0: the run's render.fps
};
int movieCommand(const MovieOptions& o);

struct RenderOptions {
  std::string out;       // a run's output folder holding series.pvd
  int frame = -1;        // index in the series; -1: every frame
  std::string color_by;  // "": phase colours; else a particle field
  int width = 1280;      // [px]
  int height = 0;        // [px]; 0: from the domain aspect
};
// Exit 2 for a bad argument (folder, --frame, --color-by), 1 for a missing or damaged file.
int renderCommand(const RenderOptions& o);

struct PlotOptions {
  std::vector<std::string> runs;  // output folders holding diagnostics.h5
  std::string out;                // empty: the first run; plots go to OUT/plots/
};
// Exit 2 for a folder that does not exist, 1 for a missing or unreadable diagnostics.h5.
int plotCommand(const PlotOptions& o);

struct ReportOptions {
  std::vector<std::string> dirs;  // sweep folders holding sweep.json
  std::string out;                // the page; empty: DIRS[0]/report.html
};
// Exit 2 for a folder that is not a sweep's, 1 when the page cannot be written.
int reportCommand(const ReportOptions& o);

struct GuiOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string script;  // scripted input (app/gui_script.hpp); empty: interactive only
  std::string out;     // screenshots, recordings, saved scenes; empty: out/gui/<scene name>
  int threads = 0;     // solver threads; 0: all cores but one (one is left for the display)
  int width = 1600, height = 900;  // window size [px]
};
// Exit 1 without a display or a GUI build (the message says what to do), 2 for bad input.
int guiCommand(const GuiOptions& o);

}  // namespace rbcflow::app
