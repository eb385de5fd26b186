"""Inverse kinematics never hangs: NaN input is refused before pybullet's C loop (which Ctrl-C
cannot reach) and every solve is bounded; Ctrl-C stops a running cell with exit 130."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

import pytest
from hostile_helpers import CELL, RECIPE, ROOT, signal_after_first_skill

pytestmark = pytest.mark.sim

SCENARIO = f"""
import json, math
import numpy as np
from actgen.cell import load_cell
from actgen.geometry import Pose
from actgen.sim.robot import MotionError
from actgen.sim.scene import build_scene
scene = build_scene(load_cell({str(CELL)!r}), seed=0)
arm, out = scene.arm, {{}}
try:
    arm.b.kinematics.inverse_kinematics(arm.b.kinematic_body, arm.b.tcp_link, [0.5, 0, 0.3], [0, 1, 0, 0],
                                        arm.lower, arm.upper, [math.nan] * len(arm.indices))
except ValueError as exc:
    out["world"] = str(exc)
try:
    arm.solve(Pose((0.5, 0.0, 0.3), (0.0, 1.0, 0.0, 0.0)), np.full(len(arm.indices), math.nan))
except MotionError as exc:
    out["seed"] = str(exc)
print("RESULT " + json.dumps(out))
"""


def test_nan_input_to_inverse_kinematics_is_refused_at_once():
    done = subprocess.run([sys.executable, "-c", SCENARIO], capture_output=True, text=True, timeout=60, cwd=ROOT)
    lines = [row for row in done.stdout.splitlines() if row.startswith("RESULT ")]
    assert lines, done.stderr[-3000:]
    line = lines[0]

    result = json.loads(line[len("RESULT ") :])
    assert "not a finite number" in result["world"]
    assert "not finite" in result["seed"]


def test_ctrl_c_stops_a_running_cell_with_exit_130_and_no_traceback():
    run = subprocess.Popen(
        [sys.executable, "-m", "actgen", "run", str(RECIPE), "--cell", str(CELL)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    err = signal_after_first_skill(run, signal.SIGINT, timeout=20)
    assert run.returncode == 130 and "interrupted" in err and "Traceback" not in err, (run.returncode, err[-2000:])
