// Verlet neighbour lists built from a cell-linked list with cells of size r_list = 2h + skin.
// Lists are rebuilt only when some particle has moved more than skin/2 since the last build, so
// between builds every pair within 2h is guaranteed to be in the list.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/box.hpp"
#include "solver/types.hpp"

namespace rbcflow {

class NeighborList {
 public:
  // Every fluid particle lists all particles within r_list; a wall particle lists fluid only.
  void build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box, double r_list);

  // True when the largest displacement since the last build exceeds half the skin.
  bool needsRebuild(const std::vector<Vec2>& x, const Box& box, double skin) const;

  // Neighbours of particle i: nbr()[begin(i) .. end(i)), in a fixed, thread-independent order.
  std::uint32_t begin(std::size_t i) const { return offsets_[i]; }
  std::uint32_t end(std::size_t i) const { return offsets_[i + 1]; }
  // First wall neighbour of i: lists are sorted, and walls come after every fluid particle.
  std::uint32_t wallBegin(std::size_t i) const { return wall_begin_[i]; }
  const std::vector<std::uint32_t>& nbr() const { return nbr_; }

  // Fluid-fluid pairs in a blocked layout for loops vectorised across particles: fluid particles
  // are taken kBlock at a time; block b has blockLength(b) rows, and row r holds the r-th fluid
  // neighbour of each particle of the block at blockPairs()[blockBegin(b) + r * kBlock + lane].
  // A particle with fewer neighbours lists itself in the remaining rows (zero distance, which the
  // pair loops treat as no pair); lanes past the last fluid particle list that particle.
  static constexpr std::size_t kBlock = 8;
  std::size_t blocks() const { return block_begin_.size() - 1; }
  std::size_t blockBegin(std::size_t b) const { return block_begin_[b]; }
  std::size_t blockLength(std::size_t b) const {
    return (block_begin_[b + 1] - block_begin_[b]) / kBlock;
  }
  const std::vector<std::uint32_t>& blockPairs() const { return block_pairs_; }

  // Positions at the last build: building again from them gives the same lists (a restart).
  const std::vector<Vec2>& builtAt() const { return x_at_build_; }
  std::size_t builds() const { return builds_; }
  std::size_t memoryBytes() const;
  std::size_t pairs() const { return nbr_.size(); }

 private:
  std::vector<std::uint32_t> offsets_;  // (n + 1)
  std::vector<std::uint32_t> nbr_;      // concatenated lists
  std::vector<std::uint32_t> wall_begin_;  // (n) start of the wall part of each list
  std::vector<std::size_t> block_begin_;   // (blocks + 1)
  std::vector<std::uint32_t> block_pairs_;  // blocked fluid-fluid lists
  std::vector<Vec2> x_at_build_;        // positions at the last build [m]
  std::size_t builds_ = 0;
};

}  // namespace rbcflow
