// rbcflow: the command line. Subcommands: run, check, validate, bench, keys, shape,
// sweep, report, movie, render, plot, gui.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "app/cli/commands.hpp"
#include "app/studies/convergence.hpp"
#include "app/studies/sensitivity.hpp"
#include "app/studies/study.hpp"
#include "app/studies/sweep.hpp"
#include "rbcflow_version.hpp"

namespace {

// A number that is finite: CLI::Range alone lets NaN through (every comparison with it is false).
const CLI::Validator kFinite(
    [](std::string& s) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      return std::isfinite(v) ? std::string() : "not a finite number: " + s;
    },
    "FINITE");

// Thread counts from 1 to kMaxThreads (libgomp fails beyond some tens of thousands).
const CLI::Validator kThreads(
    [](std::string& s) {
      char* end = nullptr;
      const long v = std::strtol(s.c_str(), &end, 10);
      if (end == s.c_str() || *end != '\0' || v < 1 || v > rbcflow::app::kMaxThreads)
        return "threads must be a whole number from 1 to " + std::to_string(rbcflow::app::kMaxThreads) +
               " (got '" + s.substr(0, 20) + (s.size() > 20 ? "...'" : "'") + ")";
      return std::string();
    },
    "1.." + std::to_string(rbcflow::app::kMaxThreads));

}  // namespace

