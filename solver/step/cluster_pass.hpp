// The loop every pair pass over cluster pairs shares (density and forces): chunks in parallel,
// each in list order; Q sums per particle, both sides of each pair accumulated into the
// chunk's buffers (ClusterPairs, "Deterministic accumulation"), then each slot's total.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "solver/base/buffer.hpp"
#include "solver/step/cluster_pairs.hpp"

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace rbcflow {

// The i side's lanes of a cluster pair, lane kM b + a = slot b: each of the cluster's kM
// values v kM times (one permute).
inline void rowLanes(const float* __restrict v, float* __restrict out) {
  static_assert(ClusterPairs::kM == 4 && ClusterPairs::kLanes == 16, "a permute of four to sixteen");
#if defined(__AVX512F__)
  const __m512i idx = _mm512_set_epi32(3, 3, 3, 3, 2, 2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0);
  // Masked, like tileLanes' broadcast (see there).
  const __m512 t = _mm512_zextps128_ps512(_mm_loadu_ps(v));
  _mm512_store_ps(out, _mm512_maskz_permutexvar_ps(0xffff, idx, t));
#elif defined(__AVX2__)
  const __m256 t = _mm256_zextps128_ps256(_mm_loadu_ps(v));
  _mm256_store_ps(out, _mm256_permutevar8x32_ps(t, _mm256_set_epi32(1, 1, 1, 1, 0, 0, 0, 0)));
  _mm256_store_ps(out + 8, _mm256_permutevar8x32_ps(t, _mm256_set_epi32(3, 3, 3, 3, 2, 2, 2, 2)));
#else
  for (int l = 0; l < 16; ++l) out[l] = v[l / 4];
#endif
}

// The j side's lanes of a cluster pair, lane kM b + a = slot a: the cluster's kM values kM
// times over, one 128-bit broadcast. GCC turns the same plain loop (out[l] = v[l % kM]) into a
// gather, and a vector-extension shuffle into a 16-byte store read back as 64 (a failed store
// forward), hence the intrinsics.
inline void tileLanes(const float* __restrict v, float* __restrict out) {
  static_assert(ClusterPairs::kM == 4 && ClusterPairs::kLanes == 16, "a broadcast of four to sixteen");
#if defined(__AVX512F__)
  // The masked form: GCC 12's unmasked one reads an "undefined" vector that
  // -Wmaybe-uninitialized reports at every use.
  _mm512_store_ps(out, _mm512_maskz_broadcast_f32x4(0xffff, _mm_loadu_ps(v)));
#elif defined(__AVX2__)
  const __m256 t = _mm256_broadcast_ps(reinterpret_cast<const __m128*>(v));
  _mm256_store_ps(out, t);
  _mm256_store_ps(out + 8, t);
#else
  for (int l = 0; l < 16; ++l) out[l] = v[l % 4];
#endif
}

// j's shares of one cluster pair: for each j slot a, out[a] += the sum over the i-cluster's
// slots b of lanes[4 b + a], as (b0 + b2) + (b1 + b3) in double, so that a share and its
// opposite on i cancel to double round-off.
inline void addJShares(const float* lanes, double* out) {
  alignas(64) double d[16];
#pragma omp simd
  for (int l = 0; l < 16; ++l) d[l] = lanes[l];
#pragma omp simd
  for (int a = 0; a < 4; ++a) out[a] += (d[a] + d[8 + a]) + (d[4 + a] + d[12 + a]);
}

// Lanes of a cluster pair: lane l = kM b + a pairs slot b of the i-cluster with slot a of the
// j-cluster (i-major), so that a j-side sum over b adds kM runs of kM lanes.
//
// prepare(ci) returns the i-cluster's fields, laid out per lane; pair(I, k, cj, ai, aj) evaluates
// cluster pair k (ci with cj): it adds i's shares to the lane sums ai[q][l] (double, summed over
// all of ci's pairs) and writes j's shares to aj[q][l] (this pair only). Sums go into buffers
// acc[0..Q) of ClusterPairs::bufferSlots() each.
template <std::size_t Q, class Prepare, class Pair>
void clusterPass(const ClusterPairs& cl, std::vector<double>* acc, Prepare&& prepare, Pair&& pair) {
  constexpr std::size_t M = ClusterPairs::kM, L = ClusterPairs::kLanes;
  static_assert(M == 4, "the j-side sums add four runs of four lanes");
  // Each chunk zeroes its part before it adds.
  for (std::size_t q = 0; q < Q; ++q) resizeKeep(acc[q], cl.bufferSlots());
  const std::uint32_t* PJ = cl.pairJ().data();
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < cl.chunks(); ++c) {
    const std::size_t b0 = cl.bufferOffset(c), b1 = cl.bufferOffset(c + 1);
    for (std::size_t q = 0; q < Q; ++q) std::fill(acc[q].data() + b0, acc[q].data() + b1, 0.0);
    for (std::size_t ci = cl.chunkBegin(c); ci < cl.chunkBegin(c + 1); ++ci) {
      const auto I = prepare(ci);
      alignas(64) double ai[Q][L] = {};
      for (std::size_t k = cl.pairBegin(ci); k < cl.pairBegin(ci + 1); ++k) {
        const std::uint32_t cj = PJ[k];
        alignas(64) float aj[Q][L];
        pair(I, k, cj, ai, aj);
        const std::size_t js = cl.windowSlot(c, cj);
        for (std::size_t q = 0; q < Q; ++q) addJShares(aj[q], acc[q].data() + js);
      }
      // i's shares: the sum over the j slots a, for each i slot b.
      const std::size_t is = cl.windowSlot(c, ci);
      for (std::size_t q = 0; q < Q; ++q)
        for (std::size_t b = 0; b < M; ++b) {
          double s = 0;
          for (std::size_t a = 0; a < M; ++a) s += ai[q][M * b + a];
          acc[q][is + b] += s;
        }
    }
  }
}

// Slot s's total of buffer `acc`: its chunks' entries in chunk order.
inline double slotTotal(const ClusterPairs& cl, const std::vector<double>& acc, std::size_t s) {
  const std::uint32_t* cover = cl.cover().data();
  double t = 0;
  for (std::uint32_t k = cl.coverBegin(s); k < cl.coverBegin(s + 1); ++k) t += acc[cover[k]];
  return t;
}

}  // namespace rbcflow
