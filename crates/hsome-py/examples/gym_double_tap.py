"""A random policy and HSOME's own recall, each driving the double-tap environment.

    python crates/hsome-py/examples/gym_double_tap.py [--episodes N]

HSOME is taught as the experiment teaches it (one scripted kinesthetic demonstration,
`hsome.run_experiment("double-tap", trials=1)`), then recalls in the environment's loop:
observation in, joint targets out. Any other learner (PPO, say) sees the same `Box` spaces
and reward.
"""

import argparse
import tempfile
from pathlib import Path

import gymnasium as gym

import hsome
import hsome.envs  # registers hsome/DoubleTap-v0


def run(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    reset = getattr(policy, "reset", None)
    if reset:
        reset()
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            ending = "terminated" if terminated else "truncated"
            return reward, info["taps"], info["time"], ending


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    args = parser.parse_args()
    env = gym.make("hsome/DoubleTap-v0")
    env.action_space.seed(0)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "double-tap"
        summary = hsome.run_experiment("double-tap", {"report.videos": "none"}, trials=1, out=out)
        hierarchy = hsome.Hierarchy.load(out / "hierarchies" / "trial-00.json")
    w = summary["weights"]
    recall = hierarchy.recall((w["lambda"], w["psi"], w["phi"]))

    class Hsome:
        def __call__(self, obs):
            return recall.step(obs)

        def reset(self):
            recall.reset()

    policies = {"random": lambda obs: env.action_space.sample(), "hsome": Hsome()}
    for name, policy in policies.items():
        for seed in range(args.episodes):
            reward, taps, time, ending = run(env, policy, seed)
            print(f"{name:6} seed {seed}: reward {reward:.0f}, {taps} taps, {time:5.2f} s, {ending}")


if __name__ == "__main__":
    main()
