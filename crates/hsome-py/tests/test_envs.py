"""The worlds as Gymnasium environments: Gymnasium's own checker passes, episodes are
reproducible by seed, a random policy runs to the end, and HSOME's recall, trained by the
experiment, makes the double tap in the environment as it does in the experiment."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hsome
import hsome.envs


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    """A double-tap trial's hierarchy, trained by the experiment."""
    out = tmp_path_factory.mktemp("runs") / "double-tap"
    summary = hsome.run_experiment("double-tap", {"report.videos": "none"}, trials=1, out=out)
    return hsome.Hierarchy.load(out / "hierarchies" / "trial-00.json"), summary


def test_gymnasium_checks_the_double_tap():
    env = gym.make("hsome/DoubleTap-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert info["action_names"] == [
        "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw"
    ]
    assert info["observation_names"][5:] == ["fingertip_pressure", "skin_pressure"]
    assert list(env.observation_space.low[5:]) == [0.0, 0.0]


def test_the_same_seed_gives_the_same_episode():
    def episode(seed):
        env = hsome.envs.DoubleTap()
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        seen = [obs]
        for _ in range(20):
            obs, *_ = env.step(env.action_space.low + rng.random(5) * (env.action_space.high - env.action_space.low))
            seen.append(obs)
        return np.array(seen)

    assert np.array_equal(episode(5), episode(5))
    assert not np.array_equal(episode(5), episode(6))


def test_a_random_policy_runs_to_the_end():
    env = hsome.envs.DoubleTap()
    env.reset(seed=1)
    env.action_space.seed(1)
    for steps in range(1, env.core.max_steps + 1):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            break
    assert terminated or truncated
    assert info["decisions"] == steps
    with pytest.raises(RuntimeError, match="reset"):
        env.step(env.action_space.sample())


def test_hsome_makes_the_double_tap_in_the_environment(taught):
    hierarchy, summary = taught
    w = summary["weights"]
    env = hsome.envs.DoubleTap()
    rewards = []
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        recall = hierarchy.recall((w["lambda"], w["psi"], w["phi"]))
        for _ in range(env.core.max_steps):
            obs, reward, terminated, truncated, info = env.step(recall.step(obs))
            if terminated or truncated:
                break
        rewards.append(reward)
        assert info["taps"] == 2 and terminated, info
    assert rewards == [1.0, 1.0, 1.0]


def test_holding_still_never_taps():
    # The ablation of the task: an arm that holds its start pose makes no tap and is
    # truncated with no reward.
    env = hsome.envs.DoubleTap()
    obs, _ = env.reset(seed=0)
    for _ in range(env.core.max_steps):
        obs, reward, terminated, truncated, info = env.step(obs[:5])
        if terminated or truncated:
            break
    assert truncated and not terminated and reward == 0.0 and info["taps"] == 0


def test_bad_actions_are_refused():
    env = hsome.envs.DoubleTap()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: expected 5 values"):
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="not finite"):
        env.step(np.array([np.nan, 0, 0, 0, 0]))


def test_a_frame_shows_the_robots():
    env = hsome.envs.DoubleTap(render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # not a blank image


def test_not_a_tapping_scenario_is_refused():
    with pytest.raises(ValueError, match="tapping environment needs a tapping scenario"):
        hsome.envs.DoubleTap(scenario="swim")


SHORT = {"reproduction.duration": 10.0}


def test_gymnasium_checks_the_swim():
    env = gym.make("hsome/Swim-v0", overrides=SHORT, render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    assert info["action_names"][:2] == ["spine_1", "spine_2"] and len(info["action_names"]) == 10


def test_a_swim_is_reproducible_and_ends_at_its_duration():
    def episode(seed):
        env = hsome.envs.Swim(overrides=SHORT)
        obs, _ = env.reset(seed=seed)
        cpg = hsome.envs.Cpg()
        heads, total = [], 0.0
        for steps in range(1, env.core.max_steps + 1):
            obs, reward, terminated, truncated, info = env.step(cpg.step())
            heads.append(info["head"])
            total += reward
            assert not terminated
            if truncated:
                break
        assert steps == env.core.max_steps == round(10.0 / env.core.step_seconds)
        return np.array(heads), total, info

    a, total, info = episode(4)
    b, _, _ = episode(4)
    c, _, _ = episode(5)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    # The return is the cells covered less the wall contacts.
    cells = round(info["coverage"] * hsome.envs.Swim(overrides=SHORT).core.cells)
    assert total <= cells


def test_the_cpg_swims_where_holding_still_does_not():
    # The reward is earned by swimming: the CPG's travelling wave covers cells, a body held
    # straight drifts in place.
    def coverage(policy):
        env = hsome.envs.Swim(overrides=SHORT)
        env.reset(seed=1)
        for _ in range(env.core.max_steps):
            _, _, _, truncated, info = env.step(policy())
            if truncated:
                return info["coverage"]

    cpg = hsome.envs.Cpg()
    held = cpg.step() * 0.0
    assert coverage(cpg.step) > 3 * coverage(lambda: held)


def test_a_swim_frame_shows_the_pool():
    env = hsome.envs.Swim(overrides=SHORT, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.std() > 10
