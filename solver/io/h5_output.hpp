// HDF5 output: the diagnostics time series (diagnostics.h5).
// Files are written under a temporary name (".part") and renamed when closed, so a file with the
// final name is always complete. At every checkpoint the rows so far are also copied, flushed, to
// a journal (`path`.ckpt, via a rename): after SIGKILL or a power cut, the journal holds every row
// up to the last checkpoint, and a restart from that checkpoint continues it.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "solver/step/simulation.hpp"

namespace rbcflow {

// The file a restart continues: `path`, or its journal `path`.ckpt when that holds later rows
// (a run that did not close), whichever has the later last row when both exist.
std::string diagnosticsResumeSource(const std::string& path);

class DiagnosticsFile {
 public:
  // Creates `path`.part; `resolved_scene` (TOML text) is stored as the root attribute "scene".
  // Throws std::runtime_error naming the file when it cannot be created.
  DiagnosticsFile(const std::string& path, const std::string& resolved_scene);
  // Continue the series of an existing `path` or its journal (diagnosticsResumeSource; a
  // restarted run): its rows before step `first_new_step` are kept, later ones dropped, and new
  // rows follow them. Without either file this starts a new one. Throws std::runtime_error
  // naming the file when it is not a diagnostics file of this layout.
  DiagnosticsFile(const std::string& path, const std::string& resolved_scene,
                  std::uint64_t first_new_step);
  ~DiagnosticsFile();
  DiagnosticsFile(const DiagnosticsFile&) = delete;
  DiagnosticsFile& operator=(const DiagnosticsFile&) = delete;

  // Append one row to every series of /global (and of /cells/cell_<k> for each cell) and flush
  // it to disk. The number of cells must not change between rows.
  void append(const GlobalDiagnostics& g, const std::vector<CellDiagnostics>& cells = {});
  // Record the run this file belongs to (root attribute "run_id").
  void setRunId(const std::string& id);
  // Copy the rows written so far to the journal `path`.ckpt (flushed, fsync'ed, renamed into
  // place). Throws std::runtime_error naming the file.
  void journal();
  // Record how the run ended (root attribute "status"), rename to the final name and remove the
  // journal.
  void close(const std::string& status);

  struct Impl;  // opaque: the HDF5 handles

 private:
  std::unique_ptr<Impl> impl_;
};


}  // namespace rbcflow
