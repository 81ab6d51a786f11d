"""MiniSom's `train_random` on the work of `hsome bench som`: prints one line,
`minisom <steps/s> steps/s (<us> us/step)`. Run by `cargo xtask bench-peers`."""

import argparse
import time

import numpy as np
from minisom import MiniSom


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rows", type=int, default=12)
    p.add_argument("--cols", type=int, default=12)
    p.add_argument("--dim", type=int, default=30)
    p.add_argument("--samples", type=int, default=1000)
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--sigma", type=float, default=3.0)
    p.add_argument("--lr", type=float, default=0.5)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    data = rng.random((a.samples, a.dim))
    som = MiniSom(a.rows, a.cols, a.dim, sigma=a.sigma, learning_rate=a.lr,
                  neighborhood_function="gaussian", random_seed=a.seed)
    start = time.perf_counter()
    som.train_random(data, a.steps)
    seconds = time.perf_counter() - start
    rate = a.steps / seconds
    print(f"minisom {rate:.0f} steps/s ({1e6 / rate:.3f} us/step)")


if __name__ == "__main__":
    main()
