"""``actgen run`` judges the outcome in the pybullet cell: placed parts against their tolerances,
the skill that placed each, exit 1 when one is off; a plate localised in the convention frame;
skill lines printed as each skill finishes; ``summary.json`` of controller runs; ``tcp://`` says
where it listens. One ``actgen`` process per scenario (forked, ``forked_cli``; the ``tcp://`` test
starts ``python -m actgen``)."""

from __future__ import annotations

import json
import math
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sim_helpers import CELL, MODELS, ROOT

import forked_cli
from actgen.runtime.report import print_report

pytestmark = pytest.mark.sim
RECIPE = MODELS / "recipes" / "assembly.json"
PLATE_YAW = [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]


def actgen(*argv: object, timeout: float = 120) -> subprocess.CompletedProcess:
    """``actgen ARGV`` in a process of its own (forked: the real entry point is the tcp:// test's)."""
    return forked_cli.run(argv, cwd=ROOT, timeout=timeout)


def off_recipe(tmp_path: Path, shift: float = 0.01, tolerances: dict | None = None) -> Path:
    """The demo recipe with block_1's place (skill 2) moved ``shift`` m along x: the block lands off target."""
    recipe = json.loads(RECIPE.read_text())
    place = next(s for s in recipe["skills"] if s["order"] == 2)
    for name in ("place", "approach", "depart"):
        place["parameters"][name]["position"][0] += shift
    if tolerances:
        recipe["tolerances"] = tolerances
    path = tmp_path / f"off_{shift}_{bool(tolerances)}.json"
    path.write_text(json.dumps(recipe, indent=2))
    return path


def test_a_recipe_that_places_a_block_off_target_fails_with_exit_1_naming_part_and_skill(tmp_path, capsys):
    done = actgen("run", off_recipe(tmp_path), "--cell", CELL, "--library", MODELS, "--json")
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6  # every skill did its job...
    assert report["status"] == "failed"  # ...but the part is not where the task wants it
    assert [p["id"] for p in report["parts"]] == ["block_1", "block_2", "block_3"]  # no base_plate, no untouched part
    block = report["parts"][0]
    assert block["within_tolerance"] is False and block["placed_by"] == {"order": 2, "type": "place"}
    assert 8.0 < block["position_error_mm"] < 12.0
    assert (
        "part block_1 (placed by skill 2, place) ended" in report["failure"]
        and "tolerance 2 mm, 2 deg" in report["failure"]
    )
    # without --json, run prints this same report with print_report (the skill-line test runs the text mode)
    print_report(report)
    text = capsys.readouterr().out
    assert re.search(r"part block_1 \(placed by skill 2 place\): \d+\.\d+ mm, .*OUTSIDE tolerance", text), text
    assert text.strip().splitlines()[-1].startswith("failed: 6/6 skill(s) succeeded")


def test_a_recipe_tolerance_accepts_the_same_placement(tmp_path):
    loose = off_recipe(tmp_path, tolerances={"block/block_1|assembly": {"position_mm": 15}})
    done = actgen("run", loose, "--cell", CELL, "--library", MODELS, "--json")
    report = json.loads(done.stdout)
    assert done.returncode == 0, report
    assert report["parts"][0]["tolerance"] == {"position_mm": 15.0, "orientation_deg": 2.0}


