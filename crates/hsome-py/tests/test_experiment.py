"""The experiments from Python: a run folder and its summary, the closed loop's commands
replayed bit for bit from the recorded observations, and bad overrides refused by key."""

import csv
import json
import pathlib

import numpy as np
import pytest

import hsome


@pytest.fixture(scope="module")
def double_tap(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "double-tap"
    summary = hsome.run_experiment(
        "double-tap", {"report.videos": "none"}, trials=1, seed=2026, out=out, threads=1
    )
    return out, summary


def test_run_experiment_returns_the_summary(double_tap):
    out, summary = double_tap
    assert pathlib.Path(summary["run_folder"]) == out
    written = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == written["trials"] == 1
    assert summary["scenario"] == "double-tap" and summary["experiment"] == "tapping"
    assert isinstance(summary["criteria_met"], bool)


def test_the_closed_loop_is_replayed_bit_for_bit(double_tap):
    out, summary = double_tap
    hierarchy = hsome.Hierarchy.load(out / "hierarchies" / "trial-00.json")
    with open(out / "traces" / "trial-00.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    decisions = {}
    for row in rows:
        decisions.setdefault(int(row["decision"]), row)
    names = hierarchy.observation_names
    joints = hierarchy.action_names
    obs = np.array([[float(r[f"obs.{n}"]) for n in names] for r in decisions.values()])
    commands = np.array([[float(r[f"cmd.{j}"]) for j in joints] for r in decisions.values()])
    w = summary["weights"]
    replayed = hierarchy.replay(
        obs,
        (w["lambda"], w["psi"], w["phi"]),
        historical_match=summary["historical_match"],
        reward=summary["reward"],
        connection_radius=summary["connection_radius"],
    )
    assert len(decisions) > 10
    assert np.array_equal(replayed, commands)


def test_bad_overrides_are_refused_by_key(tmp_path):
    with pytest.raises(ValueError, match="trails"):
        hsome.run_experiment("double-tap", {"trails": 2}, out=tmp_path / "a")
    with pytest.raises(ValueError, match="physics.timestep"):
        hsome.run_experiment("double-tap", {"physics.timestep": 1e9}, out=tmp_path / "b")
    with pytest.raises(ValueError, match="no scenario"):
        hsome.run_experiment("double-tapp", out=tmp_path / "c")
    assert not any(tmp_path.iterdir())
