// HDF5 output: the diagnostics time series (diagnostics.h5).
// Files are written under a temporary name (".part") and renamed when closed, so a file with the
// final name is always complete.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "solver/simulation.hpp"

namespace rbcflow {

class DiagnosticsFile {
 public:
  // Creates `path`.part; `resolved_scene` (TOML text) is stored as the root attribute "scene".
  // Throws std::runtime_error naming the file when it cannot be created.
  DiagnosticsFile(const std::string& path, const std::string& resolved_scene);
  // Continue the series of an existing complete `path` (a restarted run): its rows before step
  // `first_new_step` are kept, later ones dropped, and new rows follow them. Without an
  // existing file this starts a new one. Throws std::runtime_error naming the file when it is not
  // a diagnostics file of this layout.
  DiagnosticsFile(const std::string& path, const std::string& resolved_scene,
                  std::uint64_t first_new_step);
  ~DiagnosticsFile();
  DiagnosticsFile(const DiagnosticsFile&) = delete;
  DiagnosticsFile& operator=(const DiagnosticsFile&) = delete;

  // Append one row to every series of /global (and of /cells/cell_<k> for each cell) and flush
  // it to disk. The number of cells must not change between rows.
  void append(const GlobalDiagnostics& g, const std::vector<CellDiagnostics>& cells = {});
  // Record how the run ended (root attribute "status") and rename to the final name.
  void close(const std::string& status);

  struct Impl;  // opaque: the HDF5 handles

 private:
  std::unique_ptr<Impl> impl_;
};


}  // namespace rbcflow
