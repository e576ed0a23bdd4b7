// What the files of the Simulation share and nothing else sees: the wall sides, the block of
// wall neighbours the pair stages vectorise, the timed stages in the order step() runs them,
// and the timer of one stage.
#pragma once

#include <chrono>
#include <cstddef>

#include "solver/simulation.hpp"

namespace rbcflow {

enum Side : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };

// Wall neighbours of a particle whose kernel terms the pair stages evaluate as one vector loop.
constexpr std::size_t kWallBlock = 16;

enum StageId : int {
  kKickDrift, kNeighbors, kDensity, kWallPressure, kForces, kMembrane, kRepulsion, kKick, kHealth
};

// Times one stage into its StageTime slot.
class StageTimer {
 public:
  explicit StageTimer(StageTime& s) : s_(s), t0_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    s_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    ++s_.calls;
  }

 private:
  StageTime& s_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace rbcflow
