// The index of a ParaView series (series.pvd, written by render::VtpSeries): which frame files
// it lists and at which times. Plain text, so it is read here, without VTK, by the renderer, the
// report, a restart and the fuzz tests alike.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rbcflow {

// One frame listed in a series index.
struct SeriesEntry {
  double t;          // physical time [s]
  std::string file;  // relative to the index
};

// The frames listed in the text of a series.pvd, in order: only the lines VtpSeries writes,
// <DataSet timestep="..." part="0" file="..."/>; other lines, and entries whose time is not a
// number, are ignored.
std::vector<SeriesEntry> parseSeriesIndex(std::string_view text);

// The same from a file; nullopt if it cannot be opened or is not a regular file of at most 64 MB.
std::optional<std::vector<SeriesEntry>> readSeriesIndex(const std::filesystem::path& index);

}  // namespace rbcflow
