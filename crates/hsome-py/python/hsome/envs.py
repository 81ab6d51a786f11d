"""Gymnasium environments of the project's worlds, on the Rust simulation: importing this
module registers them.

- ``hsome/DoubleTap-v0``: the NAO-like producer's arm must tap the receiver's skin twice and
  return to rest (the paper's Experiment A). Observation: the five arm joints' angles (rad),
  the fingertip's and the skin's touch readings (N), with the scenario's sensor noise.
  Action: the five joint targets (rad), held for one decision (0.12 s, the rate HSOME
  decides at). Reward 1 on the step that ends the episode with exactly two taps and the arm
  at rest, 0 otherwise; terminated then, or after a third tap; truncated after the
  scenario's ``max_decisions``.

    >>> import gymnasium as gym, hsome.envs
    >>> env = gym.make("hsome/DoubleTap-v0")
    >>> obs, info = env.reset(seed=1)
    >>> obs.shape, info["observation_names"][5:]
    ((7,), ['fingertip_pressure', 'skin_pressure'])

Any tapping scenario and its overrides serve: ``gym.make("hsome/DoubleTap-v0",
scenario="single-tap", overrides={"reproduction.angle_noise": 0.0})``.

- ``hsome/Swim-v0``: the salamander swims in the walled aquarium (the paper's Experiment
  C) from a random placement drawn from the seed. Observation: what HSOME observes (the
  eyes' difference and the swimming flag, and the eyes' mean as the swim scenario sets
  it). Action: the ten joint targets (rad: six spine hinges, four legs), held for one
  control period (1/56 s). Reward: the pool's cells the head enters for the first time,
  less 1 when a wall contact begins. Truncated after the scenario's ``duration``, never
  terminated. ``gym.make("hsome/Swim-v0", overrides={"reproduction.duration": 20})`` for
  shorter episodes. ``Cpg`` is the swim's baseline controller, the salamander's central
  pattern generator (``Cpg().step()`` gives the next targets).
"""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._hsome import Cpg, SwimEnvCore, TapEnvCore

__all__ = ["Cpg", "DoubleTap", "Swim"]


class _World(gym.Env):
    """A Rust world's environment core in Gymnasium's API."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}
    _core = None

    def __init__(self, render_mode, scenario, overrides, width, height):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.core = self._core(scenario, overrides)
        self.render_mode = render_mode
        self.width, self.height = width, height
        self.metadata = dict(self.metadata, render_fps=1.0 / self.core.step_seconds)
        names = self.core.observation_names
        obs_bounds = np.array(self.core.observation_bounds)
        self.observation_space = spaces.Box(obs_bounds[:, 0], obs_bounds[:, 1], dtype=np.float64)
        self.action_space = self._action_space()
        self._names = {"observation_names": list(names), "action_names": list(self.core.action_names)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # The episode's start jitter and sensor noise come from Gymnasium's seeded generator.
        obs = self.core.reset(int(self.np_random.integers(2**63)))
        return obs, dict(self._names)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.core.step(np.asarray(action, dtype=np.float64))
        return obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array":
            return self.core.render(self.width, self.height)
        return None

    def __repr__(self):
        return f"{type(self).__name__}({self.core!r})"


class DoubleTap(_World):
    """The double tap (``hsome/DoubleTap-v0``); see the module's documentation."""

    _core = TapEnvCore

    def __init__(self, render_mode=None, scenario="double-tap", overrides=None, width=480, height=360):
        super().__init__(render_mode, scenario, overrides, width, height)

    def _action_space(self):
        bounds = np.array(self.core.action_bounds)
        return spaces.Box(bounds[:, 0], bounds[:, 1], dtype=np.float64)


class Swim(_World):
    """The salamander's swim (``hsome/Swim-v0``); see the module's documentation."""

    _core = SwimEnvCore

    def __init__(self, render_mode=None, scenario="swim", overrides=None, width=480, height=360):
        super().__init__(render_mode, scenario, overrides, width, height)

    def _action_space(self):
        bounds = np.array(self.core.action_bounds)
        return spaces.Box(bounds[:, 0], bounds[:, 1], dtype=np.float64)


gym.register(id="hsome/DoubleTap-v0", entry_point="hsome.envs:DoubleTap")
gym.register(id="hsome/Swim-v0", entry_point="hsome.envs:Swim")
