"""The Optuna example (examples/optuna_tune.py): workers started on one journal file are one
study, each trial scored by its worst seed and then the total, as `hsome tune` ranks, and the
best weights judged on seeds that did not choose them."""

import importlib.util
import re
import subprocess
import sys

import optuna
import pytest
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

import hsome

from conftest import ROOT

EXAMPLE = ROOT / "crates" / "hsome-py" / "examples" / "optuna_tune.py"


def example():
    spec = importlib.util.spec_from_file_location("optuna_tune", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_worst_seed_ranks_first_and_the_total_breaks_ties():
    score = example().score
    # A higher total wins among equal worst seeds, whichever seed holds it.
    assert score([20, 19, 19], 20) > score([19, 19, 19], 20)
    assert score([19, 19, 20], 20) > score([19, 19, 19], 20)
    # The worst seed outranks any total.
    assert score([19, 19, 19], 20) > score([18, 20, 20], 20)
    assert 20 < score([20, 20, 20], 20) < 21


def test_two_workers_on_one_journal_are_one_study_and_the_best_is_judged(tmp_path):
    journal = tmp_path / "study.journal"
    base = [sys.executable, str(EXAMPLE), "--storage", str(journal), "--study", "s"]
    base += ["--seeds", "7", "--trials-per-run", "1"]
    command = base + ["--trials", "1"]
    workers = [
        subprocess.Popen(
            command + ["--sampler-seed", str(k)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for k in (1, 2)
    ]
    for w in workers:
        _, err = w.communicate(timeout=900)
        assert w.returncode == 0, err
    study = optuna.load_study(study_name="s", storage=JournalStorage(JournalFileBackend(str(journal))))
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert sorted(t.number for t in done) == [0, 1]
    score = example().score
    for t in done:
        successes = t.user_attrs["successes"]
        assert len(successes) == 1 and 0 <= successes[0] <= 1
        w = t.user_attrs["weights"]
        assert min(w.values()) >= 0 and sum(w.values()) == pytest.approx(1)
        assert t.value == score(successes, 1)
    # Once the workers are done, a run of no trials judges the study's best on seed 5, as
    # run_experiment does.
    judge = base + ["--trials", "0", "--judge-seeds", "5"]
    out = subprocess.run(judge, capture_output=True, text=True, check=True).stdout
    assert "best of 2 trials" in out, out
    judged = re.search(r"judged on seeds \[5\]: successes per seed \[(\d+)\]", out)
    assert judged, out
    best = study.best_trial.user_attrs["weights"]
    again = hsome.run_experiment(
        "single-tap",
        {"reproduction.weights": best, "report.videos": "none"},
        seed=5,
        trials=1,
        out=tmp_path / "judge",
        threads=1,
    )
    assert int(judged.group(1)) == again["success"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "trials"], "--set 'trials': expected key=value"),
        (["--seeds", "7,,11"], "'7,,11': expected seeds as 7,11,99"),
        (["--judge-seeds", "-1"], "'-1': a seed is at least 0"),
    ],
)
def test_bad_arguments_are_refused_by_name(tmp_path, args, message):
    refused = subprocess.run(
        [sys.executable, str(EXAMPLE), "--storage", str(tmp_path / "j")] + args,
        capture_output=True,
        text=True,
    )
    assert refused.returncode == 2
    assert message in refused.stderr


def test_judging_a_study_without_a_finished_trial_says_so(tmp_path):
    refused = subprocess.run(
        [sys.executable, str(EXAMPLE), "--storage", str(tmp_path / "j"), "--study", "empty"]
        + ["--trials", "0", "--judge-seeds", "5"],
        capture_output=True,
        text=True,
    )
    assert refused.returncode == 1
    assert "study 'empty'" in refused.stderr and "has no finished trial yet" in refused.stderr
