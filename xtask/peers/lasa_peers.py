"""The LASA benchmark's peers, run by `hsome experiment lasa` when its scenario names a Python
(`cargo xtask bench-peers lasa` installs one under target/peers/).

    python lasa_peers.py REQUEST.json OUT_FOLDER

REQUEST.json (written by hsome) names the demonstrations (`data`: a CSV of shape, demo, sample,
time, x, y), how many folds to run side by side (`workers`: hsome's threads), the folds (shape, held-out demonstration, its start, goal, sampling period and
number of samples), the methods and their settings. For every fold each method trains on the
shape's other demonstrations and reproduces the held-out one's duration from its start, at its
samples. This script writes trajectories only (OUT_FOLDER/trajectories.csv: method, shape,
fold, sample, x, y) and wall times (OUT_FOLDER/timing.csv: method, shape, fold, fit_s,
reproduce_s); hsome scores every method with the same code.

The methods, after their libraries' own examples:
- dmp: movement_primitives' DMP fitted (imitate) to the time-aligned mean of the training
  demonstrations, configured with the held-out start and the goal, run open loop for the
  held-out duration;
- promp: movement_primitives' ProMP learnt (imitate) from the training demonstrations on a
  normalised time axis, conditioned on the held-out start at t = 0 and on the goal at t = 1,
  its mean trajectory;
- gmr: gmr's Gaussian mixture over (position, velocity) of the training demonstrations; the
  velocity regressed on the position (GMR) drives the point from the held-out start, integrated
  at the held-out sampling period (the state-based use of GMR on this dataset).
"""
import os

# One BLAS thread per process: the folds run side by side, one process a core.
for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import csv  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from collections import defaultdict  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402
from gmr import GMM  # noqa: E402
from movement_primitives.dmp import DMP  # noqa: E402
from movement_primitives.promp import ProMP  # noqa: E402


def read_demos(path):
    demos = defaultdict(dict)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            demo = demos[row["shape"]].setdefault(int(row["demo"]), ([], []))
            demo[0].append(float(row["time"]))
            demo[1].append((float(row["x"]), float(row["y"])))
    return {
        shape: {k: (np.array(t), np.array(p)) for k, (t, p) in by_demo.items()}
        for shape, by_demo in demos.items()
    }


def resample(positions, n):
    """positions at n evenly spaced instants over its own duration."""
    u = np.linspace(0.0, 1.0, len(positions))
    v = np.linspace(0.0, 1.0, n)
    return np.column_stack([np.interp(v, u, positions[:, d]) for d in range(2)])


def at_samples(times, positions, dt, n):
    """A trajectory at the instants 0, dt, ..., (n - 1) dt, by linear interpolation."""
    want = dt * np.arange(n)
    return np.column_stack([np.interp(want, times, positions[:, d]) for d in range(2)])


def dmp(train, fold, settings):
    n = fold["samples"]
    started = time.perf_counter()
    mean = np.mean([resample(p, n) for _, p in train], axis=0)
    duration = float(np.mean([t[-1] for t, _ in train]))
    T = np.linspace(0.0, duration, n)
    model = DMP(n_dims=2, execution_time=duration, dt=duration / (n - 1),
                n_weights_per_dim=settings["n_weights_per_dim"])
    model.imitate(T, mean)
    fit = time.perf_counter() - started
    started = time.perf_counter()
    held_duration = fold["dt"] * (n - 1)
    model.execution_time_ = held_duration
    model.dt_ = fold["dt"]
    model.configure(start_y=np.array(fold["start"], dtype=float),
                    goal_y=np.array(fold["goal"], dtype=float))
    times, Y = model.open_loop()
    path = at_samples(np.asarray(times), np.asarray(Y), fold["dt"], n)
    return path, fit, time.perf_counter() - started


