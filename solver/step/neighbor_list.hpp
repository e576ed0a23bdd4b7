// Verlet neighbour lists built from a cell-linked list with cells of size r_list = 2h + skin.
// Lists are rebuilt only when some particle has moved more than skin/2 since the last build, so
// between builds every pair within 2h is guaranteed to be in the list.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/base/types.hpp"
#include "solver/model/box.hpp"

namespace rbcflow {

class NeighborList {
 public:
  // Particles [0, n_full) (membrane nodes) list every particle within r_list; the other fluid
  // particles [n_full, n_fluid) list only the particles [0, n_full) and the walls (their
  // fluid-fluid pairs are the cluster pairs' of ClusterPairs); a wall particle lists fluid only.
  void build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box, double r_list,
             std::size_t n_full);
  void build(const std::vector<Vec2>& x, std::size_t n_fluid, const Box& box, double r_list) {
    build(x, n_fluid, box, r_list, n_fluid);
  }

  // True when the largest displacement since the last build exceeds half the skin.
  bool needsRebuild(const std::vector<Vec2>& x, const Box& box, double skin) const;

  // Neighbours of particle i: nbr()[begin(i) .. end(i)), in a fixed, thread-independent order.
  std::uint32_t begin(std::size_t i) const { return offsets_[i]; }
  std::uint32_t end(std::size_t i) const { return offsets_[i + 1]; }
  // First wall neighbour of i: lists are sorted, and walls come after every fluid particle.
  std::uint32_t wallBegin(std::size_t i) const { return wall_begin_[i]; }
  const std::vector<std::uint32_t>& nbr() const { return nbr_; }

  // Positions at the last build: building again from them gives the same lists (a restart).
  const std::vector<Vec2>& builtAt() const { return x_at_build_; }
  std::size_t builds() const { return builds_; }
  std::size_t memoryBytes() const;
  std::size_t pairs() const { return nbr_.size(); }

 private:
  std::vector<std::uint32_t> offsets_;  // (n + 1)
  std::vector<std::uint32_t> nbr_;      // concatenated lists
  std::vector<std::uint32_t> wall_begin_;  // (n) start of the wall part of each list
  std::vector<Vec2> x_at_build_;        // positions at the last build [m]
  std::size_t builds_ = 0;
};

}  // namespace rbcflow
