"""HSOME, the Hierarchical Self-Organizing Map-based Encoding of Pierris & Dahl, for robot
learning by demonstration: train a hierarchy on demonstrations, then let it drive a robot
one step at a time from your own simulation loop.

    >>> import numpy as np, hsome
    >>> obs = np.array([[0.0], [1.0], [2.0], [1.0], [0.0]])
    >>> act = np.array([[1.0], [1.0], [-1.0], [-1.0], [0.0]])
    >>> demo = hsome.Demonstration(obs, act, obs_names=["x"], act_names=["dx"])
    >>> config = {"bottom": {"rows": 4, "cols": 4, "steps": 5000},
    ...           "layers": [{"rows": 2, "cols": 2}] * 4}
    >>> h = hsome.Hierarchy.train(config, [demo])
    >>> recall = h.recall(weights=(0.1, 0.9, 0.0))
    >>> x, moves = 0.0, []
    >>> for _ in range(5):
    ...     dx = recall.step(np.array([x]))[0]
    ...     moves.append(round(dx))
    ...     x += round(dx)
    >>> moves
    [1, 1, -1, -1, 0]

The tutorial is docs/python.md in the repository.
"""

from ._hsome import (
    MUJOCO_VERSION,
    Demonstration,
    Hierarchy,
    Recall,
    Step,
    __version__,
    read_demonstrations,
    run_experiment,
    write_demonstrations,
)

__all__ = [
    "MUJOCO_VERSION",
    "Demonstration",
    "Hierarchy",
    "Recall",
    "Step",
    "__version__",
    "read_demonstrations",
    "run_experiment",
    "write_demonstrations",
]
