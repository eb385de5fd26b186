"""The ``robotprogram`` route: a generated robot program in its interpreter as the robot side.

The PC side is the generated Python task controller (as on the ``controller`` route); the robot
side is ``actgen.runtime.processes.program``: the pybullet cell with the skill selector generated
for ``language`` running in its interpreter. The program is generated for this run with the PC's
port, so what runs is exactly what would be deployed. ``compare_controllers`` runs one recipe on
every robot side for the comparison table of ``actgen demo``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from actgen.catalogue.operations import CELL_DEVICE_OPS
from actgen.cell import Cell, as_cell, load_cell
from actgen.codegen.generator import config_from_cell
from actgen.errors import InputError
from actgen.languages import generate
from actgen.library import Library
from actgen.recipe.model import Recipe
from actgen.runtime.backends import BackendRequest
from actgen.runtime.backends.controller import CellProcessRoute, run_via_controller

PROGRAM_SUFFIX = {"krl": ".src", "urscript": ".script", "rapid": ".mod"}
DEVICE_OPS = CELL_DEVICE_OPS  # motions and gripper operations, for the comparison table


def write_program(library: Library, cell: Cell | str | Path, language: str, port: int, folder: Path) -> Path:
    """Generate the skill selector for ``language`` talking to ``127.0.0.1:port``; return its main file."""
    if language not in PROGRAM_SUFFIX:
        raise InputError(f"unknown controller {language!r} (known: {', '.join(PROGRAM_SUFFIX)})")
    config = config_from_cell(as_cell(cell))
    config.robot_language, config.host, config.port = language, "127.0.0.1", port
    files = generate(library, [language], config).files
    for name, text in files.items():
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
    found = sorted(p for p in folder.rglob(f"*{PROGRAM_SUFFIX[language]}") if p.is_file())
    if not found:
        raise InputError(f"the {language} generator wrote no {PROGRAM_SUFFIX[language]} file")
    return found[0]


def deployed_program(generated: str | Path, language: str) -> Path:
    """The ``language`` skill selector in a folder written by ``actgen generate``."""
    found = sorted(p for p in (Path(generated) / language).glob(f"*{PROGRAM_SUFFIX[language]}") if p.is_file())
    if not found:
        raise InputError(
            f"{generated}: no {language}/*{PROGRAM_SUFFIX[language]} (run actgen generate --target {language})"
        )
    return found[0]


class ProgramRoute(CellProcessRoute):
    """The ``robotprogram`` route: the PC side of ``controller``; the robot side a cell process
    running the ``language`` skill selector in its interpreter (``actgen.runtime.processes.program``).

    Without ``generated`` both sides are generated for this run (the program with the PC's port);
    with it, that folder's task controller and program run as deployed, the PC listening on the
    port the cell file gives the robot lane. A program the interpreter refuses raises InputError
    with its file:line problems; nothing moves."""

    name = "robotprogram"
    process_module = "actgen.runtime.processes.program"

    def __init__(self, request: BackendRequest, cell: Cell):
        self.language = str(request.options["controller"])
        if self.language not in PROGRAM_SUFFIX:
            raise InputError(f"unknown controller {self.language!r} (known: {', '.join(PROGRAM_SUFFIX)})")
        generated = request.options.get("generated")
        if generated:
            from actgen.languages import load_program

            load_program(deployed_program(generated, self.language), self.language)  # refused before any port is opened
        super().__init__(request, cell)

    def _robot_name(self) -> str:
        return self.language

    def _port(self, cell: Cell) -> int:
        return config_from_cell(cell).port if self.generated else 0

    def _robot_side(self, request: BackendRequest) -> tuple[str, Callable[[int], list[str]]]:
        def options(port: int) -> list[str]:
            self.program = (
                deployed_program(self.generated, self.language)
                if self.generated
                else write_program(self.library, self.cell, self.language, port, self.scratch / "robot")
            )
            return ["--program", str(self.program), "--language", self.language]

        return self.language, options

    def summary(self) -> dict[str, Any]:
        return {
            **super().summary(),
            "code": f"{self.language} program {self.program.name} in the interpreter; {self.note}",
            "controller": self.language,
        }


def open_program_backend(request: BackendRequest) -> ProgramRoute:
    return ProgramRoute(request, request.cell or load_cell(request.spec))


def run_with_program(
    recipe: Recipe,
    library: Library,
    cell_path: str,
    library_paths: list[str],
    language: str,
    seed: int | None = None,
    record: str | None = None,
    generated: str | None = None,
    on_skill: Callable[[Mapping[str, Any]], None] | None = None,
    cell: Cell | None = None,
) -> dict[str, Any]:
    """Run ``recipe`` on the ``robotprogram`` route through the ``language`` program; the run report
    (``actgen.runtime.report``: the virtual controller run's shape plus ``controller``)."""
    from actgen.runtime.route import run_route

    options = {
        "controller": language,
        "library_paths": library_paths,
        "seed": seed,
        "record": record,
        "generated": generated,
    }
    return run_route(cell_path, recipe, library, options, on_skill=on_skill, cell=cell)


# Each language's own vendor's robot: cell files beside the given one (docs/robotcode.md).
OWN_ROBOT_CELLS = {"krl": "kr6_cell.yaml", "urscript": "ur5e_cell.yaml", "rapid": "irb1200_cell.yaml"}


def own_robot_cells(cell_path: str | Path) -> dict[str, str]:
    """Language -> the cell file of its own vendor's robot in ``cell_path``'s folder (those present)."""
    folder = Path(cell_path).parent
    return {lang: str(folder / name) for lang, name in OWN_ROBOT_CELLS.items() if (folder / name).is_file()}


def compare_controllers(
    recipe: Recipe,
    library: Library,
    cell_path: str,
    library_paths: list[str],
    languages: tuple[str, ...] = tuple(PROGRAM_SUFFIX),
    seed: int | None = 0,
    record: str | Path | None = None,
    cells: dict[str, str] | None = None,
) -> list[dict[str, Any]]:
    """The recipe once through the virtual controller, then once per language through its
    interpreted program: one row each (``controller``, ``cell``, ``status``, ``skills``, ``parts``,
    ``sim_seconds``, ``wall_seconds``, ``device_ops``: the cell's motions and gripper operations).
    ``cells`` gives a language its own cell (its own robot; default ``cell_path``). With ``record``
    each run writes its pictures and cell trace to ``record/<controller>``. Every row has the
    ``final_part_poses`` of its run's report (no record needed to compare where the parts ended)."""

    def folder(name: str) -> str | None:
        return None if record is None else str(Path(record) / name)

    cell_of = {language: (cells or {}).get(language, cell_path) for language in languages}
    parsed = {path: load_cell(path) for path in {cell_path, *cell_of.values()}}  # each cell file once
    reports = [
        (
            "virtual",
            cell_path,
            run_via_controller(
                recipe, library, cell_path, library_paths, seed=seed, record=folder("virtual"), cell=parsed[cell_path]
            ),
        )
    ]
    reports += [
        (
            language,
            cell_of[language],
            run_with_program(
                recipe,
                library,
                cell_of[language],
                library_paths,
                language,
                seed=seed,
                record=folder(language),
                cell=parsed[cell_of[language]],
            ),
        )
        for language in languages
    ]
    return [dict(_row(name, report), cell=parsed[cell].cell) for name, cell, report in reports]


def _row(controller: str, report: dict[str, Any]) -> dict[str, Any]:
    return {
        "controller": controller,
        "status": report["status"],
        "skills": [(s["type"], s["status"]) for s in report["skills"]],
        "parts": report.get("parts"),
        "sim_seconds": report.get("sim_seconds"),
        "wall_seconds": report.get("wall_seconds"),
        "device_ops": [(op["op"], op["moved"]) for op in report.get("cell_operations") or () if op["op"] in DEVICE_OPS],
        "robot_connections": report.get("robot_connections"),
        "final_part_poses": report.get("final_part_poses"),
    }
