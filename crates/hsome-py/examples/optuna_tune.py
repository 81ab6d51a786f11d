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
`--judge-seeds 2026,5` runs the best weights on others at the end, as `hsome tune
--judge-seeds` does.
"""

import argparse
import tempfile
import tomllib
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


def run(scenario, overrides, w, seeds, trials, threads):
    """The scenario once per seed with the weights `w`; each seed's success count."""
    successes = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            summary = hsome.run_experiment(
                scenario,
                {**overrides, "reproduction.weights": w, "report.videos": "none"},
                seed=seed,
                trials=trials,
                out=Path(tmp) / f"seed-{seed}",
                threads=threads,
            )
            successes.append(summary["success"])
    return successes, summary["trials"]


def score(successes, trials):
    """The worst seed's count, ties broken by the total: `hsome tune`'s order as one number
    (the total's part is below 1, as the total is at most seeds x trials)."""
    return min(successes) + sum(successes) / (1 + len(successes) * trials)


def objective(scenario, overrides, seeds, trials, threads):
    def evaluate(trial):
        w = weights(trial)
        successes, n = run(scenario, overrides, w, seeds, trials, threads)
        trial.set_user_attr("weights", w)
        trial.set_user_attr("successes", successes)
        return score(successes, n)

    return evaluate


def parse_seeds(text):
    """`7,11,99`: one or more seeds, comma-separated."""
    try:
        seeds = [int(s) for s in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected seeds as 7,11,99") from None
    if any(s < 0 for s in seeds):
        raise argparse.ArgumentTypeError(f"{text!r}: a seed is at least 0")
    return seeds


def parse_set(text):
    """`key=value`, the value in TOML as `hsome experiment --set` takes it."""
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"--set {text!r}: expected key=value")
    try:
        return key.strip(), tomllib.loads(f"v = {value}")["v"]
    except tomllib.TOMLDecodeError as e:
        raise argparse.ArgumentTypeError(f"--set {text!r}: the value is not TOML ({e})") from e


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
    parser.add_argument("--seeds", type=parse_seeds, default=[7, 11, 99])
    parser.add_argument("--trials", type=int, default=30, help="trials this worker runs")
    parser.add_argument("--sampler-seed", type=int, default=None)
    parser.add_argument(
        "--sampler",
        choices=list(SAMPLERS),
        default="tpe",
        help="cmaes needs the cmaes package; qmc (scrambled Sobol) needs scipy, and every worker "
        "needs the same --sampler-seed",
    )
    parser.add_argument("--threads", type=int, default=1, help="threads of each run")
    parser.add_argument("--trials-per-run", type=int, default=None, help="the scenario's trials")
    parser.add_argument(
        "--set",
        type=parse_set,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="another scenario key, as hsome experiment --set takes it",
    )
    parser.add_argument(
        "--judge-seeds",
        type=parse_seeds,
        default=None,
        help="run the best weights on these seeds too, after the study (seeds that did not "
        "choose them)",
    )
    parser.add_argument(
        "--target", type=int, default=None, help="stop once a trial's worst seed reaches this"
    )
    args = parser.parse_args()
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

    overrides = dict(args.set)
    study.optimize(
        objective(args.scenario, overrides, args.seeds, args.trials_per_run, args.threads),
        n_trials=args.trials,
        callbacks=[reached],
    )
    if not any(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials):
        raise SystemExit(f"study {args.study!r} in {args.storage} has no finished trial yet")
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
    if args.judge_seeds:
        judged, _ = run(
            args.scenario,
            overrides,
            best.user_attrs["weights"],
            args.judge_seeds,
            args.trials_per_run,
            args.threads,
        )
        print(f"judged on seeds {args.judge_seeds}: successes per seed {judged}")


if __name__ == "__main__":
    main()
