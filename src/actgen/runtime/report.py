"""The one report of a run, on every route: its JSON shape and its printed lines.

JSON: ``RunReport.to_json()`` (``status``, ``skills`` with ``order``, ``type``, ``status``,
``seconds``, ``wall_seconds``, ``message``) plus the backend's ``summary()`` fields (a cell with
ground truth adds ``parts``, ``sim_seconds``, ...; a controller route ``robot_connections``), the
placed parts judged against their tolerances (``actgen.runtime.outcome.conclude``), and
``route``. The printer shows each skill as it finishes and one closing line.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from actgen.runtime.backends import Backend
from actgen.runtime.interpreter import RunReport, SkillReport
from actgen.runtime.outcome import conclude

ROUTE_NAMES = {
    "dry": "the dry cell",
    "sim": "the pybullet cell",
    "controller": "the virtual robot controller",
    "tcp": "the robot controller",
}


def finish_report(report: RunReport, backend: Backend) -> dict[str, Any]:
    """The run's JSON report: the skills, the backend's fields, the placed parts' verdict."""
    result: dict[str, Any] = {**report.to_json(), **backend.summary(), "route": backend.name}
    _name_program_stop(result)
    if isinstance(result.get("parts"), list):
        conclude(result, result["parts"])
    return backend.complete(result)


def _name_program_stop(result: dict[str, Any]) -> None:
    """A robot program that stopped on an error (an unreachable target, a configuration fault)
    closes its connection, and the PC only sees that: the skill that lost its robot and the run's
    failure name the program's own error, so the cause is not left in ``robot_connections``."""
    errors = [
        f"the {c.get('language', 'robot')} program stopped: {c['ended'][len('error: ') :]}"
        for c in result.get("robot_connections") or ()
        if isinstance(c, Mapping) and str(c.get("ended", "")).startswith("error: ")
    ]
    if not errors:
        return
    for skill in result.get("skills") or ():
        if skill.get("status") == "failed" and "closed the connection" in (skill.get("message") or ""):
            skill["message"] = f"{skill['message']}: {'; '.join(errors)}"
    result.setdefault("failure", "; ".join(errors))


def skill_printer(clock: str) -> Callable[[SkillReport], None]:
    """``on_skill`` for a terminal: each skill's line as it finishes, on ``clock``'s time."""
    return lambda skill: print_skill(skill.to_json(), clock)


def print_skill(skill: Mapping[str, Any], clock: str = "simulated") -> None:
    """One line per skill, printed as it finishes (flushed: a long run shows its progress), naming
    its clock: ``seconds`` are simulated in a simulated cell and real on a real robot (``wall``)."""
    note = f"  {skill['message']}" if skill.get("message") else ""
    seconds = "       -" if skill.get("seconds") is None else f"{skill['seconds']:8.2f}"
    wall = f" ({skill['wall_seconds']:.2f} s wall)" if clock != "wall" and skill.get("wall_seconds") is not None else ""
    print(f"{skill['order']:>4}  {skill['type']:<18} {skill['status']:<10} {seconds} s {clock}{wall}{note}", flush=True)


def print_parts(parts: list[Mapping[str, Any]]) -> None:
    """The parts the recipe placed: errors against tolerance, and the skill that placed each."""
    for part in parts:
        skill, tol = part["placed_by"], part["tolerance"]
        by = f"placed by skill {skill['order']} {skill['type']}"
        if part["position_error_mm"] is None:
            print(f"      part {part['id']} ({by}): {part['note']}")
            continue
        print(
            f"      part {part['id']} ({by}): {part['position_error_mm']:.2f} mm, "
            f"{part['orientation_error_deg']:.2f} deg "
            f"from its target; tolerance {tol['position_mm']:g} mm, {tol['orientation_deg']:g} deg: {part['note']}"
        )


def print_report(result: Mapping[str, Any]) -> None:
    """The closing lines of a run: placed parts, then status, skills done, the route and its clocks."""
    print_parts(result.get("parts") or [])
    skills = result.get("skills") or []
    done = sum(s["status"] == "succeeded" for s in skills)
    counted = f"{done}/{len(skills)} skill(s) succeeded"
    if any("attempt" in s for s in skills):  # a task tree: skills counted once, attempts beside (docs/tasks.md)
        orders = {s["order"] for s in skills}
        succeeded = {s["order"] for s in skills if s["status"] == "succeeded"}
        failed = sum(s["status"] == "failed" for s in skills)
        attempts = sum(1 for s in skills if s.get("attempt"))
        counted = f"{len(succeeded)}/{len(orders)} skill(s) succeeded ({attempts} attempt(s), {failed} failed)"
    route = result.get("route", "")
    where = (
        f"the {result.get('controller')} program in its interpreter"
        if route == "robotprogram"
        else ROUTE_NAMES.get(route, route)
    )
    seconds = sum(s["seconds"] or 0.0 for s in skills)
    clock = "wall" if route == "tcp" else "simulated"
    shows_wall = clock != "wall" and result.get("wall_seconds") is not None
    wall = f", {result['wall_seconds']:.2f} s wall" if shows_wall else ""
    failure = f"; {result['failure']}" if result.get("failure") else ""
    print(f"{result['status']}: {counted}, {seconds:.2f} s {clock}{wall} via {where}{failure}")
