// rbcflow run --replicas K: K runs of one scene that differ only by the fluid lattice's 1e-6 dx
// jitter (domain.lattice_seed), as a sweep plan of its own in OUT (replica r in
// OUT/replica_<r>, the record in OUT/sweep.json), run by executeSweep like any study: run again,
// it continues where it stopped; under mpirun its replicas spread over the ranks. When all are
// complete: OUT/ensemble.h5, plots of their mean with their range, and each cell's spread.
#pragma once

#include <string>
#include <vector>

namespace rbcflow::app {

struct ReplicaOptions {
  std::string scene;
  std::vector<std::string> overrides;  // --set, in every replica (after the scene's own)
  std::string out;                     // empty: out/<scene file stem>
  double dx = 0;                       // > 0: every replica at this spacing [m]
  int threads = 0;                     // OpenMP threads per run; 0: all cores
  int replicas = 2;
  bool overwrite = false;  // replace a replica folder that holds another run (else exit 2)
};
// The sweep's exit code (0 all complete, 2 bad input or a replica folder that holds another
// run, 3 a replica failed, whatever the cause, 130 interrupted; 1 when the ensemble cannot be
// written). As in every sweep, each run writes a checkpoint every 60 s of wall time.
int runReplicas(const ReplicaOptions& o);

}  // namespace rbcflow::app
