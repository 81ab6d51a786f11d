"""Optuna studies against `hsome tune`'s grid, judged on seeds that did not choose
(docs/notebook/2026-12-25-python-package-measured.md, where the rule was written first):

    python optuna_judge.py JOURNAL_DIR STUDY [STUDY ...]

Each STUDY is `JOURNAL_DIR/<STUDY>.journal`, written by examples/optuna_tune.py with
`--study <STUDY>`. A study's choice at the budget is its best trial (the worst seed's count,
then the total, the lower trial number on a tie) among trials 0-28; at the end, over all.
Each choice, and the grid's weights, runs the single tap on seeds 2026 and 5 (the grid's on
its choosing seeds 7, 11 and 99 too); one Markdown row per choice.
"""

import sys
import tempfile
from pathlib import Path

import optuna
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

import hsome

CHOOSE = [7, 11, 99]
JUDGE = [2026, 5]
BUDGET = 29
GRID = {"lambda": 0.275, "psi": 0.5, "phi": 0.225}


def rank(trial):
    successes = trial.user_attrs["successes"]
    return (min(successes), sum(successes), -trial.number)


def choice(trials):
    return max((t for t in trials if t.value is not None), key=rank)


def successes(weights, seeds):
    with tempfile.TemporaryDirectory() as tmp:
        return [
            hsome.run_experiment(
                "single-tap",
                {"reproduction.weights": weights, "report.videos": "none"},
                seed=seed,
                out=Path(tmp) / f"seed-{seed}",
                threads=2,
            )["success"]
            for seed in seeds
        ]


def main():
    folder, studies = Path(sys.argv[1]), sys.argv[2:]
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    grid = ", ".join(map(str, successes(GRID, CHOOSE)))
    rows = [("grid (hsome tune, 118)", None, GRID, grid)]
    for name in studies:
        storage = JournalStorage(JournalFileBackend(str(folder / f"{name}.journal")))
        trials = optuna.load_study(study_name=name, storage=storage).trials
        for label, pool in [("budget", [t for t in trials if t.number < BUDGET]), ("end", trials)]:
            best = choice(pool)
            chose = ", ".join(map(str, best.user_attrs["successes"]))
            rows.append((f"{name} at the {label}", best.number, best.user_attrs["weights"], chose))
    judged = {}
    for label, number, w, chose in rows:
        key = tuple(w.values())
        if key not in judged:
            judged[key] = successes(w, JUDGE)
        j = judged[key]
        print(
            f"| {label} | {'' if number is None else number} | λ {w['lambda']:.3f} "
            f"ψ {w['psi']:.3f} φ {w['phi']:.3f} | {chose} | {j[0]}, {j[1]} | {min(j)} |",
            flush=True,
        )


if __name__ == "__main__":
    main()
