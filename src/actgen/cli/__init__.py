"""The ``actgen`` command line: one module per sub-command, registered here.

Each command module has ``add_arguments(parser)`` and ``run(args) -> int``. Modules are imported
only when their command runs, so ``actgen validate`` never pays for pybullet or OpenCascade.
Exit codes: 0 ok, 1 findings or failed run, 2 bad input, 3 internal failure.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from collections.abc import Sequence

from actgen import __version__
from actgen.cli.output import set_pretty
from actgen.cli.process_end import end_process
from actgen.errors import ActgenError, ModelError, printable
from actgen.loaders import cache
from actgen.loaders.limited import set_max_model_bytes

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import NoReturn

COMMANDS: dict[str, tuple[str, str]] = {
    "validate": ("actgen.cli.validate", "load models and check them (well-formedness, calls, layers)"),
    "simulate": ("actgen.cli.simulate", "run an activity as token flow with timing; Gantt chart"),
    "diagram": ("actgen.cli.diagram", "draw an activity with its swimlanes"),
    "verify": ("actgen.cli.verify", "prove fork/join synchronisation sound, with counterexamples"),
    "export": ("actgen.cli.export", "export an activity (PNML) or a recipe's task tree (BehaviorTree.CPP v4)"),
    "import": ("actgen.cli.btimport", "read a BehaviorTree.CPP v4 XML tree into a control recipe"),
    "convert": ("actgen.cli.convert", "convert models between YAML and XMI"),
    "generate": ("actgen.cli.generate", "generate Python controllers and robot skill selectors"),
    "recipe": ("actgen.cli.recipe", "control recipes: schema, validate, make"),
    "run": ("actgen.cli.run", "execute a control recipe (dry, pybullet cell, or TCP)"),
    "sweep": ("actgen.cli.sweep", "robustness sweep: success rate under drawn variation, local cores or Ray"),
    "cad": ("actgen.cli.cad", "STEP assemblies: parts, skill annotations, pictures"),
    "report": ("actgen.cli.report", "one self-contained HTML report: diagram, trace player, Gantt, findings, code"),
    "serve": ("actgen.cli.serve", "serve the skills to PLCs and MES: OPC UA Programs (serve opcua)"),
    "multirobot": (
        "actgen.cli.multirobot",
        "tasks for several robots in one cell: zone check, timed run, pybullet run",
    ),
    "demo": ("actgen.cli.demo", "the end-to-end pipeline on the shipped models and cell"),
}

EXIT_INTERNAL = 3


def build_parser(command: str | None) -> argparse.ArgumentParser:
    parser = _Parser(
        prog="actgen",
        description="UML activity models for skill-based robots: validate, simulate, verify, generate, run.",
    )
    parser.add_argument("--version", action="version", version=f"actgen {__version__}")
    add_global_options(parser, default=False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        if command is not None and name != command:  # a known command: only its parser (start-up time)
            continue
        command_parser = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            importlib.import_module(module_name).add_arguments(command_parser)
        _add_everywhere(command_parser)
    return parser


class _Formatter(argparse.HelpFormatter):
    """argparse's formatter, its width found as ``shutil.get_terminal_size`` finds it. argparse
    makes one per ``add_argument`` (to check the metavar) and imports shutil for its width, and
    with it zlib, bz2 and lzma: a tenth of a small ``validate``."""

    def __init__(self, prog: str, indent_increment: int = 2, max_help_position: int = 24, width: int | None = None):
        super().__init__(prog, indent_increment, max_help_position, width if width is not None else _columns() - 2)


def _columns() -> int:
    """The terminal's columns: ``$COLUMNS``, else the size of standard output, else 80."""
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns if columns > 0 else 80


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` with ``_Formatter``; its sub-parsers are of this class too."""

    def __init__(self, *args: object, **options: object) -> None:
        options.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **options)


def add_global_options(parser: argparse.ArgumentParser, default: object = argparse.SUPPRESS) -> None:
    """The options every command and sub-command takes, wherever on the line they are written.
    Below the top level their default is SUPPRESS, so a sub-parser never resets what was given."""
    parser.add_argument("--debug", action="store_true", default=default, help="show tracebacks on errors")
    parser.add_argument(
        "--max-bytes",
        type=_size,
        metavar="SIZE",
        default=None if default is False else default,
        help="largest model file read, e.g. 32M (default 8M, or ACTGEN_MAX_BYTES)",
    )
    parser.add_argument("--pretty", action="store_true", default=default, help="indent JSON output (default: compact)")
    parser.add_argument(
        "--no-cache",
        action="store_true",
        default=default,
        help="load and check every model file afresh (default: a user cache of loaded files and of validate's checks, "
        "see ACTGEN_CACHE_DIR)",
    )


def _size(text: str) -> int:
    from actgen.loaders.limited import LimitSettingError, parse_size

    try:
        return parse_size(text)
    except LimitSettingError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _add_everywhere(parser: argparse.ArgumentParser) -> None:
    """Global options on ``parser`` and on each of its sub-commands (``recipe make``, ``cad view``)."""
    add_global_options(parser)
    for action in parser._actions:  # noqa: SLF001 - argparse lists sub-parsers only here
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            for child in dict.fromkeys(action.choices.values()):
                _add_everywhere(child)


def _command_of(argv: Sequence[str]) -> str | None:
    return next((a for a in argv if not a.startswith("-")), None)


def entry() -> NoReturn:
    """The ``actgen`` console script and ``python -m actgen``: ``main`` on the process's
    arguments, then the process ends (``process_end``: quickly where nothing is left to do)."""
    end_process(main(), _command_of(sys.argv[1:]))


def main(argv: Sequence[str] | None = None) -> int:
    previous = _terminate_cleanly()
    try:
        return _main(argv)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _main(argv: Sequence[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = _command_of(argv)
    debug = "--debug" in argv
    try:
        parser = build_parser(command if command in COMMANDS else None)
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        module = importlib.import_module(COMMANDS[args.command][0])
        set_max_model_bytes(args.max_bytes)
        set_pretty(args.pretty)
        cache.set_enabled(not args.no_cache)
        cache.STATS.clear()
        code = int(module.run(args) or 0)
        if debug and (cache.STATS or cache.cache_dir() is None):
            print(cache.describe(), file=sys.stderr)
        return code
    except ModelError as exc:
        from actgen.cli.output import print_diagnostics

        print_diagnostics(exc.diagnostics, stream=sys.stderr)
        return exc.exit_code
    except ActgenError as exc:
        if debug:
            _print_traceback()
        print(printable(f"actgen: error: {exc}"), file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("actgen: interrupted", file=sys.stderr)
        _forget_unhandled_interrupt()
        return 130
    except Terminated:
        print("actgen: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:
        return 0
    except OSError as exc:
        if exc.filename is None:  # a socket or device failure, not a path the user gave
            return _internal_error(exc, debug)
        if debug:
            _print_traceback()
        # a rename reports the temp file first and the user's target second
        path = exc.filename2 if exc.filename2 is not None else exc.filename
        print(f"actgen: error: {path}: {exc.strerror or exc} (cannot read or write this path)", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - the last line of defence: no traceback for users
        return _internal_error(exc, debug)
    finally:
        set_max_model_bytes(None)  # in-process callers (tests, demo) run the next command with the defaults
        set_pretty(False)
        cache.set_enabled(True)


class Terminated(BaseException):
    """SIGTERM, raised where Python is, so ``finally`` blocks stop child processes and remove
    temporary folders (the default action killed the process with both left behind)."""


def _terminate_cleanly() -> object:
    """Turn SIGTERM into ``Terminated``; returns the handler it replaced (None off the main thread,
    where ``signal.signal`` refuses: no import of threading to ask first)."""

    def handler(signum: int, frame: object) -> None:  # noqa: ARG001 - the signal handler's signature
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a second SIGTERM ends it the hard way
        raise Terminated()

    try:
        return signal.signal(signal.SIGTERM, handler)
    except ValueError:  # "signal only works in main thread of the main interpreter"
        return None


def _forget_unhandled_interrupt() -> None:
    """Exit 130 after a Ctrl-C that landed in code run from a string (a dataclass's generated
    ``__init__``, a NamedTuple's ``__new__``: most imports make some). CPython 3.11 then marks the
    interrupt "unhandled" although it was caught here, and ``python -m actgen`` died of SIGINT at
    exit (returncode -2) instead; running a string of its own clears that mark (nothing else does)."""
    exec("")  # a constant: no model text, nothing to run


def _print_traceback() -> None:
    """``--debug``'s traceback; traceback (with linecache, tokenize, textwrap) imported only then."""
    import traceback

    traceback.print_exc()


def _internal_error(exc: Exception, debug: bool) -> int:
    if debug:
        _print_traceback()
    print(f"actgen: internal error: {type(exc).__name__}: {exc} (run with --debug for details)", file=sys.stderr)
    return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
