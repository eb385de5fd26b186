"""``actgen recipe schema|validate|make``: the control recipe's JSON Schema, its validation
against the model library, and its authoring from a session file.

``recipe make SESSION.yaml --out RECIPE.json [--step FILE.step]`` takes any session file (one
schema, ``actgen.recipe.session_file``; old spellings read with a note); ``--step`` is always the
STEP file the session's geometry comes from (default: the session's own). The old
``--step F --session S`` spelling still works, with a note.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from actgen.cli.output import print_diagnostics, print_json
from actgen.errors import InputError, ModelError, Severity
from actgen.recipe import load_library, load_recipe, recipe_json_schema
from actgen.recipe.source import write_json_atomic

if TYPE_CHECKING:
    from actgen.cell import Cell
    from actgen.errors import Diagnostic
    from actgen.recipe.session_file import SessionFile


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="recipe_command", metavar="ACTION", required=True)
    schema = sub.add_parser("schema", help="print the recipe JSON Schema (or, with --session, the session file's)")
    schema.add_argument("--out", metavar="FILE", help="write the schema to FILE instead of printing it")
    schema.add_argument("--session", action="store_true", help="the session file's schema (actgen-session/2)")
    validate = sub.add_parser("validate", help="check a recipe against the model library")
    validate.add_argument("file", metavar="FILE", help="recipe JSON file")
    validate.add_argument(
        "--library", metavar="DIR", help="model tree (default: the recipe's model tree, else ./activity_models)"
    )
    validate.add_argument("--json", action="store_true", help="print a machine-readable report")
    validate.add_argument(
        "--cell",
        metavar="CELL",
        help="also check the linear motions on this cell's arm (wrist singularity, the part's start jitter)",
    )
    compile_ = sub.add_parser(
        "compile", help="compile the recipe's task tree into a task activity (YAML) for simulate, verify, diagram"
    )
    compile_.add_argument("file", metavar="FILE", help="recipe JSON file")
    compile_.add_argument("--out", required=True, metavar="TASK.yaml", help="where to write the task activity")
    compile_.add_argument("--name", metavar="NAME", help="the activity's name (default: TASK_tree)")
    compile_.add_argument("--library", metavar="DIR", help="model tree (default as for validate)")
    upgrade = sub.add_parser(
        "upgrade", help="write a session file of an older spelling as actgen-session/2 (comments are not kept)"
    )
    upgrade.add_argument(
        "session", metavar="SESSION.yaml", help="the session file (actgen-session/1 or cad_session: 1)"
    )
    upgrade.add_argument("--out", required=True, metavar="NEW.yaml", help="where to write the converted session")
    make = sub.add_parser(
        "make",
        help="derive a recipe from a session file (any geometry source: inline, OBJ, STEP, annotated STEP)",
        description="SESSION.yaml is a session file (session: actgen-session/2, docs/recipe.md; the older "
        "'session: actgen-session/1' and 'cad_session: 1' are still read). Its 'geometry' says where the "
        "geometry, and with 'annotations: true' the skill sequence, come from.",
    )
    make.add_argument("session", metavar="SESSION.yaml", nargs="?", help="the session file")
    make.add_argument("--out", required=True, metavar="RECIPE.json", help="where to write the recipe")
    make.add_argument("--library", metavar="DIR", help="model tree to validate against (default as for validate)")
    make.add_argument(
        "--step",
        metavar="FILE.step",
        help="the STEP file the session's geometry comes from (default: the session's 'geometry: {step: ...}'): "
        "the annotated assembly with 'annotations: true', else the assembly of instances marked 'step: true'",
    )
    make.add_argument(
        "--session", dest="old_session", metavar="SESSION.yaml", help=argparse.SUPPRESS
    )  # the pre-0.x spelling


def run(args: argparse.Namespace) -> int:
    return ACTIONS[args.recipe_command](args)


def _schema(args: argparse.Namespace) -> int:
    if args.session:
        from actgen.recipe.session_schema import session_json_schema

        schema = session_json_schema()
    else:
        schema = recipe_json_schema()
    if args.out:
        write_json_atomic(args.out, schema)
    else:
        print_json(schema)
    return 0


def _validate(args: argparse.Namespace) -> int:
    library = load_library(args.library, args.file)
    cell = None
    if args.cell:
        from actgen.cell import load_cell

        cell = load_cell(args.cell)
    check = load_recipe(args.file, library, cell)
    if args.json:
        print_json({"ok": check.ok, "diagnostics": [d.to_json() for d in check.diagnostics]})
    else:
        print_diagnostics(check.diagnostics, stream=sys.stdout if check.ok else sys.stderr, show_source=False)
        if check.ok:
            recipe = check.recipe
            print(
                f"{args.file}: valid recipe for task {recipe.task!r} in cell {recipe.cell!r}, "
                f"{len(recipe.skills)} skill(s){_motions_note(cell, check.diagnostics)}"
            )
    return 0 if check.ok else 2


def _motions_note(cell: Cell | None, diagnostics: list[Diagnostic]) -> str:
    """What ``--cell`` checked: the linear motions on a 6-axis arm, nothing on other arms (the
    warnings printed above say where a motion comes close)."""
    if cell is None or any(d.code.startswith("wrist-") or d.code == "unreachable-pose" for d in diagnostics):
        return ""
    from actgen.recipe.wrist_check import MARGIN_DEG, cell_configurator

    if cell_configurator(cell) is None:
        return f"; cell {cell.cell!r}: not a 6-axis arm, linear motions not checked for wrist singularities"
    return (
        f"; its linear motions keep the arm of cell {cell.cell!r} {MARGIN_DEG:g} deg or more from its wrist singularity"
    )


def _make(args: argparse.Namespace) -> int:
    from actgen.recipe.session import make_recipe
    from actgen.recipe.session_file import FORMAT, read_session

    path = _session_argument(args)
    if Path(args.out).suffix.lower() != ".json":
        raise InputError(f"--out {args.out!r}: a recipe is written as a .json file")
    session = read_session(path)
    if session.spelling != FORMAT:
        print(
            f"actgen: note: {path} is written as {session.spelling!r}; it is read as {FORMAT!r} "
            f"(docs/recipe.md, 'Sessions'; convert it with 'actgen recipe upgrade {path} --out NEW.yaml')",
            file=sys.stderr,
        )
    step = args.step or session.step()
    if session.annotated:  # skills from the STEP file's annotations (docs/cad.md)
        from actgen.cli.cad import make_recipe_file

        return make_recipe_file(str(step) if step else None, path, args.out, args.library or _own_library(session))
    library = load_library(args.library or _own_library(session), path)
    if step:
        import actgen.cad.step_reader  # noqa: F401 - registers the STEP geometry reader sessions plug in

    check = make_recipe(path, library, step=step)
    if not check.ok:
        raise ModelError([d for d in check.diagnostics if d.severity is Severity.ERROR])
    print_diagnostics(check.warnings, show_source=False)
    write_json_atomic(args.out, check.recipe.to_json())
    print(f"wrote {args.out}: {len(check.recipe.skills)} skill(s) for task {check.recipe.task!r}")
    return 0


def _own_library(session: SessionFile) -> str | None:
    """The session's own ``library:`` (relative to the session file), if it names one."""
    library = session.tree.get("library")
    return str(session.path.parent / str(library)) if library else None


