#!/bin/bash
# A weight sweep cut into 8 shards, one Slurm array task each. Every task runs its share of
# the points (`hsome sweep` reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT); when all
# are done, join them into the folder one process would have written:
#
#   sbatch docs/cluster/sweep.sbatch
#   cargo xtask hsome sweep merge runs/sweep-shards/* --out runs/single-tap-sweep
#
# Each task needs the repository and `cargo xtask setup` done once on the shared file system.
# Instead of `cargo xtask hsome`, a task may run the binary itself (`target/release/hsome`,
# built once with `cargo xtask hsome --version`, or a copy of it): it finds MuJoCo by the
# run path baked in at build time, so no LD_LIBRARY_PATH is needed as long as the
# repository's target/mujoco/ stays where it was built.
#SBATCH --job-name=hsome-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00

set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
cargo xtask hsome sweep single-tap \
  --seeds 2026,7,11,99 \
  --weights 0.45,0.495,0.055 --weights 0.65,0.225,0.125 --weights 0.45,0.25,0.3 \
  --threads "${SLURM_CPUS_PER_TASK}" --quiet \
  --out "runs/sweep-shards/shard-${SLURM_ARRAY_TASK_ID}"
