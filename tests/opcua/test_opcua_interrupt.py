"""The cancellation hook ``Backend.set_interrupt`` on the pybullet cell (in its own process)."""

from __future__ import annotations

import json

import pytest
from opcua_helpers import CELL, ROOT

import forked_cli

pytestmark = pytest.mark.sim

SCENARIO = f"""
import json
import numpy as np
from actgen.model.elements import Node, NodeKind
from actgen.semantics.devices import DeviceError, OpRequest
from actgen.runtime.backends.pybullet import SimBackend

backend = SimBackend({str(CELL)!r}, seed=0)
dev = backend.handler
NODE = Node(id="n", kind=NodeKind.ACTION)
target = {{"position": [0.5, -0.25, 0.15], "quaternion": [0.0, 1.0, 0.0, 0.0]}}
def move():
    return dev.run(OpRequest("move_ptp", {{"target": target}}, "robot", "test/move", NODE, 1.0, dev.clock))
steps = []
def check():
    steps.append(1)
    if len(steps) > 40:
        raise DeviceError("halted")
home = dev.scene.arm.commanded.copy()
backend.set_interrupt(check)
try:
    move()
    halted = False
except DeviceError:
    halted = True
stopped_tcp = dev.scene.arm.tcp().position
commanded_gap = float(np.max(np.abs(dev.scene.arm.commanded - home)))
backend.set_interrupt(None)
for _ in range(60):  # the motors hold the commanded joints: the arm settles where it was halted
    dev._step()
held_tcp = dev.scene.arm.tcp().position
move()
reached = (dev.scene.base.inverse() * dev.scene.arm.tcp()).position
backend.close()
print(json.dumps({{"halted": halted, "steps": len(steps), "commanded_gap": commanded_gap,
                  "drift": float(np.linalg.norm(np.subtract(held_tcp, stopped_tcp))), "reached": list(reached)}}))
"""


def test_an_interrupted_motion_stops_holds_and_the_next_motion_starts_from_there():
    done = forked_cli.run_script(SCENARIO, cwd=ROOT, timeout=180)  # a process of its own, forked: no fresh imports
    assert done.returncode == 0, done.stderr[-3000:]
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result["halted"] and result["steps"] == 41  # stopped at the step that raised
    assert result["commanded_gap"] > 0.001  # the arm's commanded joints follow the halted motion, not its start
    assert result["drift"] < 0.01  # it holds there
    assert result["reached"] == pytest.approx([0.5, -0.25, 0.15], abs=0.002)  # and the next motion gets to its target
