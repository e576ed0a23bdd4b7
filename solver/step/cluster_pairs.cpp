#include "solver/step/cluster_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "solver/base/buffer.hpp"

namespace rbcflow {

void ClusterPairs::build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box,
                         double r_list, double spacing, double unit) {
  // Columns along x about 2 spacings wide: a cluster of 4 then covers about 2 x 2 spacings.
  // A periodic axis is tiled exactly; otherwise the columns span the fluid's extent, clamped as
  // in NeighborList (a runaway particle after a blow-up goes into an edge column).
  double lo = 0, hi = box.size.x();
  if (!box.periodic[0]) {
    lo = hi = n_fluid ? x[0].x() : 0.0;
    for (std::size_t i = 0; i < n_fluid; ++i) {
      if (!std::isfinite(x[i].x())) continue;
      lo = std::min(lo, x[i].x());
      hi = std::max(hi, x[i].x());
    }
    lo = std::max(lo, -2 * r_list);
    hi = std::min(hi, box.size.x() + 2 * r_list);
  }
  const double want = 2.0 * spacing;
  const int ncol = std::max(1, static_cast<int>(box.periodic[0] ? std::floor((hi - lo) / want)
                                                                 : std::ceil((hi - lo) / want)));
  const double width = box.periodic[0] ? (hi - lo) / ncol : want;
  auto columnOf = [&](const Vec2& p) {
    const double c = std::floor((p.x() - lo) / width);
    return c >= 0 ? static_cast<int>(std::min(c, double(ncol - 1))) : 0;  // NaN: column 0
  };

  // Particles by column (stable counting sort), then by y within a column (ties by index).
  std::vector<std::uint32_t> col_start(ncol + 1, 0), order(n_fluid), col(n_fluid);
  for (std::size_t i = 0; i < n_fluid; ++i) ++col_start[(col[i] = columnOf(x[i])) + 1];
  for (int c = 0; c < ncol; ++c) col_start[c + 1] += col_start[c];
  {
    std::vector<std::uint32_t> fill(col_start.begin(), col_start.end() - 1);
    for (std::size_t i = 0; i < n_fluid; ++i) order[fill[col[i]]++] = static_cast<std::uint32_t>(i);
  }
  auto byY = [&](std::uint32_t a, std::uint32_t b) {
    const double ya = x[a].y(), yb = x[b].y();
    return ya < yb || (!(yb < ya) && a < b);  // NaN compares as neither: falls to the index
  };
#pragma omp parallel for schedule(dynamic)
  for (int c = 0; c < ncol; ++c)
    std::sort(order.begin() + col_start[c], order.begin() + col_start[c + 1], byY);

  // Clusters: kM consecutive particles of a column; the column's last cluster padded.
  std::vector<std::uint32_t> first_cluster(ncol + 1, 0);
  for (int c = 0; c < ncol; ++c)
    first_cluster[c + 1] = first_cluster[c] + (col_start[c + 1] - col_start[c] + kM - 1) / kM;
  const std::size_t nc = first_cluster[ncol];
  particle_.assign(nc * kM, kEmpty);
  slot_.assign(n_fluid, 0);
  for (int c = 0; c < ncol; ++c)
    for (std::uint32_t k = col_start[c]; k < col_start[c + 1]; ++k) {
      const std::size_t s = first_cluster[c] * kM + (k - col_start[c]);
      particle_[s] = order[k];
      slot_[order[k]] = static_cast<std::uint32_t>(s);
    }

  // Bounding boxes at the build: centre (the reference point) and half extent.
  ref_.assign(nc, Vec2::Zero());
  std::vector<Vec2> half(nc, Vec2::Zero());
  std::vector<int> column(nc);
  for (int c = 0; c < ncol; ++c)
    for (std::uint32_t q = first_cluster[c]; q < first_cluster[c + 1]; ++q) column[q] = c;
#pragma omp parallel for schedule(static)
  for (std::size_t q = 0; q < nc; ++q) {
    Vec2 a = x[particle_[q * kM]], b = a;
    for (std::size_t k = 1; k < kM && particle_[q * kM + k] != kEmpty; ++k) {
      a = a.cwiseMin(x[particle_[q * kM + k]]);
      b = b.cwiseMax(x[particle_[q * kM + k]]);
    }
    ref_[q] = 0.5 * (a + b);
    half[q] = 0.5 * (b - a);
  }

  // Candidate j-clusters of ci: the columns within reach (each once on a short periodic axis),
  // within a column (clusters in y order) those whose y range comes within r_list (all of them
  // on a periodic y), each periodic image whose boxes come within r_list (the nearest, and the
  // next only in a box not much wider than r_list), on ci's side of the pair only.
  const int reach = static_cast<int>(std::ceil(r_list / width)) + 1;
  const double r2 = r_list * r_list;
  auto onMySide = [nc](std::size_t ci, std::size_t cj) {
    const std::size_t d = (cj + nc - ci) % nc, back = nc - d;
    return d < back || (d == back && ci < cj);
  };
  struct Candidate {
    std::uint32_t j;
    float ox, oy;
  };
  // The images along one axis worth testing: n0 (nearest) and, when the box is short, n0 -+ 1.
  auto images = [&](int axis, double raw, double hi_, double hj, int out[3]) {
    if (!box.periodic[axis]) {
      out[0] = 0;
      return 1;
    }
    const double len = box.size[axis], q = std::nearbyint(raw / len);
    // Only a state running away puts clusters periods apart (or at NaN): no image of such a pair
    // comes within reach, and the nearest one is not an int.
    if (!(std::abs(q) < 1e6)) {
      out[0] = 0;
      return 1;
    }
    const int n0 = static_cast<int>(-q);
    int k = 0;
    out[k++] = n0;
    for (int dn : {-1, 1})
      if (std::abs(raw + (n0 + dn) * len) - hi_ - hj < r_list) out[k++] = n0 + dn;
    return k;
  };
  auto forEachPair = [&](std::size_t ci, auto&& emit) {
    int cols[64];
    int ncols = 0;
    for (int d = -reach; d <= reach; ++d) {
      int cc = column[ci] + d;
      if (box.periodic[0]) cc = ((cc % ncol) + ncol) % ncol;
      else if (cc < 0 || cc >= ncol) continue;
      if (std::find(cols, cols + ncols, cc) == cols + ncols && ncols < 64) cols[ncols++] = cc;
    }
    // Ascending cyclic distance from ci, so that a chunk's accesses run forward.
    std::sort(cols, cols + ncols, [&](int a, int b) {
      return (first_cluster[a] + nc - ci) % nc < (first_cluster[b] + nc - ci) % nc;
    });
    const double ylo = ref_[ci].y() - half[ci].y() - r_list, yhi = ref_[ci].y() + half[ci].y() + r_list;
    for (int k = 0; k < ncols; ++k) {
      std::uint32_t q0 = first_cluster[cols[k]], q1 = first_cluster[cols[k] + 1];
      if (!box.periodic[1]) {
        // Sorted by y, the clusters' top and bottom edges rise along the column.
        q0 = static_cast<std::uint32_t>(
            std::partition_point(ref_.begin() + q0, ref_.begin() + q1,
                                 [&](const Vec2& r) { return r.y() + half[&r - ref_.data()].y() < ylo; }) -
            ref_.begin());
        q1 = static_cast<std::uint32_t>(
            std::partition_point(ref_.begin() + q0, ref_.begin() + q1,
                                 [&](const Vec2& r) { return r.y() - half[&r - ref_.data()].y() <= yhi; }) -
            ref_.begin());
      }
      for (std::uint32_t cj = q0; cj < q1; ++cj) {
        const bool own = cj == ci;
        if (!own && !onMySide(ci, cj)) continue;
        const Vec2 raw = ref_[cj] - ref_[ci];
        int nx[3], ny[3];
        const int kx = images(0, raw.x(), half[ci].x(), half[cj].x(), nx);
        const int ky = images(1, raw.y(), half[ci].y(), half[cj].y(), ny);
        for (int a = 0; a < kx; ++a)
          for (int b = 0; b < ky; ++b) {
            // The cluster's own pairs once (no shift); its own images from one side only.
            if (own && (nx[a] < 0 || (nx[a] == 0 && ny[b] < 0))) continue;
            const Vec2 d = raw + Vec2(nx[a] * box.size.x(), ny[b] * box.size.y());
            const double gx = std::max(0.0, std::abs(d.x()) - half[ci].x() - half[cj].x());
            const double gy = std::max(0.0, std::abs(d.y()) - half[ci].y() - half[cj].y());
            if (gx * gx + gy * gy < r2)
              emit(Candidate{cj, narrow(d.x() / unit), narrow(d.y() / unit)},
                   own && nx[a] == 0 && ny[b] == 0);
          }
      }
    }
  };

  // Two passes (count, then fill), so that the lists are contiguous and built in parallel.
  pair_begin_.assign(nc + 1, 0);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t ci = 0; ci < nc; ++ci) {
    std::uint32_t n = 0;
    forEachPair(ci, [&](const Candidate&, bool) { ++n; });
    pair_begin_[ci + 1] = n;
  }
  for (std::size_t ci = 0; ci < nc; ++ci) pair_begin_[ci + 1] += pair_begin_[ci];
  const std::size_t np = pair_begin_[nc];
  // Every entry is written below.
  resizeKeep(pair_j_, np);
  resizeKeep(off_x_, np);
  resizeKeep(off_y_, np);
  own_.assign(nc, np);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::size_t ci = 0; ci < nc; ++ci) {
    std::size_t k = pair_begin_[ci];
    forEachPair(ci, [&](const Candidate& c, bool own) {
      if (own) own_[ci] = k;
      pair_j_[k] = c.j;
      off_x_[k] = c.ox;
      off_y_[k] = c.oy;
      ++k;
    });
  }

  // Chunks of kChunk i-clusters, each with the window of clusters its pairs reach (at most all).
  const std::size_t nchunks = (nc + kChunk - 1) / kChunk;
  chunk_begin_.assign(nchunks + 1, nc);
  win_len_.assign(nchunks, 0);
  buf_off_.assign(nchunks + 1, 0);
  for (std::size_t c = 0; c < nchunks; ++c) {
    chunk_begin_[c] = c * kChunk;
    const std::size_t end = std::min(nc, (c + 1) * kChunk);
    std::size_t len = end - c * kChunk;
    for (std::size_t ci = c * kChunk; ci < end; ++ci)
      for (std::size_t k = pair_begin_[ci]; k < pair_begin_[ci + 1]; ++k)
        len = std::max(len, (pair_j_[k] + nc - c * kChunk) % nc + 1);
    win_len_[c] = std::min(len, nc);
    buf_off_[c + 1] = buf_off_[c] + kM * win_len_[c];
  }

  // Each slot's buffer entries, in chunk order.
  cover_begin_.assign(nc * kM + 1, 0);
  for (std::size_t c = 0; c < nchunks; ++c)
    for (std::size_t d = 0; d < win_len_[c]; ++d)
      for (std::size_t k = 0; k < kM; ++k) ++cover_begin_[((chunk_begin_[c] + d) % nc) * kM + k + 1];
  for (std::size_t s = 0; s < nc * kM; ++s) cover_begin_[s + 1] += cover_begin_[s];
  resizeKeep(cover_, cover_begin_.back());
  {
    std::vector<std::uint32_t> fill(cover_begin_.begin(), cover_begin_.end() - 1);
    for (std::size_t c = 0; c < nchunks; ++c)
      for (std::size_t d = 0; d < win_len_[c]; ++d)
        for (std::size_t k = 0; k < kM; ++k) {
          const std::size_t s = ((chunk_begin_[c] + d) % nc) * kM + k;
          cover_[fill[s]++] = static_cast<std::uint32_t>(buf_off_[c] + kM * d + k);
        }
  }
}

std::size_t ClusterPairs::memoryBytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(particle_) + bytes(slot_) + bytes(ref_) + bytes(pair_begin_) + bytes(pair_j_) +
         bytes(off_x_) + bytes(off_y_) + bytes(own_) + bytes(chunk_begin_) + bytes(win_len_) +
         bytes(buf_off_) + bytes(cover_begin_) + bytes(cover_);
}

}  // namespace rbcflow
