// FrameSnapshot: plain values describing one output instant of a run. The solver publishes one
// at each output time; every writer (.vtp series, HDF5 fields, off-screen frames, the GUI view)
// consumes snapshots and never reads live solver state (ARCHITECTURE.md, "Output").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "solver/base/types.hpp"
#include "solver/model/fields.hpp"
#include "solver/step/simulation.hpp"

namespace rbcflow {

struct FrameSnapshot {
  // Which run this frame belongs to: a writer refuses to mix frames of different scenes.
  std::string scene_name;
  std::uint64_t scene_fingerprint = 0;  // sceneFingerprint() of the resolved scene text

  std::uint64_t step = 0;
  double t = 0;              // simulated time [s]
  double length = 0;         // domain [0, length] x [0, height] [m]
  double height = 0;
  double dx = 0;             // initial particle spacing [m]

  // Every particle, fluid and wall, in solver order (membrane nodes, fluid, walls).
  std::vector<Vec2> x;            // position [m]
  std::vector<Vec2> v;            // velocity [m/s]
  std::vector<double> rho;        // density [kg/m^3]
  std::vector<double> rho0;       // rest density [kg/m^3]
  std::vector<double> p;          // pressure [Pa]
  std::vector<Kind> kind;
  std::vector<std::int32_t> cell; // cell of a membrane node or cytoplasm particle, -1 otherwise

  // One closed ring per cell: node positions unwrapped across the periodic seam, so that the
  // polyline is contiguous (it may stick out of [0, length]), and node velocities.
  struct Membrane {
    std::vector<Vec2> x;  // [m]
    std::vector<Vec2> v;  // [m/s]
  };
  std::vector<Membrane> membranes;

  // Wall surfaces as open polylines (the no-slip boundary the fluid sees) [m].
  std::vector<std::vector<Vec2>> walls;

  GlobalDiagnostics global;
  std::vector<CellDiagnostics> cells;

  std::size_t size() const { return x.size(); }
};

// Values of field `name` for every particle of `s`, `components` per particle.
std::vector<double> fieldValues(const FrameSnapshot& s, std::string_view name);

// 64-bit FNV-1a hash of the resolved scene text without its comment lines (which say where it
// was read from): equal for frames of the same scene, also across a restart.
std::uint64_t sceneFingerprint(std::string_view resolved_scene);

// The snapshot of `sim` now. `fingerprint` identifies the scene (sceneFingerprint()).
FrameSnapshot takeSnapshot(const Simulation& sim, std::uint64_t fingerprint);

}  // namespace rbcflow
