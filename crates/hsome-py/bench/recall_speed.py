"""How fast HSOME recalls from Python, on the double-tap hierarchy of a real run.

    python recall_speed.py [--steps N] [--rounds R]

Runs the double-tap scenario for one trial (seed 2026) into a temporary folder, then, on
that trial's hierarchy and demonstration:
- `Recall.step` from a Python loop, one call a step (period = the demonstration's length,
  so the memory restarts with each pass, as in the Rust criterion bench);
- `Hierarchy.replay` on the same steps in one call: the Rust cost of a step with no Python
  call around it, so the difference is what the Python boundary costs.
Prints the median of R rounds of N steps each, in microseconds a step.
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import hsome


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "double-tap"
        hsome.run_experiment(
            "double-tap", {"report.videos": "none"}, trials=1, seed=2026, out=out
        )
        h = hsome.Hierarchy.load(out / "hierarchies" / "trial-00.json")
        demo = hsome.read_demonstrations(out / "demonstrations.csv")[0]
    period = len(demo)
    obs = np.ascontiguousarray(np.resize(demo.obs, (args.steps, demo.obs.shape[1])))
    rows = [np.ascontiguousarray(row) for row in demo.obs]
    weights = (0.1, 0.9, 0.0)

    def stepped():
        recall = h.recall(weights, period=period)
        step = recall.step
        started = time.perf_counter()
        for t in range(args.steps):
            step(rows[t % period])
        return (time.perf_counter() - started) / args.steps

    def replayed():
        started = time.perf_counter()
        h.replay(obs, weights, period=period)
        return (time.perf_counter() - started) / args.steps

    step_s = statistics.median(stepped() for _ in range(args.rounds))
    replay_s = statistics.median(replayed() for _ in range(args.rounds))
    print(f"hierarchy: {h!r}")
    print(f"demonstration: {period} steps; {args.steps} steps a round, median of {args.rounds}")
    print(f"Recall.step from Python: {step_s * 1e6:.3f} µs/step")
    print(f"Hierarchy.replay (Rust loop): {replay_s * 1e6:.3f} µs/step")
    print(f"the Python call's own cost: {(step_s - replay_s) * 1e6:.3f} µs/step")


if __name__ == "__main__":
    main()
