"""Shared fixtures: the repository's files, and a small trained hierarchy whose task only
the short-term memory can solve."""

import os
import pathlib

import numpy as np
import pytest

import hsome

ROOT = pathlib.Path(__file__).resolve().parents[3]


def hidden_state_demo():
    """Observations 0 1 2 1 0 with actions +1 +1 -1 -1 0: observation 1 needs +1 the first
    time and -1 the second, which only the memory of the steps before can tell apart."""
    obs = np.array([[0.0], [1.0], [2.0], [1.0], [0.0]])
    act = np.array([[1.0], [1.0], [-1.0], [-1.0], [0.0]])
    return hsome.Demonstration(obs, act, obs_names=["x"], act_names=["dx"])


SMALL = {
    "stm_capacity": 4,
    "bottom": {"rows": 4, "cols": 4, "steps": 5000, "seed": 1},
    "layers": [{"rows": 2, "cols": 2}] * 4,
}


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def small():
    return hsome.Hierarchy.train(SMALL, [hidden_state_demo()])


@pytest.fixture(scope="session")
def hsome_bin():
    """The `hsome` binary `cargo xtask test` built (HSOME_BIN)."""
    path = os.environ.get("HSOME_BIN")
    if not path or not pathlib.Path(path).is_file():
        pytest.fail("HSOME_BIN must name the hsome binary (cargo xtask test sets it)")
    return path
