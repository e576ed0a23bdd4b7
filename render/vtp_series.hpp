// A ParaView series: one binary, zlib-compressed .vtp file per frame in DIR/vtk/ and the index
// DIR/series.pvd listing each file with its physical time. Every file is written under a
// temporary name and renamed when complete; the index is rewritten after each frame, so at any
// moment it lists only complete frames.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "solver/io/series_index.hpp"
#include "solver/io/snapshot.hpp"

class vtkPolyData;

namespace rbcflow::render {

// The index's entries and reader (solver/io/series_index.hpp), under the renderer's names too.
using rbcflow::SeriesEntry;
using rbcflow::readSeriesIndex;

// Read one frame file written by VtpSeries. Throws std::runtime_error naming the file when it is
// missing, unreadable or not an rbcflow frame.
vtkSmartPointer<vtkPolyData> readFrameFile(const std::filesystem::path& vtp);

class VtpSeries {
 public:
  // `fields`: particle fields written besides "kind" and "cell" (names from particleFields()).
  // Throws std::runtime_error naming the folder when DIR/vtk cannot be created.
  VtpSeries(std::filesystem::path dir, std::vector<std::string> fields);

  // Write one frame and update the index. Throws std::runtime_error naming the file on an I/O
  // error, or when `s` belongs to a different scene than the series' first frame.
  void write(const FrameSnapshot& s);

  // Keep the frames before time `t` of an existing DIR/series.pvd (a restarted run continues its
  // series) and drop the rest. Returns the number kept.
  std::size_t resumeBefore(double t);

  const std::filesystem::path& indexPath() const { return index_; }
  std::size_t frames() const { return entries_.size(); }

 private:
  void writeIndex() const;

  std::filesystem::path dir_, index_;
  std::vector<std::string> fields_;
  std::vector<SeriesEntry> entries_;
  std::uint64_t fingerprint_ = 0;
  bool have_fingerprint_ = false;
};

}  // namespace rbcflow::render
