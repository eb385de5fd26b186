"""``actgen validate PATH... [--json]``: load model files and trees and report every problem."""

from __future__ import annotations

import argparse
from collections import Counter

from actgen.cli.output import print_diagnostics, print_json
from actgen.errors import Severity
from actgen.library import Library
from actgen.verify.exhaustive import guard_warnings


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH", help="model files or directories")
    parser.add_argument("--json", action="store_true", help="print a machine-readable report")


def run(args: argparse.Namespace) -> int:
    library = Library.load(args.paths)
    if library.ok:  # guards that leave values uncovered (warnings; verify gives the details)
        library.diagnostics.extend(guard_warnings(library))
    if args.json:
        print_json(report(library))
    else:
        print_summary(library)
    return 0 if library.ok else 2


def report(library: Library) -> dict:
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
        "diagnostics": [d.to_json() for d in library.diagnostics],
    }


def print_summary(library: Library) -> None:
    layers = Counter(a.layer.value for a in library.activities.values())
    parts = ", ".join(f"{layers[name]} {name}{'s' if layers[name] != 1 else ''}" for name in ("primitive", "skill", "task") if layers[name])
    print(f"{len(library.files)} file(s), {len(library.activities)} activities ({parts or 'none'})")
    errors = sum(d.severity is Severity.ERROR for d in library.diagnostics)
    warnings = len(library.diagnostics) - errors
    print_diagnostics(library.diagnostics)
    print(f"{errors} error(s), {warnings} warning(s)" if library.diagnostics else "no problems found")
