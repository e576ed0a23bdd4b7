// Deterministic reductions: sums over fixed blocks of particles, combined in block order, so a
// result is bitwise the same for any number of threads.
#pragma once

#include <cstddef>
#include <vector>

namespace rbcflow {

constexpr std::size_t kReduceBlock = 1024;

template <class F>
double blockSum(std::size_t n, F&& term) {
  const std::size_t nb = (n + kReduceBlock - 1) / kReduceBlock;
  std::vector<double> partial(nb, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < nb; ++b) {
    double s = 0;
    const std::size_t end = std::min(n, (b + 1) * kReduceBlock);
    for (std::size_t i = b * kReduceBlock; i < end; ++i) s += term(i);
    partial[b] = s;
  }
  double s = 0;
  for (double x : partial) s += x;
  return s;
}

}  // namespace rbcflow
