#!/bin/bash
# An Optuna study of a tapping scenario's selection weights, each Slurm array task one
# worker of the same study; the study lives in one journal file on shared disk (Optuna's
# JournalFileBackend: no database server). First, once, on a login node:
#
#   python3 -m venv .venv && .venv/bin/pip install optuna==5.1.0
#   cargo xtask python .venv/bin/python
#   job=$(sbatch --parsable docs/cluster/optuna.sbatch)
#
# Each worker runs 8 trials; the study's best is printed by each worker at its end and can
# be read at any time with optuna.load_study(...) on the same journal (docs/python.md).
# When the whole array is done, judge the study's best on seeds that did not choose it:
#
#   sbatch --dependency=afterok:${job} --cpus-per-task=2 --time=00:15:00 --wrap \
#     '.venv/bin/python crates/hsome-py/examples/optuna_tune.py --storage runs/optuna/single-tap.journal --study single-tap --scenario single-tap --trials 0 --judge-seeds 2026,5'

#SBATCH --job-name=hsome-optuna
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00

set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
.venv/bin/python crates/hsome-py/examples/optuna_tune.py \
  --storage runs/optuna/single-tap.journal --study single-tap \
  --scenario single-tap --seeds 7,11,99 --trials 8
