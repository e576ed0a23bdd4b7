// Plots of a run's per-cell diagnostics (diagnostics.h5), like the paper's figures: deformation
// index, mean x-velocity, centre distance to the next cell and ΔP per cell, each against time.
// Several runs are overlaid: a cell keeps its frame colour (kCellPalette), a run its line style
// (solid, dashed, dotted, ...), and the legend names "run-folder role" (single, leading, middle,
// trailing: cellRoles). VTK charts rendered
// through an OffscreenContext of their own, so they can be drawn on any thread.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rbcflow::render {

// The per-cell series of one run, converted to plotting units.
struct RunDiagnostics {
  std::string name;       // the run folder's name
  std::vector<double> t;  // time [ms]
  struct Cell {
    std::vector<double> di;             // deformation index [-]
    std::vector<double> velocity_x;     // mean x-velocity [mm/s]
    std::vector<double> next_distance;  // centre distance to the next cell [µm], 0: none
    std::vector<double> dp;             // ΔP across the cell [Pa]
    std::vector<double> centroid_x;     // centre x [µm]
    std::vector<double> inclination;    // principal axis angle to +x [deg]
    std::string role;                   // single, leading, middle or trailing (cellRoles)
  };
  std::vector<Cell> cells;  // empty: the run has no cells
  // For the mean of replicas (app/studies/ensemble.hpp): the smallest and largest replica's values per
  // row, drawn as a band around each curve; empty for one run.
  std::vector<Cell> lower, upper;
};

// Read RUN/diagnostics.h5. Throws std::runtime_error naming the file and the dataset when the
// file is missing or unreadable, a series is missing or has an unexpected unit.
RunDiagnostics readRunDiagnostics(const std::filesystem::path& run);

// The plot files, in the order written: di.png, velocity.png, distance.png, dp.png,
// inclination.png.
const std::vector<std::string>& plotFileNames();

// Write OUT_DIR/plots/{di,velocity,distance,dp}.png from the runs' diagnostics (each via a
// temporary name and a rename). Runs without cells are left out; the returned notes say which.
// Throws std::runtime_error with a message naming the file when a run cannot be read, when no
// run has cells, or when a plot cannot be written; OffscreenError when no GL context exists.
// `names`, when given, label the runs in the legends instead of their folders' names.
std::vector<std::string> writeRunPlots(const std::vector<std::filesystem::path>& runs,
                                       const std::filesystem::path& out_dir,
                                       const std::vector<std::string>& names = {});

// The same plots of diagnostics already read (each labelled by its name), with a band where a
// run has lower and upper values. Throws as writeRunPlots does.
std::vector<std::string> writeDiagnosticsPlots(std::vector<RunDiagnostics> runs,
                                               const std::filesystem::path& out_dir);

}  // namespace rbcflow::render
