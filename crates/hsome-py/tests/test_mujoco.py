"""Python's own `mujoco` package and `hsome` in one process, imported in either order: both
load the same MuJoCo 3.17.0 library (one copy: the first loaded serves both), and both
simulate."""

import subprocess
import sys

import pytest

SCRIPT = """
import {first}, {second}
import mujoco, hsome
assert mujoco.__version__ == hsome.MUJOCO_VERSION == "3.17.0", (mujoco.__version__, hsome.MUJOCO_VERSION)
model = mujoco.MjModel.from_xml_path({model!r})
data = mujoco.MjData(model)
for _ in range(100):
    mujoco.mj_step(model, data)
assert data.time > 0
summary = hsome.run_experiment("double-tap", {{"report.videos": "none"}}, trials=1, out={out!r})
assert summary["trials"] == 1
print("both simulated")
"""


@pytest.mark.parametrize("first, second", [("mujoco", "hsome"), ("hsome", "mujoco")])
def test_mujoco_and_hsome_share_a_process(root, tmp_path, first, second):
    script = SCRIPT.format(
        first=first,
        second=second,
        model=str(root / "models" / "tapping" / "tapping.xml"),
        out=str(tmp_path / "run"),
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "both simulated" in done.stdout
