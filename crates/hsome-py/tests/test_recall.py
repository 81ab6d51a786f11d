"""Training and recall from Python: the hidden-state task, bit-identical replays, every
option reachable, and bad input refused with the argument named."""

import pickle

import numpy as np
import pytest

import hsome
from conftest import SMALL, hidden_state_demo


def closed_loop(recall, steps=5):
    x, moves = 0.0, []
    for _ in range(steps):
        dx = recall.step(np.array([x]))[0]
        moves.append(dx)
        x += round(dx)
    return moves


def test_the_memory_solves_the_hidden_state(small):
    moves = closed_loop(small.recall(weights=(0.1, 0.9, 0.0)))
    assert [round(m) for m in moves] == [1, 1, -1, -1, 0]


def test_without_the_historical_match_the_hidden_state_is_lost(small):
    # The ablation: the input match alone gives observation 1 one action both times.
    moves = closed_loop(small.recall(weights=(1.0, 0.0, 0.0)))
    assert [round(m) for m in moves] != [1, 1, -1, -1, 0]


def test_last_step_tells_what_won(small):
    recall = small.recall()
    assert recall.last is None
    command = recall.step([0.0])
    last = recall.last
    assert last.step == 0 and recall.steps == 1
    assert last.command == list(command)
    assert 0 <= last.winner < 16
    assert last.ap == pytest.approx(0.1 * last.im + 0.9 * last.hm + 0.0 * last.dr)
    assert len(recall.activation_potential()) == 16
    assert recall.activation_potential()[last.winner] == pytest.approx(last.ap)
    recall.reset()
    assert recall.steps == 0 and recall.last is None


def test_replay_equals_stepping_a_fresh_recall_bit_for_bit(small):
    obs = np.array([[0.0], [1.0], [2.0], [1.0], [0.0], [0.3], [1.7]])
    replayed = small.replay(obs, weights=(0.3, 0.7, 0.0))
    recall = small.recall(weights=(0.3, 0.7, 0.0))
    stepped = np.array([recall.step(row) for row in obs])
    assert replayed.shape == (7, 1)
    assert np.array_equal(replayed, stepped)


def test_saved_loaded_and_pickled_hierarchies_recall_the_same(small, tmp_path):
    path = tmp_path / "model.json"
    small.save(path)
    obs = np.array([[0.0], [1.0], [2.0], [1.0], [0.0]])
    again = hsome.Hierarchy.load(path)
    pickled = pickle.loads(pickle.dumps(small))
    for other in (again, pickled, hsome.Hierarchy.from_json(small.to_json())):
        assert np.array_equal(other.replay(obs), small.replay(obs))


def test_training_is_deterministic_and_the_seed_counts():
    demo = hidden_state_demo()
    a = hsome.Hierarchy.train(SMALL, [demo], seed=7)
    b = hsome.Hierarchy.train(SMALL, [demo], seed=7)
    c = hsome.Hierarchy.train(SMALL, [demo], seed=8)
    assert a.to_json() == b.to_json()
    assert a.to_json() != c.to_json()


def test_a_config_file_trains_as_its_dict(root):
    demo = hidden_state_demo()
    from_file = hsome.Hierarchy.train(root / "configs" / "abstract.toml", [demo])
    config = {
        "stm_capacity": 4,
        "discount": 0.99,
        "bottom": {
            "rows": 8, "cols": 8, "steps": 20000, "learning_rate": 0.9,
            "neighbourhood": {"kind": "moore"}, "seed": 1,
        },
        "layers": [{"rows": r, "cols": r} for r in (6, 4, 3, 2)],
    }
    assert hsome.Hierarchy.train(config, [demo]).to_json() == from_file.to_json()


def test_every_option_reaches_the_library(small):
    obs = np.array([[0.0], [1.0], [2.0], [1.0], [0.0]] * 3)
    plain = small.replay(obs)
    options = [
        {"recovery": 0.5},
        {"period": 5},
        {"period": 5, "reprime_threshold": 1.5, "reprime_entry": "phase"},
        {"historical_match": "window"},
        {"historical_match": "capacity"},
        {"reward": "successors", "connection_radius": 0.2},
        {"clamp_observation": True},
    ]
    for option in options:
        assert small.replay(obs, **option).shape == plain.shape
    # Recovery blends the expected observation into the command of a same-named channel;
    # here no action channel is named like an observation, so it changes nothing.
    assert np.array_equal(small.replay(obs, recovery=1.0), plain)


@pytest.mark.parametrize(
    "options, named",
    [
        ({"recovery": 2.0}, "recovery"),
        ({"period": 0}, "period"),
        ({"reprime_threshold": 1.0}, "reprime_threshold"),
        ({"historical_match": "best"}, "historical_match"),
        ({"reward": "local"}, "reward"),
        ({"connection_radius": 0.5}, "connection_radius"),
        ({"reprime_entry": "middle"}, "reprime_entry"),
        ({"recovrey": 0.5}, "recovrey"),
    ],
)
def test_bad_options_are_refused_by_name(small, options, named):
    with pytest.raises(ValueError, match=named):
        small.recall(**options)


