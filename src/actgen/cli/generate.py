"""``actgen generate PATH... --target python|krl|urscript|rapid|all --out DIR [--cell FILE]``.

Generates the Python task controller and the robot lane's skill selectors; prints the files
written. Bad input exits 2 and writes nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from actgen.cell import load_cell
from actgen.cli.output import print_diagnostics, print_json
from actgen.codegen.generator import TABLE_FILE, config_from_cell
from actgen.codegen.writer import read_previous_table, write_files
from actgen.errors import InputError, Severity
from actgen.gcpause import paused_gc
from actgen.languages import generate
from actgen.languages import targets as known_targets
from actgen.library import Library


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH", help="model files or directories")
    parser.add_argument(
        "--target",
        action="append",
        choices=[*known_targets(), "all"],
        required=True,
        help="target language (repeat, or 'all')",
    )
    parser.add_argument("--out", required=True, type=Path, help="output directory")
    parser.add_argument(
        "--cell", type=Path, help="cell file: deployment (which lane runs where, host, port) and I/O numbers"
    )
    parser.add_argument("--json", action="store_true", help="print a machine-readable report")


def run(args: argparse.Namespace) -> int:
    with paused_gc(freeze=True):  # load, lowering and render build long-lived objects and free few cycles
        return _generate(args)


def _generate(args: argparse.Namespace) -> int:
    targets = list(known_targets()) if "all" in args.target else args.target
    library = Library.load(args.paths)
    library.raise_for_errors()
    robots = [t for t in targets if t != "python"]
    if robots and args.cell is None:
        raise InputError(
            f"--target {', '.join(robots)} needs --cell CELL.yaml: a robot program carries the cell's tool, "
            "payload, I/O numbers and limits, and without them it would run with a zero tool"
        )
    config = config_from_cell(load_cell(args.cell) if args.cell else None)
    result = generate(library, targets, config, read_previous_table(args.out, TABLE_FILE))
    written = write_files(args.out, result.files)
    notes = [d for d in result.warnings if d.severity is Severity.NOTE]
    warnings = [d for d in result.warnings if d.severity is not Severity.NOTE]
    if args.json:
        print_json(
            {
                "written": [str(p) for p in written],
                "warnings": [d.to_json() for d in warnings],
                "notes": [d.to_json() for d in notes],
            }
        )
        return 0
    print_diagnostics(warnings, stream=sys.stderr)
    print_diagnostics(notes, stream=sys.stderr, show_source=False)
    for path in written:
        print(path)
    return 0
