"""``actgen validate PATH... [--cell FILE] [--json]``: load models and report every problem.

Besides loading (syntax, well-formedness, calls, layers) it checks the catalogue of rules that
later stages enforce (``actgen.catalogue``): where each device operation may run, argument
types, units and the ranges the robot side accepts, I/O names, what can cross the robot
protocol, and what the code generator would refuse; with ``--cell`` against that cell's
deployment, I/O table and limits (as ``generate --cell`` would), else against the defaults.

Each check imports its own code when it runs (the verifier, the catalogue, the generator and its
backends, pydantic only for ``--cell``); a second run on unchanged files takes their result from
the user cache (``verdicts``), so it imports none of them (issue 21: < 120 ms of one small file).
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

from actgen.cli import verdicts
from actgen.cli.output import print_diagnostics, print_json
from actgen.errors import Diagnostic, Severity, has_errors
from actgen.gcpause import paused_gc
from actgen.library import Library

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH", help="model files or directories")
    parser.add_argument(
        "--cell", type=Path, help="cell file whose deployment, I/O names and limits the models must fit"
    )
    parser.add_argument("--json", action="store_true", help="print a machine-readable report")


def run(args: argparse.Namespace) -> int:
    with paused_gc(freeze=True):  # one pause for load, checks and report (each builds many long-lived objects)
        return _validate(args)


def _validate(args: argparse.Namespace) -> int:
    library = Library.load(args.paths)
    diagnostics = [*library.diagnostics, *checks(library, args.cell)]
    if args.json:
        print_json(report(library, diagnostics))
    else:
        print_summary(library, diagnostics)
    return 2 if has_errors(diagnostics) else 0


def checks(library: Library, cell: Path | None) -> list[Diagnostic]:
    """What the stages after loading would find; for a library that loaded (and no cell), kept in
    the user cache under a key of the models' bytes and the checking code (``verdicts``)."""
    key = verdicts.key(library) if library.ok and cell is None else None
    found = verdicts.read(key) if key else None
    if found is None:
        found = guard_warnings(library) + deployment_checks(library, cell)
        if key:
            verdicts.write(key, found)
    return found


def guard_warnings(library: Library) -> list[Diagnostic]:
    """Guards that leave values uncovered (warnings; verify gives the details)."""
    if not library.ok:
        return []
    from actgen.verify.exhaustive import guard_warnings as uncovered

    return uncovered(library)


def deployment_checks(library: Library, cell: Path | None) -> list[Diagnostic]:
    """The catalogue's rules and the generator's refusals; skipped for files that did not load."""
    from actgen.catalogue.constraints import check
    from actgen.codegen.generator import config_from_cell, deployment
    from actgen.languages import preflight

    config = config_from_cell(_load_cell(cell) if cell else None)
    if not library.ok:  # only the catalogue's rules, and none in files that failed to load
        return [d for d in check(library, deployment(config)) if _loaded(library, d)]
    return preflight(library, config)


def _load_cell(path: Path) -> Any:
    from actgen.cell import load_cell  # pydantic only when a cell is read

    return load_cell(path)


def _loaded(library: Library, diagnostic: Diagnostic) -> bool:
    failed = {d.location.file for d in library.diagnostics if d.severity is Severity.ERROR}
    return diagnostic.location.file not in failed


def report(library: Library, diagnostics: list[Diagnostic]) -> dict:
    return {
        "activities": [
            {
                "name": a.name,
                "layer": a.layer.value,
                "lanes": [lane.name for lane in a.lanes],
                "nodes": len(a.nodes),
                "edges": len(a.edges),
                "source": str(a.loc),
            }
            for a in library.activities.values()
        ],
        "diagnostics": [d.to_json() for d in diagnostics],
    }


def print_summary(library: Library, diagnostics: list[Diagnostic]) -> None:
    layers = Counter(a.layer.value for a in library.activities.values())
    parts = ", ".join(
        f"{layers[name]} {name}{'s' if layers[name] != 1 else ''}"
        for name in ("primitive", "skill", "task")
        if layers[name]
    )
    print(f"{len(library.files)} file(s), {len(library.activities)} activities ({parts or 'none'})")
    errors = sum(d.severity is Severity.ERROR for d in diagnostics)
    warnings = len(diagnostics) - errors
    print_diagnostics(diagnostics)
    print(f"{errors} error(s), {warnings} warning(s)" if diagnostics else "no problems found")
