"""``skills[].seconds`` means simulated time on every route (in-process and through the virtual
robot controller, where it was wall time), ``skills[].wall_seconds`` real time; the progress
lines name the clock."""

from __future__ import annotations

import contextlib
import io
import json

import pytest
from hostile_helpers import CELL, RECIPE

from actgen.cli import main
from actgen.cli.run import print_skill


def run_json(*extra: str) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["run", str(RECIPE), "--cell", str(CELL), "--json", *extra]) == 0
    return json.loads(out.getvalue())


def test_a_skills_seconds_are_simulated_on_both_routes(recorded_assembly_run):
    _, in_process_route = recorded_assembly_run  # `run --json` of the same recipe and cell (tests/conftest.py)
    assert in_process_route.returncode == 0, in_process_route.stderr
    local, remote = json.loads(in_process_route.stdout), run_json("--via-controller")
    assert [s["type"] for s in local["skills"]] == [s["type"] for s in remote["skills"]]
    for near, far in zip(local["skills"], remote["skills"]):
        assert far["seconds"] == pytest.approx(near["seconds"], rel=0.1, abs=0.3), (near, far)
        assert far["wall_seconds"] > 0 and near["wall_seconds"] > 0
    # the skills' simulated seconds add up to the cell's clock (nothing runs between skills)
    assert sum(s["seconds"] for s in remote["skills"]) == pytest.approx(remote["sim_seconds"], abs=0.05)
    # and they are not the wall time any more: the cell simulates much faster than real time
    assert sum(s["seconds"] for s in remote["skills"]) > 2 * sum(s["wall_seconds"] for s in remote["skills"])


def test_progress_lines_name_their_clock(capsys):
    row = {"order": 1, "type": "pick", "status": "succeeded", "seconds": 6.5, "wall_seconds": 0.25, "message": ""}
    print_skill(row)
    assert "6.50 s simulated (0.25 s wall)" in capsys.readouterr().out
    print_skill({**row, "seconds": 0.25}, "wall")  # a real robot: its time is real time
    line = capsys.readouterr().out
    assert "0.25 s wall" in line and "simulated" not in line
    print_skill({**row, "seconds": None})  # the cell could not tell its clock: no made-up figure
    assert "- s simulated (0.25 s wall)" in capsys.readouterr().out
