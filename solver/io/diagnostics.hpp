// The per-cell diagnostics of a run as one table (name, SI unit, meaning, how a CellDiagnostics
// gives it), and the one reader of diagnostics.h5 beside its writer (solver/io/h5_output.hpp).
// The writer creates one dataset per row under /cells/cell_<k>/; the reader returns them in SI
// units; plots, ensembles, findings, sweeps and the report read runs through it. Adding a cell
// diagnostic is one row here (ARCHITECTURE.md, "How to add a diagnostic").
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "solver/step/simulation.hpp"

namespace rbcflow {

struct CellSeriesInfo {
  std::string_view name;  // dataset name under /cells/cell_<k>/
  std::string_view unit;  // SI unit, "-" for dimensionless (the dataset's "unit" attribute)
  std::string_view doc;   // the dataset's "description" attribute
  double (*value)(const CellDiagnostics&);  // the value of one row
};
// Every per-cell series, in the order the writer creates them.
const std::vector<CellSeriesInfo>& cellSeries();
// The index of the series called `name` in cellSeries(); throws std::invalid_argument if none.
std::size_t cellSeriesIndex(std::string_view name);

// A run's diagnostics.h5 in SI units.
struct RunSeries {
  std::filesystem::path file;
  std::string status;               // root attribute "status" ("running", "complete", ...)
  std::string scene;                // root attribute "scene": the resolved scene's TOML
  std::vector<std::uint64_t> step;  // /global/step
  std::vector<double> t;            // /global/t [s]
  // Every other series of /global by name, as doubles in their SI unit (dt, kinetic_energy,
  // max_density_deviation, flow_rate, max_speed, leaks, binding_limit).
  std::map<std::string, std::vector<double>, std::less<>> global;
  struct Cell {
    // One vector per cellSeries() entry, in its order; empty for a series the file lacks (one
    // written before the series existed).
    std::vector<std::vector<double>> values;
    std::vector<bool> present;  // per entry: the file has the series
    std::string role;  // single, leading, middle or trailing (cellRoles of the first centroids)
    // The series called `name`; throws std::runtime_error naming the file and the dataset
    // when the file lacks it.
    const std::vector<double>& operator[](std::string_view name) const;
    std::filesystem::path file;  // for that message
    std::size_t index = 0;       // k of /cells/cell_<k>
  };
  std::vector<Cell> cells;  // cell_0, cell_1, ...; empty: the run has no cells
};

// Read `file` (a run's diagnostics.h5). Throws std::runtime_error naming the file (and the
// dataset) when it is missing or unreadable, or a series has another unit than the table's.
RunSeries readRunSeries(const std::filesystem::path& file);

}  // namespace rbcflow
