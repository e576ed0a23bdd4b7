// RunOutput: the files of one run folder, written on a WriterThread from FrameSnapshots.
//   diagnostics.h5      a row per output time (global and per-cell series)
//   series.pvd, vtk/    a .vtp frame every output.frame_every rows (output.vtk)
//   fields.h5           the same frames' particle fields (output.h5_fields)
//   frames/             PNG frames (render.frames), rendered on the writer thread, numbered
//                       frame_NNNNNN.png by frame index as `rbcflow render` numbers them
//   checkpoint.h5       the latest checkpoint
// The stepping thread only takes snapshots and posts them; writer errors come back as
// std::runtime_error from the next call.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "app/run/writer_thread.hpp"
#include "render/frame_renderer.hpp"
#include "render/offscreen.hpp"
#include "render/vtp_series.hpp"
#include "solver/io/checkpoint.hpp"
#include "solver/io/h5_fields.hpp"
#include "solver/io/h5_output.hpp"
#include "solver/io/snapshot.hpp"

namespace rbcflow::app {

// A new run's id: UTC time and 32 random bits, "20261216-194512-3fa2b1c4".
std::string newRunId();
// The id of the run whose output `dir` holds (diagnostics.h5, its journal or .part, or
// checkpoint.h5): nullopt when it holds none, "" for output written before run ids.
std::optional<std::string> folderRunId(const std::filesystem::path& dir);

class RunOutput {
 public:
  // Opens the files in `dir` (created if missing). With `resume` (the checkpoint's step and
  // time), existing series keep what they hold before that point and continue from there.
  struct Resume {
    std::uint64_t step;
    double t;
    std::size_t frames;  // frames the run wrote before that point (PNG numbering continues)
  };
  RunOutput(const std::filesystem::path& dir, const SceneSpec& spec, const std::string& scene,
            std::optional<Resume> resume, const std::string& run_id = "");
  ~RunOutput();

  // A diagnostics row only.
  void row(const GlobalDiagnostics& g, std::vector<CellDiagnostics> cells);
  // A diagnostics row and a frame for every frame writer.
  void frame(FrameSnapshot s);
  // Write `c` to checkpoint.h5 (or `name` in the folder), replacing the previous one, after the
  // diagnostics rows so far are made durable (DiagnosticsFile::journal); it takes the run's id.
  void checkpoint(Checkpoint c, const std::string& name = "checkpoint.h5");
  // Rethrow a writer error, if any.
  void check() { thread_.check(); }
  // Wait for every queued write, then close the files with `status`.
  void close(const std::string& status);

  std::size_t framesWritten() const { return frames_; }
  // The OpenGL backend and renderer PNG frames were drawn with ("" if none); valid after close().
  const std::string& glDescription() const { return gl_description_; }
  // CPU time spent writing so far, on the writer thread [s] (all of it: see the constructor).
  double writerCpuSeconds() { return thread_.cpuSeconds(); }

 private:
  void writePng(const FrameSnapshot& s);

  std::filesystem::path dir_;
  std::string scene_;
  std::string run_id_;  // stamped on the diagnostics and every checkpoint
  DiagnosticsFile diag_;
  std::unique_ptr<render::VtpSeries> vtp_;
  std::unique_ptr<FieldsFile> fields_;
  // PNG frames (render.frames): the GL context is made on the writer thread, at the first frame.
  bool png_ = false;
  render::FrameStyle style_;
  std::vector<std::string> png_fields_;  // what the renderer needs in its polydata
  std::unique_ptr<render::OffscreenContext> gl_;
  std::unique_ptr<render::FrameRenderer> renderer_;
  std::string gl_description_;
  std::size_t png_index_ = 0;
  std::size_t frames_ = 0;
  bool closed_ = false;
  WriterThread thread_;  // last: joined before the files above are destroyed
};

}  // namespace rbcflow::app
