"""What a run checks before it moves anything: the recipe, and the recipe in the cell it runs in.

``actgen run`` validates the recipe with the cell of its route (``actgen.recipe.load_recipe``
with a cell: the same checks and messages as ``actgen recipe validate --cell``): the cell file
of ``--cell CELL.yaml`` (in process, ``--via-controller``, ``--controller LANG``); for
``--cell tcp://`` and ``--cell dry`` the recipe's own cell (its ``cell`` name) from the model
tree's ``cells/`` folder, the file the generated code is configured from. A dry run whose recipe
names a cell the model tree does not have is checked without a cell, as before.
``actgen multirobot run`` has no recipe: its task's robot lanes are checked per robot
(``task_motion_findings``), each call's poses on that robot's arm.
"""

from __future__ import annotations

import re
from pathlib import Path

from actgen.cell import Cell, load_cell
from actgen.errors import Diagnostic, InputError, ModelError, Severity, SourceLocation
from actgen.library import Library
from actgen.multicell import MultiCell
from actgen.recipe.cell_checks import motion_records
from actgen.recipe.validate import RecipeCheck, load_recipe

_NAME = re.compile(r"^cell:\s*['\"]?([A-Za-z0-9_.-]+)['\"]?\s*(#.*)?$", re.MULTILINE)


def cell_file(models: str | Path, name: str) -> Path | None:
    """The cell file under ``models/cells`` whose ``cell:`` is ``name``, or None; files are read
    as text for their top-level ``cell:`` line, and only the one that matches is parsed."""
    for path in sorted(Path(models, "cells").glob("*.y*ml")):
        try:
            text = path.read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        found = _NAME.search(text)
        if found and found.group(1) == name:
            return path
    return None


def find_cell(models: str | Path, name: str) -> Cell:
    """The recipe's cell ``name`` from ``models/cells``, parsed; an input error when there is none."""
    path = cell_file(models, name)
    if path is not None:
        return load_cell(path)
    for other in sorted(Path(models, "cells").glob("*.y*ml")):  # a ``cell:`` the line search misses (flow style)
        cell = load_cell(other)
        if cell.cell == name:
            return cell
    raise InputError(
        f"no cell file for cell {name!r} in {Path(models, 'cells')} (the generated code is configured from it)"
    )


def checked_recipe(
    path: str | Path, library: Library, kind: str, cell: Cell | None, models: str | Path
) -> tuple[RecipeCheck, Cell | None]:
    """The recipe checked with the cell its run goes to, and that cell (None: dry, no cell file).
    ``kind`` is the ``--cell`` kind (``dry``, ``sim``, ``tcp``); ``cell`` the parsed cell file of a
    ``sim`` route. Errors (the cell's among them) raise ``ModelError``: exit 2, nothing moved."""
    if cell is not None or kind == "sim":
        return _refused(load_recipe(path, library, cell)), cell
    check = _refused(load_recipe(path, library))
    recipe = check.recipe
    assert recipe is not None  # _refused raised otherwise
    if kind == "tcp":
        cell = find_cell(models, recipe.cell)
    else:
        found = cell_file(models, recipe.cell)
        cell = load_cell(found) if found is not None else None
    if cell is None:
        return check, None
    return _refused(load_recipe(path, library, cell)), cell


def _refused(check: RecipeCheck) -> RecipeCheck:
    """``check`` if the recipe may run; else a ``ModelError`` with all its findings, warnings too
    (a nominal pose far from the part's start often explains a motion error)."""
    if not check.ok or check.recipe is None:
        raise ModelError(check.diagnostics)
    return check


def task_motion_findings(library: Library, task: str, cell: MultiCell) -> list[Diagnostic]:
    """The wrist check of a multi-robot task, per robot: each robot lane's calls in order, their
    resolved poses (the robot's base frame) on that robot's arm; each finding at its call's file
    and line, the element the task's node path and the argument (``task/node/inner.grip``)."""
    from actgen.multirobot.plan import read_plan  # only a multi-robot run needs it

    plan = read_plan(library, task)
    found: list[Diagnostic] = []
    for branch in plan.branches:
        entry = cell.robot_of_lane(branch.lane)
        if entry is None:
            continue
        steps = [s for s in branch.steps if s.kind == "call" and s.behavior in library.activities]
        skills = [
            {
                "order": index + 1,
                "type": step.behavior,
                "label": f"step {'/'.join(step.path)} ({step.behavior}) of robot {entry.name}",
                "parameters": dict(step.args),
            }
            for index, step in enumerate(steps)
        ]
        for parts, code, message, severity in motion_records(library, {"skills": skills}, cell.robot_cell(entry.name)):
            step = steps[int(parts[1])]
            element = f"{task}/{'/'.join(step.path)}.{'.'.join(str(p) for p in parts[3:])}"
            found.append(Diagnostic(code, message, SourceLocation(step.file, step.line), element, Severity(severity)))
    return found
