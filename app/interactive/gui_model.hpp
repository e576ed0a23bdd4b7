// What the interactive panel edits and shows, kept apart from any widget toolkit so that it is
// unit-tested without a window: the cell spacings and the assignments that move the cells, and
// the history behind the live plots.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "solver/io/snapshot.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

// The paper's spacings along the channel: l[0] = x of cell 0's centre (its distance from the
// inlet at x = 0), l[k] = x-distance from cell k-1's centre to cell k's (k >= 1). Cells are
// taken in scene order, as the paper's scenes list them upstream first.
std::vector<double> cellSpacings(const SceneSpec& s);

// The assignments ("cells[k].center=[x, y]") that put the cells at spacings `l` (one per cell),
// keeping each centre's y. Only moved cells get an assignment.
std::vector<std::string> spacingAssignments(const SceneSpec& s, const std::vector<double>& l);

// The largest spacing a slider offers: the domain length [m].
double maxSpacing(const SceneSpec& s);

// "key=value" for --set and SimWorker::set, with the value written so it reads back exactly.
std::string assignment(const std::string& element_key, double value);

// Per-cell DI and mean x-velocity against time, for the live plots. Samples arrive from the
// worker's mailbox; a rebuild (new build number) or a time going backwards starts afresh.
// Memory stays bounded: past `capacity` samples every other one is dropped (the plot keeps its
// whole time span at half the density).
class CellHistory {
 public:
  explicit CellHistory(std::size_t capacity = 2000) : capacity_(capacity) {}

  void add(std::uint64_t build, const FrameSnapshot& frame);
  void clear();

  std::size_t cells() const { return di_.size(); }
  const std::vector<double>& t() const { return t_; }                          // [s]
  const std::vector<double>& di(std::size_t cell) const { return di_[cell]; }  // [-]
  const std::vector<double>& u(std::size_t cell) const { return u_[cell]; }    // [m/s]

 private:
  std::size_t capacity_;
  std::optional<std::uint64_t> build_;
  std::vector<double> t_;
  std::vector<std::vector<double>> di_, u_;
};

}  // namespace rbcflow::app
