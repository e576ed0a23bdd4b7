// The subcommands of `rbcflow`. Each reads its options, calls a library and returns the
// process exit code (app/run/exit_codes.hpp).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/run/bench.hpp"
#include "app/run/exit_codes.hpp"
#include "app/run/run_driver.hpp"
#include "app/studies/report.hpp"
#include "solver/model/membrane.hpp"
#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

// The most OpenMP threads --threads and OMP_NUM_THREADS may ask for.
constexpr int kMaxThreads = 256;

struct RunOptions {
  std::string scene;    // empty with `restart`
  std::string restart;  // checkpoint to continue from (its scene is used)
  std::string out;      // empty: out/<scene file stem>, or the checkpoint's folder
  bool frames = false;  // render PNG frames (render.frames)
  bool movie = false;   // and encode movie.mp4 (render.movie)
  std::vector<std::string> overrides;
  int threads = 0;  // 0: OpenMP default
  double dx = 0;    // > 0: run at this particle spacing, cells rescaled (atResolution) [m]
  bool overwrite = false;  // replace another run's output in `out` (else exit 2 naming both)
  int replicas = 1;  // > 1: that many runs differing only by domain.lattice_seed, in
                     // OUT/replica_<r>, and their summary OUT/ensemble.h5 (app/studies/ensemble.hpp)
};
int runCommand(const RunOptions& o);

int checkCommand(const std::string& scene, const std::vector<std::string>& overrides);

struct ValidateOptions {
  std::string which = "all";  // poiseuille | couette | all
  bool json = false;
  std::vector<int> resolutions = {20, 40, 80};
};
int validateCommand(const ValidateOptions& o);

int benchCommand(const BenchOptions& o);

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

// Exit 2 for a folder that is not a sweep's, 1 when the page cannot be written.
int reportCommand(const ReportOptions& o);

struct GuiOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string script;  // scripted input (app/interactive/gui_script.hpp); empty: interactive only
  std::string out;     // screenshots, recordings, saved scenes; empty: out/gui/<scene name>
  int threads = 0;     // solver threads; 0: all cores but one (one is left for the display)
  int width = 1600, height = 900;  // window size [px]
};
// Exit 1 without a display or a GUI build (the message says what to do), 2 for bad input.
int guiCommand(const GuiOptions& o);

}  // namespace rbcflow::app