int main(int argc, char** argv) {
  using namespace rbcflow::app;
  // OMP_NUM_THREADS within the same bound as --threads, before any parallel region starts one.
  if (const char* env = std::getenv("OMP_NUM_THREADS")) {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    // The whole value a whole number: "2abc" and "1e3" are not thread counts.
    if (end == env || *end != '\0' || v < 1 || v > kMaxThreads) {
      std::fprintf(stderr, "rbcflow: OMP_NUM_THREADS=%.20s: threads must be a whole number from 1 "
                   "to %d\n", env, kMaxThreads);
      return kExitBadInput;
    }
  }
  CLI::App cli{"rbcflow: 2D SPH-DEM simulation of red blood cells in capillaries"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", RBCFLOW_VERSION);

  RunOptions run;
  auto* c_run = cli.add_subcommand("run", "Run a scene; writes scene.resolved.toml and diagnostics.h5");
  auto* run_scene = c_run->add_option("scene", run.scene, "Scene file (TOML)");
  auto* run_restart = c_run->add_option(
      "--restart", run.restart, "Continue from a checkpoint (checkpoint.h5 or last_good.h5)");
  run_scene->excludes(run_restart);
  c_run->add_flag("--frames", run.frames, "Render PNG frames into OUT/frames (render.frames)");
  c_run->add_flag("--movie", run.movie, "Render frames and encode OUT/movie.mp4 (render.movie)");
  c_run->add_option("--out", run.out, "Output folder (default: out/<scene name>)");
  c_run->add_flag("--overwrite", run.overwrite,
                  "Replace the output of another run in the folder (else refused with exit 2)");
  c_run->add_option("--set", run.overrides, "Override a scene key: key.path=value (repeatable)");
  c_run->add_option("--dx", run.dx,
                    "Run at this particle spacing [m]: membrane nodes scale with it, their "
                    "stiffnesses keep the bending and stretching moduli")
      ->check(kFinite & CLI::Range(5e-8, 1e-5))
      ->excludes(run_restart);
  c_run->add_option("--threads", run.threads, "OpenMP threads (default: all cores)")
      ->check(kThreads);
  c_run->add_option("--replicas", run.replicas,
                    "Run K replicas that differ only by the fluid lattice's 1e-6 dx jitter "
                    "(domain.lattice_seed = the scene's + r) into OUT/replica_<r>, then their "
                    "mean and spread into OUT/ensemble.h5")
      ->check(CLI::Range(1, rbcflow::kMaxReplicas))
      ->excludes(run_restart);

  std::string check_scene;
  std::vector<std::string> check_overrides;
  auto* c_check = cli.add_subcommand("check", "Parse and check a scene without running it");
  c_check->add_option("scene", check_scene, "Scene file (TOML)")->required();
  c_check->add_option("--set", check_overrides, "Override a scene key: key.path=value");

  ValidateOptions val;
  auto* c_val = cli.add_subcommand(
      "validate", "Compare Poiseuille and Couette flow with the series solutions (model.md §6)");
  c_val->add_option("case", val.which, "poiseuille, couette or all")
      ->check(CLI::IsMember({"poiseuille", "couette", "all"}));
  c_val->add_flag("--json", val.json, "One JSON object per line");
  c_val->add_option("--resolutions", val.resolutions, "Particles across the gap")
      ->check(CLI::Range(4, 400));

  BenchOptions bench;
  auto* c_bench = cli.add_subcommand(
      "bench", "Time a periodic Poiseuille channel of 12,800 fluid particles and the two-cell "
               "capillary on 1 and 2 threads; or, with --convergence, the error against the "
               "particle spacing");
  c_bench->add_flag("--json", bench.json, "One JSON object per thread count");
  c_bench->add_option("--steps", bench.steps, "Steps per measurement")->check(CLI::Range(10, 1000000));
  c_bench->add_option("--threads", bench.threads, "Thread counts to measure")->check(kThreads);
  c_bench->add_option("--output-every", bench.output_every,
                      "Steps between frames when measuring the cost of output (0: skip)")
      ->check(CLI::Range(0, 1000000));
  c_bench->add_flag("!--no-capillary", bench.capillary, "Skip the two-cell capillary timing");
  ConvergenceOptions conv;
  bool convergence = false;
  auto* bench_conv = c_bench->add_flag(
      "--convergence", convergence,
      "Run the single-cell capillary at each --dx to --end and print DI, velocity, particles, "
      "steps and wall time per spacing, with the differences to the finest (a resumable sweep "
      "into --out; under mpirun over the ranks)");
  SensitivityOptions sens;
  bool sensitivity = false;
  auto* bench_sens = c_bench->add_flag(
      "--sensitivity", sensitivity, "Run SCENE (default: the two-cell capillary) under each numerical knob "
      "alone (sound-speed factor 20/40/80, time.cfl 1/0.5, dx and 3/4 dx, sph.h_factor 1.2/1.5, "
      "4 replicas) and print each cell's DI, velocity and centre distance at 1/4..4/4 of the end, "
      "with the differences to the reference and to the replica spread (a resumable sweep into "
      "--out; under mpirun over the ranks)");
  bench_sens->excludes(bench_conv);
  c_bench->add_option("scene", sens.scene, "Scene of --sensitivity")->needs(bench_sens);
  std::string bench_out;
  auto* bench_out_opt = c_bench->add_option(
      "--out", bench_out, "Run folders of --sensitivity (default: out/sensitivity/<scene name>) "
                          "or --convergence (default: out/convergence)");
  c_bench->add_option("--set", sens.overrides, "Override a scene key in every run of "
                                               "--sensitivity: key.path=value")->needs(bench_sens);
  auto* bench_dx = c_bench->add_option(
      "--dx", conv.dx, "Particle spacings for --convergence [m]; with --sensitivity one "
                        "spacing, the reference's (cells rescaled; default: the scene's)")
      ->check(kFinite & CLI::Range(5e-8, 1e-6));
  auto* bench_end = c_bench->add_option(
      "--end", conv.end, "Simulated time for --convergence [s] (default 2e-4); with "
                          "--sensitivity time.end of every run (default: the scene's)")
      ->check(CLI::Range(1e-7, 1e-2));

  auto* c_keys = cli.add_subcommand("keys", "Print the reference of every scene key (Markdown)");

  ShapeOptions shape;
  auto* c_shape = cli.add_subcommand("shape", "Rest shape of a cell membrane: length, thickness, area");
  c_shape->add_option("--radius", shape.radius, "Initial circle radius r_c [m] (default 2.8e-6)")
      ->check(CLI::Range(1e-7, 1e-4));
  c_shape->add_option("--area-ratio", shape.area_ratio, "Target area / circle area s* (default 0.54)")
      ->check(CLI::Range(0.3, 1.0));
  c_shape->add_option("--nodes", shape.nodes, "Membrane nodes in the ring, as cells[].nodes (default 88)")
      ->check(CLI::Range(16, 1000));
  c_shape->add_flag("--json", shape.json, "One JSON object, SI units");

  SweepOptions sweep;
  auto* c_sweep = cli.add_subcommand(
      "sweep", "Check or run every variation of one or several study files; under mpirun the "
               "runs are spread over the ranks. A rerun skips complete variations and continues "
               "interrupted ones from their checkpoints; DIR/sweep.json records every variation");
  c_sweep->add_option("study", sweep.studies, "Study files (TOML, see assets/studies)")->required();
  c_sweep->add_option("--out", sweep.out,
                      "Output folder (default: out/<study name>, or out/sweep for several "
                      "studies); a variation runs in OUT/<study>/<variation>");
  c_sweep->add_flag("--check", sweep.check_only, "Only check every variation");
  c_sweep->add_option("--threads", sweep.threads, "OpenMP threads per run (default: all cores)")
      ->check(kThreads);
  c_sweep->add_flag("--retry-failed", sweep.retry_failed,
                    "Run the variations that failed before again, from the start");
  c_sweep->add_option("--set", sweep.overrides,
                      "Override a scene key in every variation: key.path=value (repeatable)");
  c_sweep->add_option("--dx", sweep.dx, "Run every variation at this particle spacing [m]")
      ->check(kFinite & CLI::Range(5e-8, 1e-5));
  c_sweep->add_option("--checkpoint-seconds", sweep.checkpoint_seconds,
                      "Wall seconds between a run's checkpoints (default 60)")
      ->check(CLI::Range(1.0, 86400.0));
  c_sweep->add_option("--rank-timeout", sweep.rank_timeout,
                      "Seconds without a word from a rank before its run is handed to another "
                      "(default 600)")
      ->check(CLI::Range(5.0, 86400.0));

  ReportOptions report;
  auto* c_report = cli.add_subcommand(
      "report", "An HTML report of sweep folders: per study the paper-style figures, frames at the "
                "paper's snapshot times, every finding of the paper checked, and the runs");
  c_report->add_option("dir", report.dirs, "Sweep folders (holding sweep.json)")->required();
  c_report->add_option("--out", report.out,
                       "The page (default: DIR/report.html); figures go to <page>_files/, the "
                       "findings also to <page>.json");

  MovieOptions movie;
  auto* c_movie = cli.add_subcommand("movie", "Encode a run's PNG frames into OUT/movie.mp4 (ffmpeg)");
  c_movie->add_option("outdir", movie.dir, "Output folder of a run")->required();
  c_movie->add_option("--fps", movie.fps, "Frames per second (default: the run's render.fps)")
      ->check(CLI::Range(1, 120));
  RenderOptions rend;
  auto* c_render = cli.add_subcommand(
      "render", "Render PNG frames (OUTDIR/frames/frame_NNNNNN.png) from OUTDIR/series.pvd");
  c_render->add_option("outdir", rend.out, "Output folder of a run")->required();
  c_render->add_option("--frame", rend.frame, "Only frame N of the series (counted from 0)")
      ->check(CLI::NonNegativeNumber);
  c_render->add_option("--color-by", rend.color_by,
                       "Colour the fluid by a particle field (pressure, speed, ...)");
  c_render->add_option("--width", rend.width, "Image width [px] (default 1280)")
      ->check(CLI::Range(64, 8192));
  c_render->add_option("--height", rend.height, "Image height [px] (default: domain aspect)")
      ->check(CLI::Range(32, 8192));

  PlotOptions plot;
  auto* c_plot = cli.add_subcommand(
      "plot", "Plot DI, velocity, distance and dP per cell against time (OUT/plots/*.png)");
  c_plot->add_option("outdir", plot.runs, "Output folders of runs, overlaid")->required();
  c_plot->add_option("--out", plot.out, "Folder for plots/ (default: the first OUTDIR)");

  GuiOptions gui;
  auto* c_gui = cli.add_subcommand(
      "gui", "Interactive window: the live simulation and a panel that edits it (needs X)");
  c_gui->add_option("scene", gui.scene, "Scene file (TOML)")->required();
  c_gui->add_option("--set", gui.overrides, "Override a scene key: key.path=value (repeatable)");
  c_gui->add_option("--script", gui.script,
                    "Drive the panel from a file of actions (see app/interactive/gui_script.hpp)");
  c_gui->add_option("--out", gui.out,
                    "Folder for screenshots, recordings, saved scenes (default: out/gui/<scene name>)");
  c_gui->add_option("--threads", gui.threads, "Solver threads (default: all cores but one)")
      ->check(kThreads);
  c_gui->add_option("--width", gui.width, "Window width [px] (default 1600)")
      ->check(CLI::Range(640, 8192));
  c_gui->add_option("--height", gui.height, "Window height [px] (default 900)")
      ->check(CLI::Range(480, 8192));

  // --gl on the commands that render: the same as RBCFLOW_GL (render/offscreen.hpp), which it sets
  // before any thread starts.
  std::string gl;
  for (CLI::App* c : {c_run, c_render, c_plot, c_gui})
    c->add_option("--gl", gl, "OpenGL backend: auto (EGL, then GLX on $DISPLAY), egl or glx "
                              "(default: $RBCFLOW_GL, else auto)")
        ->check(CLI::IsMember({"auto", "egl", "glx"}));

  try {
    cli.parse(argc, argv);
    if (*c_run && run.scene.empty() && run.restart.empty())
      throw CLI::RequiredError("run needs a scene file or --restart CHECKPOINT");
    // --dx and --end belong to --convergence or --sensitivity; --sensitivity takes one spacing.
    if (*c_bench && !convergence && !*bench_sens &&
        (bench_dx->count() || bench_end->count() || bench_out_opt->count()))
      throw CLI::ValidationError("--dx, --end and --out need --convergence or --sensitivity");
    // --sensitivity and --convergence are studies: no timing options, one thread count.
    auto studyOptions = [&](const std::string& flag) {
      if (c_bench->get_option("--threads")->count() > 1)
        throw CLI::ValidationError(flag + " takes one --threads: the threads of each run");
      for (const char* timing : {"--steps", "--output-every", "--no-capillary"})
        if (c_bench->get_option(timing)->count())
          throw CLI::ValidationError(std::string(timing) + " times the bench; " + flag +
                                     " runs each case to its end time (--end)");
    };
    if (*c_bench && convergence) {
      studyOptions("--convergence");
      conv.out = bench_out;
      conv.json = bench.json;
      if (c_bench->get_option("--threads")->count()) conv.threads = bench.threads.front();
    }
    if (*c_bench && *bench_sens) {
      if (bench_dx->count() > 1)
        throw CLI::ValidationError("--sensitivity takes one --dx: the reference's spacing");
      studyOptions("--sensitivity");
      if (bench_dx->count()) sens.dx = conv.dx.front();
      if (bench_end->count()) sens.end = conv.end;
      sens.out = bench_out;
      if (c_bench->get_option("--threads")->count()) sens.threads = bench.threads.front();
      sens.json = bench.json;
    }
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  if (!gl.empty()) setenv("RBCFLOW_GL", gl.c_str(), 1);

  try {
    if (*c_run) return runCommand(run);
    if (*c_check) return checkCommand(check_scene, check_overrides);
    if (*c_val) return validateCommand(val);
    if (*c_bench && *bench_sens) return sensitivityCommand(sens);
    if (*c_bench && convergence) return convergenceStudy(conv);
    if (*c_bench) return benchCommand(bench);
    if (*c_keys) return keysCommand();
    if (*c_shape) return shapeCommand(shape);
    if (*c_sweep) return sweepCommand(sweep);
    if (*c_report) return reportCommand(report);
    if (*c_movie) return movieCommand(movie);
    if (*c_render) return renderCommand(rend);
    if (*c_plot) return plotCommand(plot);
    if (*c_gui) return guiCommand(gui);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rbcflow: error: %s\n", e.what());
    return kExitFailure;
  }
  return kExitBadInput;
}
