"""Optuna over a tapping scenario's selection weights, for the best worst-seed success count:
the adaptive counterpart of `hsome tune`'s grid, for researchers who already run Optuna.

    python crates/hsome-py/examples/optuna_tune.py --storage runs/optuna/single-tap.journal \\
        --trials 30 [--scenario single-tap] [--seeds 7,11,99] [--study single-tap]

Every process started with the same --storage and --study is one more worker of the same
study (a Slurm array: docs/cluster/optuna.sbatch): the storage is Optuna's JournalFileBackend,
one file on shared disk, no database server (Optuna advises against SQLite for parallel
workers). Each trial runs the scenario once per seed through `hsome.run_experiment` and
scores the weights by the seeds' worst success count, ties broken by their total, as
`hsome tune` ranks its points. The seeds that choose must not be the seeds that judge:
judge the best weights afterwards on others (`cargo xtask experiment single-tap --seed 2026
--set 'reproduction.weights={lambda=..,psi=..,phi=..}'`).
"""

import argparse
import tempfile
from pathlib import Path

import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

import hsome


def weights(trial):
    """A point of the simplex from two numbers in [0, 1]: λ, then ψ's share of the rest."""
    lam = trial.suggest_float("lambda", 0.0, 1.0)
    share = trial.suggest_float("psi_share", 0.0, 1.0)
    psi = (1.0 - lam) * share
    return {"lambda": lam, "psi": psi, "phi": max(0.0, 1.0 - lam - psi)}


def objective(scenario, seeds, threads):
    def score(trial):
        w = weights(trial)
        successes = []
        with tempfile.TemporaryDirectory() as tmp:
            for seed in seeds:
                summary = hsome.run_experiment(
                    scenario,
                    {"reproduction.weights": w, "report.videos": "none"},
                    seed=seed,
                    out=Path(tmp) / f"seed-{seed}",
                    threads=threads,
                )
                successes.append(summary["success"])
        trial.set_user_attr("weights", w)
        trial.set_user_attr("successes", successes)
        # The worst seed first; the total breaks ties (it is below 1 per success).
        return min(successes) + sum(successes) / (1 + 100 * len(seeds) * max(1, max(successes)))

    return score


SAMPLERS = {
    "tpe": lambda seed: optuna.samplers.TPESampler(seed=seed),
    "cmaes": lambda seed: optuna.samplers.CmaEsSampler(seed=seed),
    "qmc": lambda seed: optuna.samplers.QMCSampler(qmc_type="sobol", scramble=True, seed=seed),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--storage", type=Path, required=True, help="the journal file")
    parser.add_argument("--study", default="single-tap")
    parser.add_argument("--scenario", default="single-tap")
    parser.add_argument("--seeds", default="7,11,99")
    parser.add_argument("--trials", type=int, default=30, help="trials this worker runs")
    parser.add_argument("--sampler-seed", type=int, default=None)
    parser.add_argument(
        "--sampler",
        choices=list(SAMPLERS),
        default="tpe",
        help="cmaes needs the cmaes package; qmc (scrambled Sobol) needs every worker to get "
        "the same --sampler-seed",
    )
    parser.add_argument("--threads", type=int, default=1, help="threads of each run")
    parser.add_argument(
        "--target", type=int, default=None, help="stop once a trial's worst seed reaches this"
    )
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    args.storage.parent.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(args.storage)))
    study = optuna.create_study(
        study_name=args.study,
        storage=storage,
        direction="maximize",
        load_if_exists=True,
        sampler=SAMPLERS[args.sampler](args.sampler_seed),
    )
    def reached(study, trial):
        if args.target is not None and min(trial.user_attrs.get("successes", [-1])) >= args.target:
            study.stop()

    study.optimize(objective(args.scenario, seeds, args.threads), n_trials=args.trials, callbacks=[reached])
    best = study.best_trial
    worst = min(best.user_attrs["successes"])
    first = min(
        t.number
        for t in study.trials
        if t.value is not None and min(t.user_attrs["successes"]) == worst
    )
    print(
        f"best of {len(study.trials)} trials: weights {best.user_attrs['weights']}, "
        f"successes per seed {best.user_attrs['successes']}; its worst seed's {worst} first "
        f"reached by trial {first} ({first + 1} begun by then)"
    )


if __name__ == "__main__":
    main()
