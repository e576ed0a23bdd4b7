#include "solver/step/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "solver/base/buffer.hpp"

namespace rbcflow {

namespace {

// Grid of square cells covering the particles; periodic axes use [0, size).
struct CellGrid {
  Vec2 lo{0, 0};
  int n[2] = {1, 1};
  bool periodic[2] = {false, false};

  // Distinct neighbour cells of c along one axis (handles grids of 1 or 2 cells when periodic).
  int around(int c, int axis, int out[3]) const {
    int count = 0;
    for (int d = -1; d <= 1; ++d) {
      int cc = c + d;
      if (periodic[axis]) cc = (cc + n[axis]) % n[axis];
      else if (cc < 0 || cc >= n[axis]) continue;
      if (std::find(out, out + count, cc) == out + count) out[count++] = cc;
    }
    return count;
  }
};

}  // namespace

void NeighborList::build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box,
                         double r_list, std::size_t n_full) {
  const std::size_t n = x.size();

  // Size the grid: periodic axes span the box exactly, other axes the particles' extent.
  CellGrid g;
  for (int k = 0; k < 2; ++k) {
    g.periodic[k] = box.periodic[k];
    double lo = 0, hi = box.size[k];
    if (!box.periodic[k]) {
      for (const Vec2& p : x) {
        lo = std::min(lo, p[k]);
        hi = std::max(hi, p[k]);
      }
      // Wall layers lie within 2 r_list of the box; a runaway particle beyond that (only after a
      // blow-up) is put in an edge cell instead of growing the grid without bound.
      lo = std::max(lo, -2 * r_list);
      hi = std::min(hi, box.size[k] + 2 * r_list);
    }
    g.lo[k] = lo;
    // On a periodic axis the cells must tile the box exactly and be at least r_list wide.
    g.n[k] = std::max(1, static_cast<int>(std::floor((hi - lo) / r_list)));
  }
  const double cell_x = box.periodic[0] ? box.size[0] / g.n[0] : r_list;
  const double cell_y = box.periodic[1] ? box.size[1] / g.n[1] : r_list;

  // Counting sort of particles into cells (stable, so order is deterministic).
  // Clamped before the conversion, so that a particle far outside (a state running away, which
  // the health check reports after the step) cannot overflow the integer; NaN goes to cell 0.
  auto index = [](double u, int n) {
    const double c = std::floor(u);
    return c >= 0 ? static_cast<int>(std::min(c, double(n - 1))) : 0;
  };
  auto cellOf = [&](const Vec2& p) {
    return std::pair{index((p[0] - g.lo[0]) / cell_x, g.n[0]), index((p[1] - g.lo[1]) / cell_y, g.n[1])};
  };
  const int n_cells = g.n[0] * g.n[1];
  std::vector<std::uint32_t> cell_start(n_cells + 1, 0), items(n);
  std::vector<std::uint32_t> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto [cx, cy] = cellOf(x[i]);
    cell_of[i] = static_cast<std::uint32_t>(cy * g.n[0] + cx);
    ++cell_start[cell_of[i] + 1];
  }
  for (int c = 0; c < n_cells; ++c) cell_start[c + 1] += cell_start[c];
  {
    std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) items[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Visit the candidate neighbours of i in a fixed order: i < n_full sees all, other fluid i
  // sees [0, n_full) and walls, wall i sees fluid.
  const double r2max = r_list * r_list;
  auto forEachNeighbor = [&](std::size_t i, auto&& emit) {
    const int cx = static_cast<int>(cell_of[i] % g.n[0]);
    const int cy = static_cast<int>(cell_of[i] / g.n[0]);
    int ax[3], ay[3];
    const int nxs = g.around(cx, 0, ax), nys = g.around(cy, 1, ay);
    const bool fluid_i = i < n_fluid, full_i = i < n_full;
    for (int b = 0; b < nys; ++b)
      for (int a = 0; a < nxs; ++a) {
        const int c = ay[b] * g.n[0] + ax[a];
        for (std::uint32_t k = cell_start[c]; k < cell_start[c + 1]; ++k) {
          const std::uint32_t j = items[k];
          if (j == i || (!fluid_i && j >= n_fluid) || (fluid_i && !full_i && j >= n_full && j < n_fluid))
            continue;
          if (box.separation(x[i], x[j]).squaredNorm() < r2max) emit(j);
        }
      }
  };

  // Two passes (count, then fill) so the lists are contiguous and built in parallel.
  offsets_.assign(n + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t c = 0;
    forEachNeighbor(i, [&](std::uint32_t) { ++c; });
    offsets_[i + 1] = c;
  }
  for (std::size_t i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
  // Every entry is written below.
  resizeKeep(nbr_, offsets_[n]);
  wall_begin_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t* out = nbr_.data() + offsets_[i];
    forEachNeighbor(i, [&](std::uint32_t j) { *out++ = j; });
    // Ascending order: better memory locality in the pair loops, independent of the grid.
    std::sort(nbr_.data() + offsets_[i], out);
    wall_begin_[i] = static_cast<std::uint32_t>(
        std::lower_bound(nbr_.data() + offsets_[i], out, static_cast<std::uint32_t>(n_fluid)) -
        nbr_.data());
  }

  x_at_build_ = x;
  ++builds_;
}

std::size_t NeighborList::memoryBytes() const {
  return offsets_.capacity() * sizeof(std::uint32_t) + nbr_.capacity() * sizeof(std::uint32_t) +
         wall_begin_.capacity() * sizeof(std::uint32_t) + x_at_build_.capacity() * sizeof(Vec2);
}

bool NeighborList::needsRebuild(const std::vector<Vec2>& x, const Box& box, double skin) const {
  if (x_at_build_.size() != x.size()) return true;
  const double limit2 = 0.25 * skin * skin;
  // Every step pays for this scan, so it runs on all threads as one vector loop: the largest
  // squared displacement, without an early exit.
  const std::size_t n = x.size();
  const MinImage mi(box);
  const double *X = x.data()->data(), *B = x_at_build_.data()->data();
  double worst = 0;
#pragma omp parallel for simd schedule(static) reduction(max : worst)
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = mi.x(X[2 * i] - B[2 * i]), dy = mi.y(X[2 * i + 1] - B[2 * i + 1]);
    worst = std::max(worst, dx * dx + dy * dy);
  }
  return worst > limit2;
}

}  // namespace rbcflow
