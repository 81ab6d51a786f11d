"""`hsome recall`'s job done from Python, for timing the two as whole processes:

    python replay_job.py MODEL OBSERVATIONS OUT

reads the hierarchy and an observation CSV (one `obs.<name>` column per channel), replays it
with `Hierarchy.replay` (weights 0.1, 0.9, 0), and writes the commands as CSV.
"""

import sys

import numpy as np

import hsome


def main():
    model, observations, out = sys.argv[1:4]
    h = hsome.Hierarchy.load(model)
    with open(observations) as f:
        header = f.readline().strip().split(",")
    columns = [header.index(f"obs.{n}") for n in h.observation_names]
    obs = np.loadtxt(observations, delimiter=",", skiprows=1, usecols=columns, ndmin=2)
    commands = h.replay(obs, (0.1, 0.9, 0.0))
    header = ",".join(f"act.{n}" for n in h.action_names)
    np.savetxt(out, commands, delimiter=",", header=header, comments="", fmt="%.17g")


if __name__ == "__main__":
    main()
