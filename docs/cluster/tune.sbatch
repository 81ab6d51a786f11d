#!/bin/bash
# The first grid of a weight tune cut into 6 shards, one Slurm array task each; then one
# machine finishes the refinements and the judgement:
#
#   sbatch docs/cluster/tune.sbatch
#   cargo xtask hsome tune merge runs/tune-shards/* --out runs/single-tap-tune
#
# The merge names the scenario as the shards did, so run it from the same folder.
#SBATCH --job-name=hsome-tune
#SBATCH --array=0-5
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00

set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
cargo xtask hsome tune single-tap --seeds 7,11,99 --judge-seeds 2026,5 \
  --threads "${SLURM_CPUS_PER_TASK}" --quiet \
  --out "runs/tune-shards/shard-${SLURM_ARRAY_TASK_ID}"
