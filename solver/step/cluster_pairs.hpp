// Cluster-pair lists of the fluid-fluid pairs (GROMACS-style, in 2D): the fluid particles are
// sorted into spatial clusters of kM, each cluster pair is listed once (Newton's third law), and
// the pair loops evaluate its kM x kM particle pairs as one vector of kLanes lanes with no
// gathers. Built at every neighbour-list build, from the same positions.
//
// Layout. Fluid particles are binned into columns along x about 2 dx wide, sorted by y within
// a column, and cut into clusters of kM along that order (the last cluster of a column padded
// with empty slots), so that a cluster covers about 2 dx x 2 dx and clusters near in space are
// near in index. Slot s = kM c + k is the k-th particle of cluster c.
//
// Pairs. Cluster cj is listed with ci when their bounding boxes at the build come within r_list
// (for each periodic image that does), on one side only: the side from which cj lies less than
// half the cluster count ahead, cyclically, so that pairs across a periodic seam stay near in
// index too. The pair ci = cj (no shift) is the cluster's own pairs k < l.
//
// Deterministic accumulation. The i-clusters are cut into chunks of kChunk, a count that does not
// depend on the thread count. A chunk accumulates both sides of its pairs, in list order, into a
// buffer of its own over the window of clusters its pairs reach; each slot's total is then the sum
// of the buffers that cover it, in chunk order (cover()). The result depends on the chunks, never
// on the threads.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cstdint>
#include <vector>

#include "solver/base/types.hpp"
#include "solver/model/box.hpp"

namespace rbcflow {

// A double in single precision, clamped to float's range: a state running away (which the health
// check reports after the step) must not overflow the conversion, which is undefined behaviour.
// NaN stays NaN.
inline float narrow(double v) { return static_cast<float>(std::clamp(v, -double(FLT_MAX), double(FLT_MAX))); }

class ClusterPairs {
 public:
  static constexpr std::size_t kM = 4;            // particles per cluster
  static constexpr std::size_t kLanes = kM * kM;  // particle pairs per cluster pair
  static constexpr std::size_t kChunk = 64;       // i-clusters per accumulation chunk
  static constexpr std::uint32_t kEmpty = 0xffffffffu;  // particle of a padding slot

  // Lists the cluster pairs of fluid particles [0, n_fluid) of x within r_list. `spacing` sets
  // the cluster size; offsets are stored in units of `unit` (the kernel's h).
  void build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box, double r_list,
             double spacing, double unit);

  std::size_t clusters() const { return ref_.size(); }
  std::size_t slots() const { return particle_.size(); }
  // Particle of slot s, or kEmpty; and the slot of fluid particle i.
  const std::vector<std::uint32_t>& particle() const { return particle_; }
  const std::vector<std::uint32_t>& slotOf() const { return slot_; }
  // Reference point of each cluster (its bounding box's centre at the build) [m].
  const std::vector<Vec2>& ref() const { return ref_; }

  // Pairs of i-cluster ci: [pairBegin(ci), pairBegin(ci + 1)), each with its j-cluster, the
  // offset ref_j + shift - ref_i in units of `unit` (shift: the periodic image), and whether it
  // is the cluster's own pairs.
  std::uint32_t pairBegin(std::size_t ci) const { return pair_begin_[ci]; }
  const std::vector<std::uint32_t>& pairJ() const { return pair_j_; }
  const std::vector<float>& pairOffsetX() const { return off_x_; }
  const std::vector<float>& pairOffsetY() const { return off_y_; }
  std::size_t pairs() const { return pair_j_.size(); }
  std::size_t ownPair(std::size_t ci) const { return own_[ci]; }  // index of (ci, ci), or pairs()

  // Chunk c: i-clusters [chunkBegin(c), chunkBegin(c + 1)); its buffer holds the slots of the
  // windowLength(c) clusters from windowStart(c) on (cyclically), at bufferOffset(c).
  std::size_t chunks() const { return chunk_begin_.size() - 1; }
  std::size_t chunkBegin(std::size_t c) const { return chunk_begin_[c]; }
  std::size_t windowStart(std::size_t c) const { return chunk_begin_[c]; }
  std::size_t windowLength(std::size_t c) const { return win_len_[c]; }
  std::size_t bufferOffset(std::size_t c) const { return buf_off_[c]; }
  std::size_t bufferSlots() const { return buf_off_.back(); }
  // Buffer position of cluster cj's first slot in chunk c's buffer.
  std::size_t windowSlot(std::size_t c, std::size_t cj) const {
    const std::size_t nc = clusters();
    std::size_t d = cj + nc - windowStart(c);  // < 2 nc
    if (d >= nc) d -= nc;
    return buf_off_[c] + kM * d;
  }
  // Slot s's total is the sum of buffer entries cover()[coverBegin(s) .. coverBegin(s + 1)).
  std::uint32_t coverBegin(std::size_t s) const { return cover_begin_[s]; }
  const std::vector<std::uint32_t>& cover() const { return cover_; }

  std::size_t memoryBytes() const;

 private:
  std::vector<std::uint32_t> particle_, slot_;
  std::vector<Vec2> ref_;
  std::vector<std::uint32_t> pair_begin_, pair_j_;
  std::vector<float> off_x_, off_y_;
  std::vector<std::size_t> own_;
  std::vector<std::size_t> chunk_begin_, win_len_, buf_off_;
  std::vector<std::uint32_t> cover_begin_, cover_;
};

}  // namespace rbcflow
