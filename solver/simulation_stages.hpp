// What the files of the Simulation share and nothing else sees: the wall sides, the timed
// stages in the order step() runs them, and the timer of one stage.
#pragma once

#include <algorithm>
#include <chrono>

#include "solver/simulation.hpp"

namespace rbcflow {

enum Side : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3 };
enum StageId : int {
  kKickDrift, kNeighbors, kDensity, kWallPressure, kForces, kMembrane, kRepulsion, kKick, kHealth
};

// The smooth step 3s^2 - 2s^3 of s clamped to [0, 1]: the weights that switch the particle
// shifting and the transport velocity off near a cell rise with it, so that no particle meets a
// sharp edge of a correction.
inline double smoothRise(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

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
