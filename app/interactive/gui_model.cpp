#include "app/interactive/gui_model.hpp"

#include <algorithm>
#include <cmath>

namespace rbcflow::app {

std::vector<double> cellSpacings(const SceneSpec& s) {
  std::vector<double> l;
  for (std::size_t k = 0; k < s.cells.size(); ++k)
    l.push_back(k == 0 ? s.cells[0].center.x() : s.cells[k].center.x() - s.cells[k - 1].center.x());
  return l;
}

std::vector<std::string> spacingAssignments(const SceneSpec& s, const std::vector<double>& l) {
  std::vector<std::string> out;
  double x = 0;
  for (std::size_t k = 0; k < s.cells.size() && k < l.size(); ++k) {
    // Centres follow from the spacings cumulatively.
    x = k == 0 ? l[0] : x + l[k];
    const Vec2 c = s.cells[k].center;
    if (x == c.x()) continue;
    out.push_back("cells[" + std::to_string(k) + "].center=" + formatTomlValue(Vec2(x, c.y())));
  }
  return out;
}

double maxSpacing(const SceneSpec& s) {
  return s.length;
}

std::string assignment(const std::string& element_key, double value) {
  return element_key + "=" + formatTomlValue(value);
}

void CellHistory::clear() {
  build_.reset();
  t_.clear();
  di_.clear();
  u_.clear();
}

void CellHistory::add(std::uint64_t build, const FrameSnapshot& frame) {
  // A new scene or a reset: the old curves belong to another run.
  if (build_ != build || (!t_.empty() && frame.t < t_.back()) || di_.size() != frame.cells.size())
    clear();
  build_ = build;
  if (di_.empty()) {
    di_.resize(frame.cells.size());
    u_.resize(frame.cells.size());
  }
  // One sample per simulated time: a repeated publish (a pause, a refused edit) adds nothing.
  if (!t_.empty() && frame.t == t_.back()) return;
  t_.push_back(frame.t);
  for (std::size_t k = 0; k < frame.cells.size(); ++k) {
    di_[k].push_back(frame.cells[k].di);
    u_[k].push_back(frame.cells[k].velocity.x());
  }
  // Halve the density once full, keeping the first and the newest sample.
  if (t_.size() > capacity_) {
    auto halve = [](std::vector<double>& v) {
      std::size_t j = 0;
      for (std::size_t i = 0; i < v.size(); i += 2) v[j++] = v[i];
      if ((v.size() - 1) % 2 != 0) v[j++] = v.back();
      v.resize(j);
    };
    halve(t_);
    for (auto& d : di_) halve(d);
    for (auto& d : u_) halve(d);
  }
}

}  // namespace rbcflow::app
