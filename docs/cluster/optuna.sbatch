#!/bin/bash
# An Optuna study of a tapping scenario's selection weights, each Slurm array task one
# worker of the same study; the study lives in one journal file on shared disk (Optuna's
# JournalFileBackend: no database server). First, once, on a login node:
#
#   python3 -m venv .venv && .venv/bin/pip install optuna==5.1.0
#   cargo xtask python .venv/bin/python
#   sbatch docs/cluster/optuna.sbatch
#
# Each worker runs 8 trials; the study's best is printed by each worker at its end and can
# be read at any time with optuna.load_study(...) on the same journal (docs/python.md).
#SBATCH --job-name=hsome-optuna
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00

set -euo pipefail
cd "${SLURM_SUBMIT_DIR}"
.venv/bin/python crates/hsome-py/examples/optuna_tune.py \
  --storage runs/optuna/single-tap.journal --study single-tap \
  --scenario single-tap --seeds 7,11,99 --trials 8
