"""Type stubs of the native module, so editors complete the API (docs/python.md)."""

from os import PathLike
from typing import Any, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
MUJOCO_VERSION: str

_Path = Union[str, PathLike[str]]
_Floats = npt.ArrayLike
_Weights = Tuple[float, float, float]

class Demonstration:
    """One demonstration: observations and actions step by step, the reward of each step,
    and the names of the channels."""

    def __init__(
        self,
        obs: _Floats,
        act: _Floats,
        reward: Optional[_Floats] = None,
        obs_names: Optional[Sequence[str]] = None,
        act_names: Optional[Sequence[str]] = None,
    ) -> None:
        """`obs` (T, n_obs) and `act` (T, n_act), one row a step; `reward` (T,) (default 1
        on the last step, 0 before); channel names default to obs0.., act0.."""
    @property
    def obs(self) -> npt.NDArray[np.float64]: ...
    @property
    def act(self) -> npt.NDArray[np.float64]: ...
    @property
    def reward(self) -> npt.NDArray[np.float64]: ...
    @property
    def obs_names(self) -> list[str]: ...
    @property
    def act_names(self) -> list[str]: ...
    def __len__(self) -> int: ...

class Step:
    """What one recall step decided."""

    step: int
    winner: int
    im: float
    hm: float
    dr: float
    ap: float
    command: list[float]
    action: list[float]
    expected_observation: list[float]
    reprimed: bool
    level_winners: list[Optional[int]]

class Recall:
    """One reproduction over a hierarchy (its short-term memory)."""

    def step(self, obs: _Floats) -> npt.NDArray[np.float64]:
        """The command (n_act,) of the node that wins under `obs` (n_obs,)."""
    def reset(self) -> None:
        """Empties the short-term memory."""
    @property
    def last(self) -> Optional[Step]: ...
    @property
    def steps(self) -> int: ...
    def input_match(self) -> npt.NDArray[np.float64]: ...
    def historical_match(self) -> npt.NDArray[np.float64]: ...
    def discounted_reward(self) -> npt.NDArray[np.float64]: ...
    def activation_potential(self) -> npt.NDArray[np.float64]: ...

class Hierarchy:
    """A trained HSOME hierarchy (immutable; `recall` makes a reproduction over it)."""

    @staticmethod
    def train(
        config: Union[_Path, Mapping[str, Any]],
        demonstrations: Sequence[Demonstration],
        *,
        seed: Optional[int] = None,
        force: bool = False,
    ) -> "Hierarchy": ...
    @staticmethod
    def load(path: _Path) -> "Hierarchy": ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def from_json(text: str) -> "Hierarchy": ...
    def to_json(self) -> str: ...
    def recall(
        self,
        weights: _Weights = (0.1, 0.9, 0.0),
        *,
        recovery: float = 0.0,
        period: Optional[int] = None,
        reprime_threshold: Optional[float] = None,
        reprime_entry: Literal["start", "phase"] = "start",
        historical_match: Literal["span", "window", "capacity"] = "span",
        reward: Literal["global", "successors"] = "global",
        connection_radius: float = 0.0,
        clamp_observation: bool = False,
    ) -> Recall: ...
    def replay(
        self,
        obs: _Floats,
        weights: _Weights = (0.1, 0.9, 0.0),
        *,
        recovery: float = 0.0,
        period: Optional[int] = None,
        reprime_threshold: Optional[float] = None,
        reprime_entry: Literal["start", "phase"] = "start",
        historical_match: Literal["span", "window", "capacity"] = "span",
        reward: Literal["global", "successors"] = "global",
        connection_radius: float = 0.0,
        clamp_observation: bool = False,
    ) -> npt.NDArray[np.float64]: ...
    def diagnostics(self, demonstrations: Sequence[Demonstration]) -> dict[str, Any]: ...
    @property
    def observation_names(self) -> list[str]: ...
    @property
    def action_names(self) -> list[str]: ...
    @property
    def height(self) -> int: ...
    @property
    def occupied_counts(self) -> list[int]: ...
    @property
    def stm_capacity(self) -> int: ...

def read_demonstrations(path: _Path) -> list[Demonstration]: ...
def write_demonstrations(path: _Path, demonstrations: Sequence[Demonstration]) -> None: ...
def run_experiment(
    scenario: _Path,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    seed: Optional[int] = None,
    trials: Optional[int] = None,
    out: Optional[_Path] = None,
    runs: Optional[_Path] = None,
    threads: Optional[int] = None,
    progress: bool = False,
) -> dict[str, Any]: ...

class TapEnvCore:
    """The double tap's world and task (hsome.envs.DoubleTap wraps it in Gymnasium's API)."""

    def __init__(self, scenario: str = "double-tap", overrides: Optional[Mapping[str, Any]] = None) -> None: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def step(
        self, action: _Floats
    ) -> Tuple[npt.NDArray[np.float64], float, bool, bool, dict[str, Any]]: ...
    def render(
        self,
        width: int = 480,
        height: int = 360,
        *,
        distance: float = 1.0,
        azimuth: float = 90.0,
        elevation: float = -15.0,
    ) -> npt.NDArray[np.uint8]: ...
    @property
    def observation_names(self) -> list[str]: ...
    @property
    def action_names(self) -> list[str]: ...
    @property
    def observation_bounds(self) -> list[Tuple[float, float]]: ...
    @property
    def action_bounds(self) -> list[Tuple[float, float]]: ...
    @property
    def step_seconds(self) -> float: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def taps(self) -> int: ...

class SwimEnvCore:
    """The swim's world and task (hsome.envs.Swim wraps it in Gymnasium's API)."""

    def __init__(self, scenario: str = "swim", overrides: Optional[Mapping[str, Any]] = None) -> None: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def step(
        self, action: _Floats
    ) -> Tuple[npt.NDArray[np.float64], float, bool, bool, dict[str, Any]]: ...
    def render(self, width: int = 480, height: int = 360) -> npt.NDArray[np.uint8]: ...
    @property
    def observation_names(self) -> list[str]: ...
    @property
    def observation_bounds(self) -> list[Tuple[float, float]]: ...
    @property
    def action_names(self) -> list[str]: ...
    @property
    def action_bounds(self) -> list[Tuple[float, float]]: ...
    @property
    def step_seconds(self) -> float: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def cells(self) -> int: ...

class Cpg:
    """The salamander's central pattern generator (the swim's baseline controller)."""

    def __init__(self) -> None: ...
    def step(self, eyes: Optional[Tuple[float, float]] = None) -> npt.NDArray[np.float64]: ...
