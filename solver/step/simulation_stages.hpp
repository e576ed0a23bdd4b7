// What the files of the Simulation share and nothing else sees: the block of wall neighbours
// the pair stages vectorise, the table of timed stages in the order step() runs them, and the
// timer of one stage.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <string_view>

#include "solver/step/simulation.hpp"

namespace rbcflow {

// Wall neighbours of a particle whose kernel terms the pair stages evaluate as one vector loop.
constexpr std::size_t kWallBlock = 16;

// One timed stage of step(): its name (the bench table's), the member computeForces() runs for
// it (none for kick_drift, kick and health, which step() runs itself with the step's dt), and
// when a scene needs it (none: always).
struct Stage {
  const char* name;
  void (Simulation::*run)() = nullptr;
  bool (*needed)(const Simulation&) = nullptr;
};

// The stages in the order step() runs them; a stage's position is its slot in stageTimes().
// Adding a stage is a row here and its member function (ARCHITECTURE.md, "How to add").
struct Stages {
  static constexpr std::array table{
      Stage{"kick_drift"},
      Stage{"neighbors", &Simulation::neighborStage},
      Stage{"density", &Simulation::densityStage},
      Stage{"wall_pressure", &Simulation::wallPressureStage},
      Stage{"forces", &Simulation::forceStage},
      // Ring forces with cells (step() also times the membrane sub-steps here).
      Stage{"membrane", &Simulation::membraneStage,
            [](const Simulation& s) { return !s.cells_.empty(); }},
      // Repulsion with cells or an inlet band.
      Stage{"repulsion", &Simulation::repulsionStage,
            [](const Simulation& s) {
              return !s.cells_.empty() || s.spec_.drive_mode == DriveMode::InletBand;
            }},
      Stage{"kick"},
      Stage{"health"},
  };
};

// The slot of the stage called `name` (at compile time: a name not in the table does not build).
consteval std::size_t stageId(std::string_view name) {
  for (std::size_t k = 0; k < Stages::table.size(); ++k)
    if (Stages::table[k].name == name) return k;
  throw "no such stage";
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
