"""Python and the `hsome` command agree bit for bit: the same demonstrations and
configuration train the same hierarchy, and the same model, observations and weights give
the same commands."""

import csv
import subprocess

import numpy as np

import hsome
from conftest import hidden_state_demo


def run(hsome_bin, *args):
    done = subprocess.run([hsome_bin, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_python_and_hsome_train_the_same_hierarchy(hsome_bin, root, tmp_path):
    demos = tmp_path / "demos.csv"
    hsome.write_demonstrations(demos, [hidden_state_demo()])
    config = root / "configs" / "abstract.toml"
    run(hsome_bin, "train", "--config", config, "--demos", demos, "--out", tmp_path / "cli.json")
    trained = hsome.Hierarchy.train(config, hsome.read_demonstrations(demos))
    assert trained.to_json() == (tmp_path / "cli.json").read_text()


def test_replay_equals_hsome_recall(hsome_bin, small, tmp_path):
    model = tmp_path / "model.json"
    small.save(model)
    rng = np.random.default_rng(3)
    obs = np.concatenate([[[0.0], [1.0], [2.0], [1.0], [0.0]], rng.uniform(-0.5, 2.5, (40, 1))])
    observations = tmp_path / "obs.csv"
    with open(observations, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["obs.x"])
        writer.writerows([[repr(float(v))] for v in obs[:, 0]])
    for weights in [(0.1, 0.9, 0.0), (0.5, 0.3, 0.2)]:
        out = tmp_path / "recalled.csv"
        text = ",".join(map(str, weights))
        run(hsome_bin, "recall", "--model", model, "--observations", observations,
            "--weights", text, "--historical-match", "window", "--out", out)
        with open(out, newline="") as f:
            cli = np.array([[float(row["act.dx"])] for row in csv.DictReader(f)])
        assert np.array_equal(small.replay(obs, weights, historical_match="window"), cli)
