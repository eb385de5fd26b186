"""The task interpreter and the generated Python task controller run the same tree with the same
results: both get the same fault script, and the attempts they report must agree."""

from __future__ import annotations

import importlib.util
import json

import pytest
from tasks_faults import FAULT_SCRIPTS, interpreter_attempts
from tasks_paths import ROOT, TASKS_RECIPE

from actgen.errors import InputError
from actgen.recipe import check_recipe
from actgen.runtime.faults import parse_fault
from actgen.runtime.interpreter import resolve_parameters
from actgen.wire import support
from actgen.wire.outputs import OutputReferenceError, resolve_reference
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


def test_a_version_1_recipe_fills_output_references_in_the_controller(library):
    data = json.loads(TASKS_RECIPE.read_text())
    data.pop("tree")  # the skills in order (the controller runs a version-1 list as it is)
    data["format"], data["skills"] = "actgen-recipe/1", data["skills"][:5]
    module = generated()
    cell = ScriptedCell(module, [])
    result = support.run_recipe(data, ScriptedContext(module.ACTIVITIES, cell))
    assert result["status"] == "completed", result
    assert [s["order"] for s in result["skills"]] == list(range(1, 6))  # skill 4 picked at skill 3's pose


def test_an_output_reference_that_cannot_be_filled_has_one_message_on_both_routes(library, tasks):
    message = "parameter 'approach': skill 3 produced no 'pose'"
    with pytest.raises(OutputReferenceError, match=f"^{message}$"):
        resolve_reference(tasks["skills"][3]["parameters"]["approach"], {3: {"found": False}}, "approach")
    skill = check_recipe(tasks, library).raise_for_errors().skills[3]
    with pytest.raises(InputError, match=f"^{message}$"):  # the interpreter: the skill fails with it
        resolve_parameters(skill, {3: {"found": False}})
    tasks["tree"] = {"sequence": [{"skill": 1}, {"skill": 2}, {"skill": 3}, {"skill": 4}]}

    class NoPose(ScriptedCell):  # skill 3's camera says found, and gives no pose
        def devices(self):
            def estimate(args):
                block_2 = args["features"].get("part") == tasks["skills"][2]["part"]
                return {"found": True} if block_2 else {"found": True, "pose": FOUND}

            return support.StandardDevices(
                {"capture_point_cloud": lambda args: {"cloud": {}}, "estimate_pose": estimate}
            )

    module = generated()
    result = support.run_recipe(tasks, ScriptedContext(module.ACTIVITIES, NoPose(module, [])))
    assert result["status"] == "failed" and result["skills"][-1] == {
        "order": 4,
        "type": "pick",
        "ok": False,
        "message": message,
    }


WORLD_SCRIPTS = [[], ["1:grip_miss:2"], ["1:grip_miss:2", "4:grip_miss"], ["6:localization_failure"]]


@pytest.mark.parametrize("faults", WORLD_SCRIPTS)
def test_both_runners_follow_world_state_conditions_alike(library, tasks, faults):
    """``if`` on the world state: place block 1 only when it is held, pick block 2 only when it was
    localised (a fallback localises it when block 1's pick gives up)."""
    block_1, block_2 = tasks["skills"][0]["part"], tasks["skills"][2]["part"]
    tasks["tree"] = {
        "sequence": [
            {"fallback": [{"retry": {"times": 2, "do": {"skill": 1}}}, {"skill": 3}]},
            {"if": {"condition": {"holding": block_1}, "then": {"skill": 2}}},
            {"if": {"condition": {"localized": block_2}, "then": {"sequence": [{"skill": 4}, {"skill": 5}]}}},
            {"fallback": [{"skill": 6}, {"skill": 7}]},
            {"skill": 8},
        ]
    }
    expected = interpreter_attempts(library, tasks, faults)
    assert controller_attempts(tasks, faults) == expected
    if faults == ["1:grip_miss:2"]:  # block 1 never held: not placed; block 2 localised: picked and placed
        assert expected == (
            "succeeded",
            [(1, False), (1, False), (3, True), (4, True), (5, True), (6, True), (8, True)],
        )
