"""``actgen generate PATH... --target python|krl|urscript|rapid|all --out DIR [--cell FILE]``.

Generates the Python task controller and the robot lane's skill selectors; prints the files
written. Bad input exits 2 and writes nothing.

The cell file's facts (``codegen.generator.cell_facts``: what generation reads of a validated
cell) are kept in the user cache under a key of the file's bytes and of the code that validates
it (``cli.verdicts.code_fingerprint``): a command whose cell file did not change, byte for byte,
does not import pydantic and the cell's models (a fifth of the command's work before its workers
fork, issue 21). A cell that does not validate is never kept; one that names a robot-link token is
not kept either (the token stays in the cell file only); ``--no-cache`` validates every time.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from actgen.cli import verdicts
from actgen.cli.output import print_diagnostics, print_json
from actgen.codegen.backends.base import GenerateConfig
from actgen.codegen.generator import TABLE_FILE, cell_facts, config_from_cell, config_from_facts
from actgen.codegen.writer import read_previous_table, write_files
from actgen.codestamp import blake2b
from actgen.errors import InputError, Severity
from actgen.gcpause import paused_gc
from actgen.languages import generate
from actgen.languages import targets as known_targets
from actgen.library import Library
from actgen.loaders import cache
from actgen.loaders.limited import max_model_bytes, read_limited

CELL_FORMAT = 1  # the layout of a cached cell entry (``cell_facts``)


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
    config = cell_config(args.cell) if args.cell else config_from_cell(None)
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


def cell_config(path: Path) -> GenerateConfig:
    """The generation config of the cell file at ``path``: from its cached facts when the file
    validated before under the same code, else validated now (errors with their lines) and kept."""
    data = _cell_bytes(path)
    key = _cell_key(data) if data is not None else None
    config = cache.read_entry("cell", key, CELL_FORMAT, "facts", _from_entry) if key else None
    if config is not None:
        return config
    from actgen.cell import load_cell  # pydantic and the cell's models: only when the file is validated

    facts = cell_facts(load_cell(path))
    config = config_from_facts(facts)  # a bad host or token is refused before anything is kept
    if key and not (facts["lane"] or {}).get("token") and _read_cell(path) == data:  # (unchanged while read)
        cache.write_entry("cell", key, CELL_FORMAT, "facts", facts)
    return config


def _cell_bytes(path: Path) -> bytes | None:
    """The cell file's bytes when its facts may come from the cache; None when the cache is off, the
    cell's code is already imported (a program that may have patched it, not a command line), or the
    file is not a regular file one can read within the model size limit (``load_cell`` reports it)."""
    if cache.cache_dir() is None or "actgen.cell" in sys.modules:
        return None
    return _read_cell(path)


def _read_cell(path: Path) -> bytes | None:
    try:
        return read_limited(path, max_model_bytes())  # a regular file only: never a FIFO or a device
    except OSError:  # InputLimitError included
        return None


def _cell_key(data: bytes) -> str:
    """The cache key of a cell file's bytes under this code."""
    digest = blake2b(f"{verdicts.code_fingerprint()}\0{CELL_FORMAT}\0".encode(), digest_size=20)
    digest.update(data)
    return digest.hexdigest()


def _from_entry(facts: object) -> GenerateConfig:
    """The config of a cached entry's facts; an entry of another shape raises one of the errors
    ``cache.read_entry`` takes for a damaged entry (then the file is validated afresh)."""
    if not isinstance(facts, dict) or set(facts) != _FACT_KEYS:
        raise ValueError("not the facts of a cell")
    return config_from_facts(facts)


_FACT_KEYS = {"cell", "io_outputs", "io_inputs", "limits", "tcp", "tool_mass", "part", "robot", "lane"}
