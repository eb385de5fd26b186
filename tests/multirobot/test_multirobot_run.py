"""The two-robot assembly in the pybullet cell: both robots' generated programs interpreted (URScript
on the UR5e, KRL on the KR 6) over two TCP links; against the one-robot run; and the variant
without the interlock, whose zone conflict verify reports, run anyway: the robots touch.

Three pybullet runs in two ``actgen`` processes (forked from the test process, ``forked_cli``, in
the background lane, tests/background.py).
"""

from __future__ import annotations

import json
import os
import sys

import pytest
from multirobot_helpers import CELL, MODELS, TASKS

import background
import forked_cli

SPEEDUP = 1.5  # issue 17; measured 1.61 in this cell (docs/multirobot.md, "Makespan")


def _run(*extra: str) -> tuple[int, dict]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    command = [
        "multirobot",
        "run",
        str(MODELS),
        str(TASKS),
        "--cell",
        str(CELL),
        "--json",
        *extra,
    ]
    done = forked_cli.run(command, timeout=600, env=env)
    assert done.stdout, done.stderr
    return done.returncode, json.loads(done.stdout)


@background.job("two_robot_run_compared")
def _compared(folder) -> tuple[int, dict, object]:
    gantt = folder / "run_gantt.svg"
    return (*_run("--task", "two_robot_assembly", "--compare", "one_robot_assembly", "--gantt", str(gantt)), gantt)


@background.job("two_robot_run_unsafe")
def _unsafe(folder) -> tuple[int, dict]:
    return _run("--task", "two_robot_assembly_no_interlock")


@pytest.fixture(scope="module")
def two_robot_run_compared(tmp_path_factory) -> tuple[int, dict, object]:
    """The two-robot run against the one-robot run, with its Gantt chart (in the background lane,
    tests/background.py)."""
    return background.result("two_robot_run_compared", tmp_path_factory)


@pytest.fixture(scope="module")
def gantt(two_robot_run_compared) -> object:
    return two_robot_run_compared[2]


@pytest.fixture(scope="module")
def compared(two_robot_run_compared) -> tuple[int, dict]:
    return two_robot_run_compared[:2]


@pytest.fixture(scope="module")
def two_robot_run_unsafe(tmp_path_factory) -> tuple[int, dict]:
    return background.result("two_robot_run_unsafe", tmp_path_factory)


@pytest.fixture(scope="module")
def unsafe(two_robot_run_unsafe) -> tuple[int, dict]:
    return two_robot_run_unsafe


def test_the_two_robot_assembly_places_every_part_with_both_programs_interpreted(compared):
    code, payload = compared
    two, one = payload["runs"]
    assert two["failure"] is None, two["failure"]
    assert code == 0 and two["status"] == "completed"
    assert {(r["robot"], r["language"]) for r in two["robots"]} == {("ur5e", "urscript"), ("kr6", "krl")}
    assert all(r["motions"] > 5 and r["fault"] is None for r in two["robots"])
    # the KR 6's controller is as strict as in its one-robot cell: every Cartesian PTP's Status checked
    assert next(r for r in two["robots"] if r["robot"] == "kr6")["configurations_checked"] > 0
    assert len(two["parts"]) == 6 and all(p["within_tolerance"] and p["position_error_mm"] < 2.0 for p in two["parts"])
    assert two["robot_contacts"] == {}
    both = {row["lane"] for row in two["steps"]}
    assert both == {"ur5e", "kr6"}
    # the robots really work at the same time on the physics clock
    ur5e = [(r["start"], r["end"]) for r in two["steps"] if r["lane"] == "ur5e"]
    kr6 = [(r["start"], r["end"]) for r in two["steps"] if r["lane"] == "kr6"]
    assert any(a < d and c < b for a, b in ur5e for c, d in kr6)


def test_the_runs_gantt_chart_shows_both_robots_and_the_zones_on_the_physics_clock(compared, gantt):
    text = gantt.read_text(encoding="utf-8")
    for row in ("ur5e", "kr6", "zone middle_column", "zone handover", "physics clock"):
        assert row in text


def test_two_robots_are_faster_than_one(compared):
    _, payload = compared
    two, one = payload["runs"]
    assert two["failure"] is None and one["failure"] is None, (two["failure"], one["failure"])
    assert one["status"] == "completed" and all(p["within_tolerance"] for p in one["parts"])
    assert {r["robot"] for r in one["robots"]} == {"ur5e"}
    assert payload["speedup"] == pytest.approx(one["makespan_s"] / two["makespan_s"], abs=1e-3)
    assert payload["speedup"] >= SPEEDUP


def test_without_the_interlock_the_robots_touch(unsafe):
    code, report = unsafe
    assert code == 1 and report["status"] == "failed", report["failure"]
    assert "kr6|ur5e" in report["robot_contacts"]
    assert report["failure"].startswith("robots kr6 and ur5e touched at")
