"""The shipped two-robot assembly: which robot moves which part, and the one-robot baseline.

Six parts onto the base plate of ``activity_models/cells/two_robot_cell.yaml``: the KR 6 hands
the bar from its side over to the UR5e, which places it in the middle column, and moves the three
blocks of its side (block 5, onto the bar, last); the UR5e moves the two blocks of its side. The
one-robot baseline is the UR5e alone moving all six; the variant without interlocks has the KR 6
bring block 5 first, straight down, into the UR5e placing the bar. ``task_text`` writes a task
file as ``activity_models/multirobot/*.yaml`` holds it (the test suite checks the shipped files
are what this writes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import yaml

from actgen.library import Library
from actgen.multicell import MultiCell
from actgen.multirobot.build import Job, assembly_task

TWO_ROBOT_TASK = "two_robot_assembly"
ONE_ROBOT_TASK = "one_robot_assembly"
NO_INTERLOCK_TASK = "two_robot_assembly_no_interlock"

TWO_ROBOT_JOBS: dict[str, tuple[Job, ...]] = {
    "kr6": (Job("give", "bar"), Job("move", "block_3"), Job("move", "block_4"), Job("move", "block_5")),
    "ur5e": (Job("take", "bar"), Job("move", "block_1"), Job("move", "block_2")),
}
# without interlocks, and the KR 6 bringing block 5 as soon as it has handed the bar over, straight
# down from above: its arm swings over the middle column while the UR5e is putting the bar down
# there (the run shows the contact)
NO_INTERLOCK_JOBS: dict[str, tuple[Job, ...]] = {
    "kr6": (
        Job("give", "bar"),
        Job("move", "block_5", from_above=True),
        Job("move", "block_3"),
        Job("move", "block_4"),
    ),
    "ur5e": TWO_ROBOT_JOBS["ur5e"],
}
ONE_ROBOT_JOBS: dict[str, tuple[Job, ...]] = {
    "ur5e": tuple(Job("move", p) for p in ("bar", "block_1", "block_5", "block_2", "block_3", "block_4")),
}

DOCS = {
    TWO_ROBOT_TASK: "Six parts onto the base plate by two robots: the KR 6 hands the bar over to the UR5e; "
    "request/grant/release interlocks keep the robots out of each other's zones.",
    ONE_ROBOT_TASK: "The same six parts by the UR5e alone (the baseline of the two-robot task's makespan).",
    NO_INTERLOCK_TASK: "The two-robot task without its zone interlocks, the KR 6 bringing block 5 right after the "
    "handover: actgen multirobot verify must refuse it (run anyway, the robots touch).",
}

HEADER = (
    "# Written by actgen.multirobot.shipped (python activity_models/multirobot/make_tasks.py); the test\n"
    "# suite checks this file is what the writer produces. Poses: each robot's base frame, metres,\n"
    "# quaternions (w, x, y, z). docs/multirobot.md explains the structure.\n"
)


def task_mapping(cell: MultiCell, library: Library, name: str) -> dict:
    jobs: Mapping[str, Sequence[Job]] = {ONE_ROBOT_TASK: ONE_ROBOT_JOBS, NO_INTERLOCK_TASK: NO_INTERLOCK_JOBS}.get(
        name, TWO_ROBOT_JOBS
    )
    return assembly_task(cell, library, jobs, name, DOCS[name], interlock=name == TWO_ROBOT_TASK)


def task_text(cell: MultiCell, library: Library, name: str) -> str:
    return HEADER + yaml.safe_dump(task_mapping(cell, library, name), sort_keys=False, width=160)