def test_bad_weights_are_refused(small):
    with pytest.raises(ValueError, match="weights"):
        small.recall(weights=(0.5, 0.9, 0.0))


@pytest.mark.parametrize(
    "obs, message",
    [
        (np.array([0.0, 1.0]), r"obs: expected 1 values \(x\), got 2"),
        (np.array([[0.0]]), r"obs: expected a 1-D array of 1 values \(x\), got shape \(1, 1\)"),
        (np.array([np.nan]), r"`x` is not finite"),
        (np.array([np.inf]), r"`x` is not finite"),
        ("zero", r"obs: not an array of numbers"),
    ],
)
def test_bad_observations_are_refused_clearly(small, obs, message):
    recall = small.recall()
    with pytest.raises(ValueError, match=message):
        recall.step(obs)


def test_observations_in_other_forms_are_read(small):
    recall = small.recall()
    a = recall.step([0.0])
    recall.reset()
    b = recall.step(np.array([0], dtype=np.int32))
    recall.reset()
    c = recall.step(np.array([[0.0, 9.0]])[:, 0])  # a strided view
    assert np.array_equal(a, b) and np.array_equal(a, c)


def test_replay_refuses_a_bad_matrix(small):
    with pytest.raises(ValueError, match=r"obs: expected an array of shape \(T, 1\)"):
        small.replay(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"obs row 2"):
        small.replay(np.array([[0.0], [1.0], [np.nan]]))


def test_demonstrations_are_checked():
    with pytest.raises(ValueError, match=r"act: expected an array of shape \(3, 1\)"):
        hsome.Demonstration(np.zeros((3, 1)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="not finite"):
        hsome.Demonstration(np.array([[np.nan]]), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="obs"):
        hsome.Demonstration(np.zeros((3, 2)), np.zeros((3, 1)), obs_names=["x"])
    demo = hsome.Demonstration(np.zeros((3, 2)), np.ones((3, 1)))
    assert demo.obs_names == ["obs0", "obs1"] and demo.act_names == ["act0"]
    assert list(demo.reward) == [0.0, 0.0, 1.0]
    assert repr(demo) == "Demonstration(3 steps; obs: obs0, obs1; act: act0)"


def test_demonstrations_of_other_channels_do_not_train_together():
    a = hidden_state_demo()
    b = hsome.Demonstration(a.obs, a.act, obs_names=["y"], act_names=["dx"])
    with pytest.raises(ValueError, match="demonstration 1 has the channels"):
        hsome.Hierarchy.train(SMALL, [a, b])


def test_bad_configs_name_the_key(root):
    demo = hidden_state_demo()
    bad = dict(SMALL, bottom=dict(SMALL["bottom"], rows=0))
    with pytest.raises(ValueError, match=r"^config: key `bottom`: .*got 0x4"):
        hsome.Hierarchy.train(bad, [demo])
    with pytest.raises(ValueError, match=r"^config: .*unknown field `bottm`"):
        hsome.Hierarchy.train(dict(SMALL, bottm={}), [demo])
    with pytest.raises(ValueError, match=r'config\["bottom"\]\["rows"\]: a NoneType'):
        hsome.Hierarchy.train(dict(SMALL, bottom={"rows": None}), [demo])
    with pytest.raises(FileNotFoundError):
        hsome.Hierarchy.train(root / "configs" / "missing.toml", [demo])
    huge = dict(SMALL, bottom={"rows": 1000, "cols": 1000, "steps": 100_000_000})
    with pytest.raises(ValueError, match="force=True"):
        hsome.Hierarchy.train(huge, [demo])


def test_demonstration_files_round_trip(tmp_path):
    demo = hidden_state_demo()
    path = tmp_path / "demos.csv"
    hsome.write_demonstrations(path, [demo, demo])
    read = hsome.read_demonstrations(path)
    assert len(read) == 2
    assert np.array_equal(read[1].obs, demo.obs) and np.array_equal(read[1].act, demo.act)
    assert read[0].obs_names == ["x"]


def test_diagnostics_are_arrays(small):
    d = small.diagnostics([hidden_state_demo()])
    assert d["u_matrix"].shape == (4, 4) and d["hits"].shape == (4, 4)
    assert d["hits"].sum() == d["samples"] == 5
    assert 0.0 <= d["topographic_error"] <= 1.0


def test_reprs_say_what_an_object_is(small):
    assert repr(small).startswith("Hierarchy(obs: x; act: dx; bottom 4x4;")
    recall = small.recall()
    recall.step([0.0])
    assert repr(recall) == "Recall(weights λ 0.1 ψ 0.9 φ 0; 1 steps taken)"
    assert repr(recall.last).startswith("Step(0: winner ")


def test_missing_files_are_file_not_found(tmp_path):
    for call in (
        lambda: hsome.Hierarchy.load(tmp_path / "none.json"),
        lambda: hsome.read_demonstrations(tmp_path / "none.csv"),
    ):
        with pytest.raises(FileNotFoundError, match="none"):
            call()
    bad = tmp_path / "bad.json"
    bad.write_text("{ not json")
    with pytest.raises(ValueError, match="bad.json"):
        hsome.Hierarchy.load(bad)
