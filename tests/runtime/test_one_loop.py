"""One skill loop for every route: the seam (run_skill), the route choice, the one report."""

from __future__ import annotations

import pytest

from actgen.errors import InputError
from actgen.runtime import Backend, SkillOutcome, SkillStatus, route_kind, run_recipe, run_skill
from actgen.runtime.backends.dry import DryBackend
from actgen.runtime.report import finish_report, print_report
from actgen.semantics import DeviceError


class Elsewhere(Backend):
    """A route whose skills run elsewhere (as a controller's do): no device handler, its own clock."""

    name = "elsewhere"

    def __init__(self, clock: str = "simulated", fail_at: int | None = None):
        self.clock, self.fail_at, self.ran, self.hooks = clock, fail_at, [], []

    def run_skill(self, library, skill, inputs, seed=0, max_steps=0):
        self.ran.append(skill.order)
        if skill.order == self.fail_at:
            raise DeviceError("the robot refused")
        outputs = {"ok": True, "found": True, "pose": inputs.get("features", {}).get("nominal_pose")}
        return SkillOutcome(True, outputs, None if self.clock == "wall" else 2.5)

    def set_interrupt(self, check):
        self.hooks.append(check)

    def summary(self):
        return {"parts": [], "robot_connections": [{"ended": "closed"}]}


def test_a_backend_without_a_handler_runs_through_the_same_loop(library, recipe):
    backend = Elsewhere(fail_at=3)
    report = run_recipe(recipe, library, backend)
    assert backend.ran == [1, 2, 3]
    assert [s.status for s in report.skills] == [SkillStatus.SUCCEEDED] * 2 + [SkillStatus.FAILED] + [
        SkillStatus.SKIPPED
    ] * 3
    assert report.skills[2].message == "the robot refused" and report.skills[0].seconds == 2.5


def test_on_a_wall_clock_a_skill_without_cell_seconds_reports_its_wall_time(library, recipe):
    report = run_recipe(recipe, library, Elsewhere(clock="wall"))
    assert all(s.seconds == s.wall_seconds for s in report.skills)


def test_the_interrupt_hook_is_set_for_the_skill_and_removed_after(library, recipe):
    backend = Elsewhere()
    check = lambda: None  # noqa: E731
    skill = recipe.ordered()[0]
    report = run_skill(library, skill, backend, dict(skill.parameters), interrupt=check)
    assert report.status is SkillStatus.SUCCEEDED and backend.hooks == [check, None]


def test_a_halt_from_the_interrupt_fails_the_skill_in_process(library, recipe):
    def halt():
        raise DeviceError("halted by the operator")

    class Halting(DryBackend):
        def run_skill(self, library, skill, inputs, seed=0, max_steps=0):
            self.interrupt()
            return super().run_skill(library, skill, inputs, seed, max_steps)

        def set_interrupt(self, check):
            self.interrupt = check

    skill = recipe.ordered()[0]
    report = run_skill(library, skill, Halting(), dict(skill.parameters), interrupt=halt)
    assert report.status is SkillStatus.FAILED and report.message == "halted by the operator"


def test_the_route_is_chosen_in_one_place():
    assert route_kind("dry") == "dry" and route_kind("c.yaml") == "sim" and route_kind("tcp://h:1") == "tcp"
    assert route_kind("c.yaml", {"via_controller": True}) == "controller"
    assert route_kind("c.yaml", {"controller": "krl"}) == "robotprogram"
    assert route_kind("tcp://h:1", {"via_controller": True}) == "tcp"
    with pytest.raises(InputError, match="needs --cell CELL.yaml"):
        route_kind("dry", {"controller": "rapid"})


class LostRobot(Elsewhere):
    """The robot program stopped on its own error: the PC saw only the connection close."""

    def run_skill(self, library, skill, inputs, seed=0, max_steps=0):
        if skill.order == 2:
            raise DeviceError("robot closed the connection while the PC waited for reply to place (seq 3)")
        return super().run_skill(library, skill, inputs, seed, max_steps)

    def summary(self):
        ended = "error: sel.src:243: move_lin refused before any motion: target [0.4, -0.23, 0.04] is unreachable"
        return {"parts": [], "robot_connections": [{"language": "krl", "ended": ended}]}


def test_a_robot_program_error_is_named_where_the_connection_was_lost(library, recipe, capsys):
    backend = LostRobot()
    result = finish_report(run_recipe(recipe, library, backend), backend)
    cause = "the krl program stopped: sel.src:243: move_lin refused before any motion"
    assert result["skills"][1]["message"].startswith("robot closed the connection")
    assert cause in result["skills"][1]["message"]
    assert all(cause not in (s["message"] or "") for s in result["skills"] if s["order"] != 2)
    print_report(result)
    assert cause in capsys.readouterr().out.strip().splitlines()[-1]


def test_one_report_shape_and_one_printer(library, recipe, capsys):
    backend = Elsewhere(fail_at=2)
    result = finish_report(run_recipe(recipe, library, backend), backend)
    assert result["route"] == "elsewhere" and result["robot_connections"] == [{"ended": "closed"}]
    assert result["status"] == "failed" and result["skills"][1]["message"] == "the robot refused"
    print_report(result)
    assert capsys.readouterr().out.strip() == "failed: 1/6 skill(s) succeeded, 2.50 s simulated via elsewhere"
