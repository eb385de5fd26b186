"""The shipped task files are what the writer produces; timed simulation and the Gantt chart."""

from __future__ import annotations

from multirobot_helpers import TASKS

from actgen.multirobot.shipped import NO_INTERLOCK_TASK, ONE_ROBOT_TASK, TWO_ROBOT_TASK, task_text
from actgen.multirobot.timed import simulate_task, zone_gantt


def test_the_shipped_task_files_are_what_the_writer_produces(library, cell):
    for name in (TWO_ROBOT_TASK, ONE_ROBOT_TASK, NO_INTERLOCK_TASK):
        assert (TASKS / f"{name}.yaml").read_text(encoding="utf-8") == task_text(cell, library, name), (
            f"{name}.yaml is stale: run python activity_models/multirobot/make_tasks.py"
        )


def test_the_interlocked_task_differs_from_its_variant_only_by_the_interlock(library, cell):
    with_it, without = (library.get(n) for n in (TWO_ROBOT_TASK, NO_INTERLOCK_TASK))
    extra = {n.id for n in with_it.nodes} - {n.id for n in without.nodes}
    assert extra and all(n.kind.value in ("send", "accept") for n in with_it.nodes if n.id in extra)
    assert {n.id for n in without.nodes} <= {n.id for n in with_it.nodes}


def _overlaps(zones, name):
    rows = [z for z in zones if z.zone == name]
    return [(a, b) for a in rows for b in rows if a.lane < b.lane and a.start < b.end and b.start < a.end]


def test_timed_two_robots_overlap_but_never_inside_one_zone_at_once(library, cell):
    two = simulate_task(library, TWO_ROBOT_TASK, cell)
    one = simulate_task(library, ONE_ROBOT_TASK, cell)
    assert two.result.ok and one.result.ok
    assert two.result.makespan < 0.9 * one.result.makespan  # nominal durations (the physics run gains more)
    for zone in cell.zones:
        shared = [
            (a, b)
            for a, b in _overlaps(two.zones, zone.name)
            if {a.step.removeprefix("standing after ")[:4], b.step.removeprefix("standing after ")[:4]}
            != {"give", "take"}
        ]
        assert shared == [], zone.name
    standing = [z for z in two.zones if z.step.startswith("standing after ")]
    assert standing and all(z.end > z.start for z in standing)  # the zone rows show where a robot waits
    lanes_on_path = {p.split("/")[1].split("@")[1].split("#")[0] for p in two.result.critical_path if "@" in p}
    assert lanes_on_path == {"ur5e", "kr6"}  # the critical path crosses from one robot to the other


def test_the_gantt_chart_has_both_robot_lanes_and_the_zone_rows(library, cell, tmp_path):
    timed = simulate_task(library, TWO_ROBOT_TASK, cell)
    path = zone_gantt(timed, tmp_path / "gantt.svg")
    text = path.read_text(encoding="utf-8")
    for row in ("ur5e", "kr6", "zone middle_column", "zone handover"):
        assert row in text