def promp(train, fold, settings):
    n = fold["samples"]
    started = time.perf_counter()
    Ys = np.array([resample(p, n) for _, p in train])
    Ts = np.tile(np.linspace(0.0, 1.0, n), (len(train), 1))
    model = ProMP(n_dims=2, n_weights_per_dim=settings["n_weights_per_dim"])
    model.imitate(Ts, Ys)
    fit = time.perf_counter() - started
    started = time.perf_counter()
    tiny = 1e-6 * np.eye(2)
    model = model.condition_position(np.array(fold["start"], dtype=float), y_cov=tiny, t=0.0, t_max=1.0)
    model = model.condition_position(np.array(fold["goal"], dtype=float), y_cov=tiny, t=1.0, t_max=1.0)
    path = model.mean_trajectory(np.linspace(0.0, 1.0, n))
    return path, fit, time.perf_counter() - started


def gmr(train, fold, settings):
    n = fold["samples"]
    started = time.perf_counter()
    samples = []
    for t, p in train:
        v = np.diff(p, axis=0) / np.diff(t)[:, None]
        v = np.vstack([v, np.zeros((1, 2))])
        samples.append(np.hstack([p, v]))
    X = np.vstack(samples)
    model = GMM(n_components=settings["n_components"], random_state=settings["seed"])
    model.from_samples(X)
    fit = time.perf_counter() - started
    started = time.perf_counter()
    position = np.array(fold["start"], dtype=float)
    path = [position.copy()]
    for _ in range(n - 1):
        velocity = model.predict(np.array([0, 1]), position[np.newaxis])[0]
        position = position + fold["dt"] * velocity
        path.append(position.copy())
    return np.array(path), fit, time.perf_counter() - started


METHODS = {"dmp": dmp, "promp": promp, "gmr": gmr}


def exit_with_parent():
    """Ends this script within a second of the hsome that started it (killed, it cannot
    stop its child itself)."""
    parent = os.getppid()

    def watch():
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


_DEMOS = None
_REQUEST = None


def _start_worker(demos, request):
    global _DEMOS, _REQUEST
    _DEMOS, _REQUEST = demos, request
    exit_with_parent()


def run_fold(fold):
    """Every method on one fold: (rows of trajectories.csv, rows of timing.csv)."""
    shape = _DEMOS[fold["shape"]]
    train = [shape[k] for k in sorted(shape) if k != fold["fold"]]
    paths, times = [], []
    for method in _REQUEST["methods"]:
        path, fit, reproduce = METHODS[method](train, fold, _REQUEST["settings"][method])
        for i, (x, y) in enumerate(path):
            paths.append([method, fold["shape"], fold["fold"], i, repr(float(x)), repr(float(y))])
        times.append([method, fold["shape"], fold["fold"], fit, reproduce])
    return paths, times


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: lasa_peers.py REQUEST.json OUT_FOLDER")
    exit_with_parent()
    request_path, out = sys.argv[1], sys.argv[2]
    with open(request_path) as f:
        request = json.load(f)
    demos = read_demos(request["data"])
    workers = max(1, int(request.get("workers") or os.cpu_count() or 1))
    with open(f"{out}/trajectories.csv", "w", newline="") as paths, \
            open(f"{out}/timing.csv", "w", newline="") as timing, \
            ProcessPoolExecutor(max_workers=workers, initializer=_start_worker,
                                initargs=(demos, request)) as pool:
        paths_csv = csv.writer(paths)
        timing_csv = csv.writer(timing)
        paths_csv.writerow(["method", "shape", "fold", "sample", "x", "y"])
        timing_csv.writerow(["method", "shape", "fold", "fit_s", "reproduce_s"])
        # In the request's order, whatever the workers: the files are the same every run.
        for fold, (rows, times) in zip(request["folds"], pool.map(run_fold, request["folds"])):
            paths_csv.writerows(rows)
            timing_csv.writerows(times)
            print(f"{fold['shape']} fold {fold['fold']}", flush=True)


if __name__ == "__main__":
    main()
