"""Verify a two-robot task with 12 parts and 3 zones (goal: < 1 s), issue 17.

The task is written by ``actgen.multirobot.build`` in the shipped two-robot cell with twelve
blocks (six per robot, from its own side) placed into the fixture's three columns, the middle
column filled by both robots, and three zones that split the cell into west, middle and east:
request/grant/release interlocks on the zones both robots' links sweep. The measured time is the
whole ``verify_task_zones``: zone occupation (the links' swept volumes, cached by content: the
cold derivation is measured on its own line), the zone search over every interleaving, the
zone_gap check, and the ordinary verification of the bound task. The reference, measured in the
same run, is the ordinary verifier alone on the same bound task.

Run: ``.venv/bin/python benchmarks/bench_multirobot.py``. CPU seconds (``time.process_time``), best of 3.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from actgen.library import Library
from actgen.multicell import MultiCell, load_multi_cell
from actgen.multirobot.bind import bind_task
from actgen.multirobot.build import Job, assembly_task
from actgen.multirobot.interlock import task_activity
from actgen.multirobot.occupancy import clear_cache, occupations
from actgen.multirobot.plan import read_plan
from actgen.verify import verify_activity
from actgen.verify.zones import verify_task_zones

ROOT = Path(__file__).resolve().parents[1]
GOAL_SECONDS = 1.0
PARTS_PER_ROBOT = 6
TASK = "twelve_part_assembly"


def twelve_part_cell() -> MultiCell:
    """The shipped cell with 12 blocks: six on each robot's side, targets in three columns."""
    cell = load_multi_cell(ROOT / "activity_models" / "cells" / "two_robot_cell.yaml")
    base = next(p for p in cell.parts if p.id == "block_1").model_dump()
    parts = [p.model_dump() for p in cell.parts if p.fixed]
    columns = {"ur5e": (-0.15, 0.0), "kr6": (0.15, 0.0)}
    for robot, sign in (("ur5e", -1.0), ("kr6", 1.0)):
        for k in range(PARTS_PER_ROBOT):
            start = (sign * (0.12 + 0.1 * (k % 2)), -0.13 - 0.08 * (k // 2), 0.015)
            column = columns[robot][0] if k % 3 else columns[robot][1]  # every third block into the middle
            target = (column, 0.16 + 0.06 * (k % 4), 0.045 + 0.03 * (k // 4))
            parts.append(
                base | {"id": f"{robot}_block_{k + 1}", "start": {"position": start}, "target": {"position": target}}
            )
    # the fixture's three columns and the air above them, the middle one down to where both robots
    # pick: where the arms can meet (the zone_gap check proves it)
    zones = [
        {"name": f"column_{name}", "min": (lo, low_y, 0.0), "max": (hi, 0.45, 0.6)}
        for name, lo, hi, low_y in (
            ("west", -0.24, -0.075, 0.1),
            ("middle", -0.075, 0.075, -0.2),
            ("east", 0.075, 0.24, 0.1),
        )
    ]
    return MultiCell.model_validate(cell.model_dump() | {"parts": parts, "zones": zones})


def task_library(cell: MultiCell) -> Library:
    models = ROOT / "activity_models"
    library = Library.load([models, models / "multirobot" / "handover.yaml"])
    library.raise_for_errors()
    jobs = {
        robot: tuple(Job("move", f"{robot}_block_{k + 1}") for k in range(PARTS_PER_ROBOT)) for robot in ("ur5e", "kr6")
    }
    task = task_activity(assembly_task(cell, library, jobs, TASK, "12 parts, 3 zones"))
    return Library.from_activities([*library.activities.values(), task])


def best_of(runs: int, func) -> tuple[float, object]:
    best, value = float("inf"), None
    for _ in range(runs):
        started = time.process_time()
        value = func()
        best = min(best, time.process_time() - started)
    return best, value


def cold_occupation(library: Library, cell: MultiCell) -> object:
    clear_cache()
    return occupations(library, read_plan(library, TASK), cell)


def cold_verify(library: Library, cell: MultiCell) -> object:
    clear_cache()
    return verify_task_zones(library, TASK, cell)


def main() -> int:
    cell = twelve_part_cell()
    library = task_library(cell)
    derive_s, found = best_of(3, lambda: cold_occupation(library, cell))
    cold_s, result = best_of(3, lambda: cold_verify(library, cell))
    warm_s, _ = best_of(3, lambda: verify_task_zones(library, TASK, cell))
    samples = sum(o.sweep.samples for o in found.values() if o.sweep is not None)  # type: ignore[union-attr]
    bound = bind_task(library, TASK, cell.lanes)
    ref_s, reference = best_of(3, lambda: verify_activity(bound, TASK))
    shared = sorted({z for row in result.occupations for z in row["zones"]})  # type: ignore[union-attr]
    print(
        f"two-robot task: {2 * PARTS_PER_ROBOT} parts, {len(cell.zones)} zones ({', '.join(shared)} entered), "
        f"{len(library.get(TASK).nodes)} task nodes"
    )
    print(
        f"  zone check + bound verify : {cold_s:6.3f} s  {result.verdict}, {result.states} zone states  "  # type: ignore[union-attr]
        f"(swept occupation derived) goal < {GOAL_SECONDS} s: {'met' if cold_s < GOAL_SECONDS else 'NOT met'}"
    )
    print(f"    of which swept occupation: {derive_s:6.3f} s  {len(found)} robot steps, {samples} sampled postures")  # type: ignore[arg-type]
    print(f"    again, occupation cached : {warm_s:6.3f} s  (cached by content: same cell, poses and zones)")
    print(
        f"  ordinary verifier alone   : {ref_s:6.3f} s  {reference.verdict}, {reference.states} states"  # type: ignore[union-attr]
        " (reference, same run)"
    )
    print(
        f"  ratio ours / reference    : {cold_s / max(ref_s, 1e-9):6.2f}x   "
        f"ratio goal / ours: {GOAL_SECONDS / cold_s:5.2f}x"
    )
    return 0 if cold_s < GOAL_SECONDS and result.sound else 1  # type: ignore[union-attr]


if __name__ == "__main__":
    sys.exit(main())