def _session_argument(args: argparse.Namespace) -> str:
    """The one session file: positional, or the deprecated ``--session`` (with a note saying so)."""
    if args.session and args.old_session:
        raise InputError(
            f"recipe make: give the session file once (both {args.session} and --session {args.old_session})"
        )
    if args.old_session:
        print(
            f"actgen: note: 'recipe make --session FILE' is deprecated; write the session first: "
            f"'actgen recipe make {args.old_session} --step FILE.step --out RECIPE.json'",
            file=sys.stderr,
        )
        return args.old_session
    if not args.session:
        raise InputError(
            "recipe make needs a session file: actgen recipe make SESSION.yaml --out RECIPE.json [--step FILE.step]"
        )
    return args.session


def _upgrade(args: argparse.Namespace) -> int:
    from actgen.atomic import write_file
    from actgen.recipe.session_file import FORMAT, read_session, upgraded_text

    if Path(args.out).suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out {args.out!r}: a session is written as a .yaml file")
    out, source = Path(args.out).resolve(), Path(args.session).resolve()
    if out == source or out.parent != source.parent:  # its paths (cell, task, meshes, STEP) are relative to it
        raise InputError(f"--out {args.out!r}: write the converted session beside {args.session}, under another name")
    session = read_session(args.session)
    if session.spelling == FORMAT:
        print(f"{args.session} is already {FORMAT!r}; nothing written")
        return 0
    write_file(args.out, upgraded_text(session))
    print(f"wrote {args.out}: {args.session} ({session.spelling!r}) as {FORMAT!r}")
    return 0


def _compile(args: argparse.Namespace) -> int:
    from actgen.atomic import write_file
    from actgen.exporters.yaml import write_yaml
    from actgen.recipe.tree_compile import recipe_activities

    if Path(args.out).suffix.lower() not in (".yaml", ".yml"):
        raise InputError(f"--out {args.out!r}: the task activity is written as a .yaml file")
    library = load_library(args.library, args.file)
    recipe = load_recipe(args.file, library).raise_for_errors()
    activities = recipe_activities(recipe, library, args.name)
    write_file(args.out, write_yaml(activities))
    blocks = f" and {len(activities) - 1} block(s) it calls" if len(activities) > 1 else ""
    print(f"wrote {args.out}: task activity {activities[0].name!r}, {len(activities[0].nodes)} nodes{blocks}")
    return 0


ACTIONS = {"schema": _schema, "validate": _validate, "make": _make, "upgrade": _upgrade, "compile": _compile}
