// The role of each cell in the flow (+x): "single" when it is alone; otherwise the most
// downstream cell is "leading", the most upstream "trailing" and the others "middle", by their
// initial centre x (the paper's names). One definition for the plots, the report and the window.
#pragma once

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

namespace rbcflow {

inline std::vector<std::string> cellRoles(const std::vector<double>& initial_x) {
  const std::size_t n = initial_x.size();
  std::vector<std::string> roles(n, n == 1 ? "single" : "middle");
  if (n < 2) return roles;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return initial_x[a] < initial_x[b]; });
  roles[order.front()] = "trailing";
  roles[order.back()] = "leading";
  return roles;
}

}  // namespace rbcflow
