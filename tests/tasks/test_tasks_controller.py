"""The task interpreter and the generated Python task controller run the same tree with the same
results: both get the same fault script, and the attempts they report must agree."""

from __future__ import annotations

import importlib.util
import json

import pytest
from tasks_faults import FAULT_SCRIPTS, interpreter_attempts
from tasks_paths import ROOT, TASKS_RECIPE

from actgen.runtime.faults import parse_fault
from actgen.wire import support
from actgen.wire.skilltable import Signature
from actgen.wire.units import pack, unpack

CONTROLLER = ROOT / "generated" / "python" / "task_controller.py"
FOUND = {"position": [0.4, -0.25, 0.015], "quaternion": [1.0, 0.0, 0.0, 0.0]}


def generated():
    spec = importlib.util.spec_from_file_location("generated_task_controller", CONTROLLER)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class ScriptedCell:
    """Robot link and PC devices of the generated controller, faulting as ``actgen.runtime.faults`` does."""

    def __init__(self, module, faults: list[str]):
        self.table = module.SKILL_TABLE
        self.config = support.RobotConfig("127.0.0.1", 0, "krl")
        self.left = {f.order: [f.kind, f.times] for f in map(parse_fault, faults)}
        self.kind: str | None = None
        self.sent: list[str] = []

    def begin(self, order: int) -> None:
        entry = self.left.get(order)
        self.kind = None
        if entry and entry[1] > 0:
            entry[1] -= 1
            self.kind = entry[0]

    def call(self, skill_id: int, values):  # RobotLink.call
        signature = self.table[skill_id]
        unpack(signature.params, values, "krl")
        if self.kind in ("device_error", "timeout") and signature.name in ("move_ptp", "pick", "place", "scan"):
            kind, self.kind = self.kind, None
            raise support.RunError(f"{signature.name}: {'timeout' if kind == 'timeout' else 'injected device error'}")
        self.sent.append(signature.name)
        outputs = {"ok": not (self.kind == "grip_miss" and signature.name == "pick")}
        return pack(
            Signature(signature.id, signature.name, signature.outputs), outputs if signature.outputs else {}, "krl"
        )

    def devices(self):
        def estimate(args):
            if self.kind == "localization_failure":
                return {"found": False}
            return {"found": True, "pose": args["features"].get("nominal_pose") or FOUND}

        return support.StandardDevices(
            {"capture_point_cloud": lambda args: {"cloud": {"points": 1}}, "estimate_pose": estimate}
        )


class ScriptedContext(support.Context):
    def __init__(self, activities, cell: ScriptedCell):
        super().__init__(activities, cell, cell.devices())
        self.cell = cell

    def begin_skill(self, order) -> None:
        self.cell.begin(order)


def controller_attempts(data, faults):
    module = generated()
    ctx = ScriptedContext(module.ACTIVITIES, ScriptedCell(module, faults))
    result = support.run_recipe(data, ctx)
    return ("succeeded" if result["status"] == "completed" else "failed"), [
        (s["order"], s["ok"]) for s in result["skills"]
    ]


@pytest.mark.parametrize("faults", FAULT_SCRIPTS)
def test_interpreter_and_generated_controller_agree_on_a_fault_script(library, faults):
    data = json.loads(TASKS_RECIPE.read_text())
    expected = interpreter_attempts(library, data, faults)
    assert controller_attempts(data, faults) == expected
    if faults == ["4:grip_miss", "6:localization_failure"]:
        assert expected == (
            "succeeded",
            [(1, True), (2, True), (3, True), (4, False), (4, True), (5, True), (6, False), (7, True), (8, True)],
        )
