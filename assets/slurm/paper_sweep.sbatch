#!/bin/bash
# rbcflow: every study of the paper as one sweep on a Slurm cluster, then its report.
# Copy this file, set the partition/account lines your site needs, build rbcflow on the cluster
# (with libopenmpi-dev, so that `rbcflow sweep` can spread runs over ranks), and submit from the
# repository's folder:
#   sbatch assets/slurm/paper_sweep.sbatch
# One rank per node, each run on every core of its node. OUT must be on a file system all nodes
# see. A job stopped by its time limit or scancel (SIGTERM) checkpoints every running variation;
# submitting the same script again skips what is complete and continues the rest.
#SBATCH --job-name=rbcflow-paper
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=rbcflow-paper-%j.log
set -euo pipefail

RBCFLOW=${RBCFLOW:-$PWD/build/app/rbcflow}
OUT=${OUT:-$PWD/out/paper}
THREADS=${SLURM_CPUS_PER_TASK:-1}
export OMP_NUM_THREADS=$THREADS

# --enable-recovery: a node that dies loses only its current run back to that run's last
# checkpoint (written every minute); rank 0 hands the run to another rank after --rank-timeout.
mpirun --enable-recovery -np "$SLURM_NTASKS" --map-by node --bind-to none \
  "$RBCFLOW" sweep assets/studies/*.toml --threads "$THREADS" --out "$OUT"

"$RBCFLOW" report "$OUT" --out "$OUT/report.html"
