// Semantic checks of a scene: what the parameter table's per-key ranges cannot see, such as
// boundary pairs, the lattice fitting the domain, resolution and the time-step limits. They run
// after parsing and before anything is built; each error points at the offending key through
// SceneSpec::positions and SceneSpec::source_file.
#pragma once

#include <vector>

#include "solver/scene/scene_error.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow {

// Every problem found; empty when the scene can be built. The per-key ranges of the table are
// checked first (a spec edited in code or by the GUI skipped the parser), and the semantic checks
// run only when those pass.
std::vector<SceneError> checkScene(const SceneSpec& s);

// The bounds checkScene enforces (docs/cli.md, "Errors and bounds").
constexpr double kMaxParticles = 1e9;        // particle indices and counts stay far from 2^31
constexpr double kBytesPerParticle = 600;    // measured 564 B per particle at rest (docs/results/speed.md)
constexpr double kMaxSteps = 1e10;           // years of stepping at today's speed
constexpr double kMinStepPerEndTime = 1e-12; // 4500 times the rounding of t near the end time
constexpr double kMaxRows = 1e7;             // diagnostics rows (about 1 GB of diagnostics.h5)
constexpr double kMaxFrames = 1e5;           // frames (.vtp, fields.h5, PNG)
constexpr std::size_t kMaxCells = 100;       // cells in a scene (the paper: up to 3)
// Nodes of the distinct rest shapes of a scene, together (one Newton minimisation each, at most
// about 1 s for 1000 nodes of the softest cells; cells differing only in size share a shape).
constexpr std::size_t kMaxRestShapeNodes = 1000;

// This machine's physical memory [bytes]; 0 if unknown.
double physicalMemoryBytes();

}  // namespace rbcflow
