// Checkpoints: the resolved scene and the complete dynamic state of a run in one HDF5 file.
// Restoring one into a Simulation built from its scene continues the run bitwise as if it had
// never stopped. Written under a temporary name and renamed when complete. The file is a 512-byte
// header (magic line, FNV-1a checksum and length of the rest) followed by the HDF5 image, which
// HDF5 finds there as it finds a user block; readCheckpoint checks the header before HDF5 opens it.
#pragma once

#include <string>
#include <vector>

#include "solver/step/simulation.hpp"

namespace rbcflow {

struct Checkpoint {
  std::string scene;   // resolved scene TOML the run was built from
  std::string status;  // why it was written: "periodic", "interrupted", "diverged", "final"
  DynamicState state;
  std::vector<Kind> kind;  // per particle, to check that the state fits the scene
  std::string run_id;      // the run it belongs to ("" in checkpoints written before run ids)
};

// The checkpoint of `sim` now (a copy: it can be written on another thread).
Checkpoint makeCheckpoint(const Simulation& sim, const std::string& scene, const std::string& status);

// Write a checkpoint. Throws std::runtime_error naming the file when it cannot be written.
void writeCheckpoint(const std::string& path, const Checkpoint& c);

// Read a checkpoint. Throws std::runtime_error with a message naming the file and what is wrong
// (not HDF5, not an rbcflow checkpoint, another format version, a missing or damaged dataset,
// a scene text that does not match its fingerprint).
Checkpoint readCheckpoint(const std::string& path);

// Build the Simulation of a checkpoint's scene (`spec` parsed from checkpoint.scene, possibly
// with overrides) and restore the state into it. Throws std::runtime_error naming `path` when the
// state does not fit the scene (other particle count or kinds).
void restoreCheckpoint(Simulation& sim, const Checkpoint& c, const std::string& path);

}  // namespace rbcflow