def test_via_controller_judges_the_same_way_and_records_summary_json(tmp_path):
    record = tmp_path / "rec"
    done = actgen(
        "run",
        off_recipe(tmp_path),
        "--cell",
        CELL,
        "--library",
        MODELS,
        "--json",
        "--via-controller",
        "--record",
        record,
    )
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    assert report["status"] == "failed" and report["parts"][0]["placed_by"]["order"] == 2
    summary = json.loads((record / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["parts"] == report["parts"]
    assert "cell_trace.json" in summary["files"] and (record / "cell_trace.json").is_file()
    assert "summary.json" in report["recorded"]


def _write_plate_cell(folder: Path, size: list[float], quaternion: list[float]) -> Path:
    """The shipped cell with one movable plate to be picked localised and placed."""
    text = CELL.read_text()
    head = text[: text.index("\nparts:")]
    plate = (
        f"  - {{id: base_plate, size: {size}, mass: 0.2, start: {{position: [0.55, -0.2, 0.015], quaternion: "
        f"{quaternion}}}, "
        f"target: {{position: [0.6, 0.30, 0.015], quaternion: {quaternion}}}}}\n"
    )
    path = folder / "cells" / "plate.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(head + "\nparts:\n" + plate)
    return path


PLATE_SESSION = """
session: actgen-session/1
task: move_plate
cell: ../cells/plate.yaml
parts:
  plate:
    vertices: [[-0.09, -0.05, -0.015], [0.09, -0.05, -0.015], [0.09, 0.05, -0.015], [-0.09, 0.05, -0.015],
               [-0.09, -0.05, 0.015], [0.09, -0.05, 0.015], [0.09, 0.05, 0.015], [-0.09, 0.05, 0.015]]
    edges: [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
    faces: {bottom: [0,3,2,1], top: [4,5,6,7], front: [0,1,5,4], right: [1,2,6,5], back: [2,3,7,6], left: [3,0,4,7]}
instances:
  plate/base_plate|assembly: {geometry: plate, cell_part: base_plate}
skills:
  - type: pick_localized
    part: plate/base_plate|assembly
    parameters:
      wait_pose: {position: [0.0, 0.55, 0.5], quaternion: [0.0, 1.0, 0.0, 0.0]}
      features:
        features:
          - {id: top_rim, kind: closed_curve, face: top}
          - {id: front_rim, kind: closed_curve, face: front}
          - {id: right_rim, kind: closed_curve, face: right}
      grip: {face: top, frame: part, offset: {rotate_deg: [180, 0, 0]}}
      approach: {relative_to: grip, offset: {translate: [0, 0, -0.08]}}
      depart: {relative_to: grip, offset: {translate: [0, 0, -0.10]}}
  - type: place
    part: plate/base_plate|assembly
    parameters:
      place: {face: top, frame: target, offset: {rotate_deg: [180, 0, 0]}}
      approach: {relative_to: place, offset: {translate: [0, 0, -0.08]}}
      depart: {relative_to: place, offset: {translate: [0, 0, -0.10]}}
"""


@pytest.fixture(scope="module")
def plate_recipe(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("plate")
    cell = _write_plate_cell(folder, [0.18, 0.10, 0.03], PLATE_YAW)  # long side along world y: turned 90 degrees
    session = folder / "sessions" / "plate.yaml"
    session.parent.mkdir()
    session.write_text(PLATE_SESSION)
    recipe = folder / "recipes" / "plate.json"
    made = actgen("recipe", "make", session, "--out", recipe, "--library", MODELS)
    assert made.returncode == 0, made.stderr
    return recipe, cell


def test_a_localised_plate_turned_90_degrees_lands_on_its_target_not_turned(plate_recipe):
    recipe, cell = plate_recipe
    done = actgen("run", recipe, "--cell", cell, "--library", MODELS, "--json", "--seed", "1")
    report = json.loads(done.stdout)
    assert done.returncode == 0, report
    (plate,) = report["parts"]
    assert plate["id"] == "base_plate" and plate["within_tolerance"] is True
    assert plate["orientation_error_deg"] < 2.0 and plate["position_error_mm"] < 2.0


def _can_session() -> str:
    """A cylinder (a 16-sided prism in the session, a true cylinder in the cell) picked localised and placed."""
    n, radius, half = 16, 0.025, 0.02
    ring = [
        [round(radius * math.cos(2 * math.pi * k / n), 10), round(radius * math.sin(2 * math.pi * k / n), 10)]
        for k in range(n)
    ]
    vertices = [[x, y, z] for z in (-half, half) for x, y in ring]
    edges = (
        [[k, (k + 1) % n] for k in range(n)]
        + [[n + k, n + (k + 1) % n] for k in range(n)]
        + [[k, n + k] for k in range(n)]
    )
    faces = {"bottom": list(range(n - 1, -1, -1)), "top": list(range(n, 2 * n))}
    faces.update({f"s{k}": [k, (k + 1) % n, n + (k + 1) % n, n + k] for k in range(n)})
    geometry = f"    vertices: {json.dumps(vertices)}\n    edges: {json.dumps(edges)}\n    faces: {json.dumps(faces)}\n"
    plate = PLATE_SESSION.replace("plate/base_plate|assembly", "can/can|assembly").replace(
        "cell_part: base_plate", "cell_part: can"
    )
    start, end = plate.index("  plate:\n"), plate.index("instances:")
    plate = plate[:start] + "  can:\n" + geometry + plate[end:]
    plate = (
        plate.replace("{geometry: plate,", "{geometry: can,")
        .replace("face: front}", "face: s0}")
        .replace("face: right}", "face: s4}")
    )
    return plate.replace("../cells/plate.yaml", "../cells/can.yaml").replace("move_plate", "move_can")


def test_a_localised_cylinder_is_placed_within_tolerance(tmp_path):
    text = CELL.read_text()
    cell = tmp_path / "cells" / "can.yaml"
    cell.parent.mkdir()
    cell.write_text(
        text[: text.index("\nparts:")]
        + "\nparts:\n  - {id: can, shape: cylinder, size: [0.05, 0.05, 0.04], mass: 0.15, "
        "start: {position: [0.5, -0.2, 0.02]}, target: {position: [0.6, 0.3, 0.02]}}\n"
    )
    session = tmp_path / "sessions" / "can.yaml"
    session.parent.mkdir()
    session.write_text(_can_session())
    recipe = tmp_path / "recipes" / "can.json"
    made = actgen("recipe", "make", session, "--out", recipe, "--library", MODELS)
    assert made.returncode == 0, made.stderr
    done = actgen("run", recipe, "--cell", cell, "--library", MODELS, "--json", "--seed", "3")
    report = json.loads(done.stdout)
    assert done.returncode == 0, report
    (can,) = report["parts"]
    assert can["id"] == "can" and can["within_tolerance"] is True and can["position_error_mm"] < 2.0


def test_a_cell_part_whose_frame_breaks_the_convention_is_refused_before_the_run(plate_recipe, tmp_path):
    """The bug: a 100x180 mm plate (x along its short side) was picked turned 90 degrees, and run
    said 'succeeded', exit 0, with the plate 89.9 degrees from its target."""
    recipe, _ = plate_recipe
    cell = _write_plate_cell(tmp_path, [0.10, 0.18, 0.03], [1.0, 0.0, 0.0, 0.0])
    done = actgen("run", recipe, "--cell", cell, "--library", MODELS, "--json")
    assert done.returncode == 2 and not done.stdout
    assert (
        "cell part base_plate: size [0.1, 0.18, 0.03] has x shorter than y" in done.stderr
        and "Traceback" not in done.stderr
    )
    via = actgen("run", recipe, "--cell", cell, "--library", MODELS, "--via-controller")
    assert via.returncode == 2 and "has x shorter than y" in via.stderr


def test_recipe_make_refuses_localised_geometry_with_x_shorter_than_y(tmp_path):
    _write_plate_cell(tmp_path, [0.10, 0.18, 0.03], [1.0, 0.0, 0.0, 0.0])
    swapped = PLATE_SESSION.replace("0.09", "0.0X").replace("0.05", "0.09").replace("0.0X", "0.05")
    session = tmp_path / "sessions" / "plate.yaml"
    session.parent.mkdir()
    session.write_text(swapped)
    done = actgen("recipe", "make", session, "--out", tmp_path / "r.json", "--library", MODELS)
    assert done.returncode == 2 and not (tmp_path / "r.json").exists()
    assert (
        "plate.yaml:19" in done.stderr and "x extent (100.0 mm) is shorter than its y extent (180.0 mm)" in done.stderr
    )


@pytest.mark.parametrize("route", ["in-process", "controller", "krl"], ids=["route0", "route1", "route2"])
def test_each_skill_line_is_printed_as_the_skill_finishes(route, streamed):
    run = streamed(route)  # the demo recipe in text mode with --record (sim_helpers.STREAMED_ROUTES)
    lines = run.lines
    assert run.returncode == 0, run.stderr
    assert [int(line.split()[0]) for line in lines[:6]] == [1, 2, 3, 4, 5, 6], lines
    assert re.match(r"\s+1\s+pick_localized\s+succeeded", lines[0])
    # streamed: every skill line arrives before the run wrote its record (when the cell closes,
    # after the last skill); printed at the end of the command, they would all arrive after it
    assert run.summary_written[:6] == [False] * 6 and (run.record / "summary.json").exists(), run.summary_written
    summary = run.summary  # every route records its judged outcome
    assert summary["status"] == "succeeded" and [p["within_tolerance"] for p in summary["parts"]] == [True] * 3


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_run_on_a_tcp_robot_says_at_once_where_it_listens_and_for_how_long():
    port = _free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "actgen", "run", str(RECIPE), "--cell", f"tcp://127.0.0.1:{port}", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    try:
        started = time.monotonic()
        line = process.stderr.readline()
        waited = time.monotonic() - started
    finally:
        process.kill()
        process.communicate()
    assert line.startswith(f"listening on 127.0.0.1:{port} for the robot controller"), line
    assert "waiting up to 60 s" in line
    assert waited < 30.0  # not after the 60 s accept timeout
