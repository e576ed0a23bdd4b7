// Replicas: K runs of one scene that differ only by domain.lattice_seed (the fluid lattice
// jittered by up to 1e-6 dx), and their ensemble summary: mean, min, max and standard deviation
// of each cell's DI, velocity, centre distance and pressure difference at every output time,
// written to ensemble.h5 beside the replicas' folders. The spread is the model's own run-to-run
// noise: a difference smaller than it is not a finding.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "render/plots.hpp"
#include "solver/scene/scene_spec.hpp"

namespace rbcflow::app {

// The value of series `v` (rows at times `t`) at `time`, linear between rows; NaN outside the
// rows' span (1e-9 of slack for rounding).
double seriesAt(const std::vector<double>& t, const std::vector<double>& v, double time);

// The folder of replica r of a run into `out`: OUT/replica_<r>.
std::filesystem::path replicaDir(const std::filesystem::path& out, int r);

// The --set override that makes replica r of a scene whose own seed is `base`: seed base + r
// (replica 0 of a scene with seed 0 is the scene itself, on its exact lattice).
std::string replicaOverride(int base_seed, int r);

struct Ensemble {
  std::vector<std::string> members;  // the replicas' folder names
  std::vector<double> t;             // output times [ms], the rows every replica has
  struct Stat {
    std::vector<double> mean, min, max, std;  // per row; std with the 1/(K-1) of a sample
  };
  struct Cell {
    std::string role;
    Stat di, velocity_x, next_distance, dp, centroid_x, inclination;  // RunDiagnostics' units
  };
  std::vector<Cell> cells;
  std::size_t replicas() const { return members.size(); }
};

// The summary of `runs` (at least one; all with the same cells and output times). `period` is
// the length of a periodic domain in x [um] (0: none): each replica's cell centres are first
// taken to the image nearest replica 0's. Throws std::runtime_error naming the replica that does
// not fit.
Ensemble summariseReplicas(std::vector<render::RunDiagnostics> runs, double period = 0);

// The x period of a scene [um, the unit of centroid_x], 0 when x is not periodic; and that of the
// scene in a run folder's scene.resolved.toml (throws when it does not read).
double periodOf(const SceneSpec& s);
double replicaPeriod(const std::filesystem::path& run_dir);

// The ensemble mean as one run's diagnostics (name "<name> (mean of K)"), and its spread
// (max - min per row) in the same shape: what the report draws and what decides a finding.
render::RunDiagnostics ensembleMean(const Ensemble& e, const std::string& name);
render::RunDiagnostics ensembleSpread(const Ensemble& e, const std::string& name);

// Write the summary to FILE (via a temporary name and a rename): /t [s] and, per cell,
// /cells/cell_<k>/<quantity>/{mean,min,max,std} in SI units with unit attributes, the cell's role,
// and the members at the root. Throws std::runtime_error naming the file.
void writeEnsembleH5(const std::filesystem::path& file, const Ensemble& e);

// Read the replicas' diagnostics in `dirs`, summarise them and write DIR/ensemble.h5; returns
// the summary. Throws std::runtime_error naming the folder that cannot be read.
Ensemble writeEnsembleOf(const std::filesystem::path& dir,
                         const std::vector<std::filesystem::path>& replica_dirs);

}  // namespace rbcflow::app
