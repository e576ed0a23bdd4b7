// HDF5 output: the diagnostics time series (diagnostics.h5) and particle states (last good state).
// Files are written under a temporary name (".part") and renamed when closed, so a file with the
// final name is always complete.
#pragma once

#include <memory>
#include <string>

#include "solver/simulation.hpp"

namespace rbcflow {

class DiagnosticsFile {
 public:
  // Creates `path`.part; `resolved_scene` (TOML text) is stored as the root attribute "scene".
  // Throws std::runtime_error naming the file when it cannot be created.
  DiagnosticsFile(const std::string& path, const std::string& resolved_scene);
  ~DiagnosticsFile();
  DiagnosticsFile(const DiagnosticsFile&) = delete;
  DiagnosticsFile& operator=(const DiagnosticsFile&) = delete;

  // Append one row to every series of /global (and of /cells/cell_<k> for each cell) and flush
  // it to disk. The number of cells must not change between rows.
  void append(const GlobalDiagnostics& g, const std::vector<CellDiagnostics>& cells = {});
  // Record how the run ended (root attribute "status") and rename to the final name.
  void close(const std::string& status);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Write the last good state of `sim` (positions, velocities, density, pressure, kind) to `path`,
// through a temporary name. Throws std::runtime_error on failure.
void writeSavedState(const std::string& path, const Simulation& sim, const std::string& status);

}  // namespace rbcflow
