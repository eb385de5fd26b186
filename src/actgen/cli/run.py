"""``actgen run RECIPE --cell dry|CELL.yaml|tcp://HOST:PORT [--json]``: execute a control recipe.

The recipe is validated first (an invalid one never starts); the backend is chosen from the
``--cell`` value through ``actgen.runtime.BACKENDS``. Exit 0 when every skill succeeded, 1 when
one failed (the report says which and why), 2 on bad input.
"""

from __future__ import annotations

import argparse

from actgen.cli.output import print_diagnostics, print_json
from actgen.cli.recipe import load_library
from actgen.errors import InputError
from actgen.recipe import load_recipe
from actgen.runtime import RunReport, backend_kind, open_backend, run_recipe


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recipe", metavar="RECIPE", help="control recipe JSON file")
    parser.add_argument("--cell", required=True, metavar="CELL", help="'dry', a cell YAML file (pybullet), or tcp://HOST:PORT")
    parser.add_argument("--library", metavar="DIR", help="model tree (default: the recipe's model tree, else ./activity_models)")
    parser.add_argument("--json", action="store_true", help="print the run report as JSON")
    parser.add_argument("--seed", type=int, default=0, help="executor seed for the order of simultaneous events; a pybullet cell also seeds the parts' start poses with it")
    parser.add_argument("--record", metavar="DIR", help="pybullet cell: write camera and scene pictures, the cell trace and a Gantt chart to DIR")
    parser.add_argument("--via-controller", action="store_true", help="pybullet cell: run the generated Python task controller against the virtual robot controller over TCP")
    parser.add_argument("--controller", choices=["krl", "urscript", "rapid"], help="pybullet cell: run the generated skill selector of this language in its interpreter (actgen.robotcode) as the robot side")
    parser.add_argument("--generated", metavar="DIR", help="with --via-controller or tcp://: generated code to run (default: generate it for this run)")
    parser.add_argument("--camera", metavar="HOST:PORT", help="with tcp://: the cell service that provides the camera (vision operations)")
    parser.add_argument("--vary", action="append", default=[], metavar="SPEC", help="dry cell or cell file: draw this variation for --seed as a sweep sample does (docs/sweep.md); repeatable")
    parser.add_argument(
        "--stuck-input",
        action="append",
        default=[],
        metavar="NAME=true|false",
        help="dry cell: hold a digital input at a value (rehearse a failed grip); repeatable",
    )


def _stuck_inputs(items: list[str]) -> dict[str, bool]:
    values = {"true": True, "false": False}
    result = {}
    for item in items:
        name, _, value = item.partition("=")
        if not name or value.lower() not in values:
            raise InputError(f"--stuck-input {item!r}: expected NAME=true or NAME=false")
        result[name] = values[value.lower()]
    return result


CELL_KINDS = {"dry": "dry", "sim": "CELL.yaml (a pybullet cell)", "tcp": "tcp://HOST:PORT"}
CELL_OPTIONS = {"stuck_input": ("--stuck-input", "dry"), "record": ("--record", "sim"), "camera": ("--camera", "tcp")}


def _refuse_ignored_options(args: argparse.Namespace) -> None:
    """An option for another kind of cell would be ignored silently (no failure rehearsed, no pictures)."""
    kind = backend_kind(args.cell)
    for attribute, (option, needs) in CELL_OPTIONS.items():
        if getattr(args, attribute) and kind != needs:
            raise InputError(f"{option} works only with --cell {CELL_KINDS[needs]}, not with --cell {args.cell}")


def run(args: argparse.Namespace) -> int:
    _refuse_ignored_options(args)
    options = {"stuck_inputs": _stuck_inputs(args.stuck_input), "seed": args.seed, "record": args.record}
    library = load_library(args.library, args.recipe)
    check = load_recipe(args.recipe, library)
    recipe = check.raise_for_errors()
    if not args.json:
        print_diagnostics(check.warnings, show_source=False)
    if args.via_controller or args.controller or backend_kind(args.cell) == "tcp":
        if args.vary:
            raise InputError("--vary works with --cell dry or a cell file run in process, not with --via-controller, --controller or tcp://")
        return _run_via_controller(args, recipe, library)
    if args.vary:
        recipe = _varied(args, recipe, options)
    with open_backend(args.cell, recipe, library, options) as backend:
        report = run_recipe(recipe, library, backend, seed=args.seed or 0)
        extra = backend.summary()
    if args.json:
        print_json({**report.to_json(), **extra})
    else:
        print_report(report)
        for part in extra.get("parts", []):
            print(f"      part {part['id']}: {part['position_error_mm']} mm, {part['orientation_error_deg']} deg from its target")
    return 0 if report.succeeded else 1


def _varied(args: argparse.Namespace, recipe, options: dict):
    """A sweep sample's variation for this seed (``actgen.sweep``): sample k of a sweep is this run."""
    from actgen.cell import load_cell
    from actgen.sweep import parse_vary, prepare

    cell = load_cell(args.cell) if backend_kind(args.cell) == "sim" else None
    prepared = prepare(recipe, cell, parse_vary(args.vary), args.seed)
    options["variation"] = prepared.variation
    return prepared.recipe


def print_report(report: RunReport) -> None:
    for skill in report.skills:
        note = f"  {skill.message}" if skill.message else ""
        print(f"{skill.order:>4}  {skill.type:<18} {skill.status.value:<10} {skill.seconds:8.2f} s{note}")
    print(f"{report.status}: {sum(s.status.value == 'succeeded' for s in report.skills)}/{len(report.skills)} skill(s), {report.seconds:.2f} s")


def _run_via_controller(args: argparse.Namespace, recipe, library) -> int:
    """The deployment path: generated task controller (PC) <-TCP-> virtual robot controller (cell)."""
    from actgen.recipe import default_library_path
    from actgen.sim.virtual import find_cell, run_on_robot, run_via_controller

    models = str(args.library or default_library_path(args.recipe))
    if backend_kind(args.cell) == "tcp":
        report = run_on_robot(recipe, library, args.cell, args.generated, find_cell(models, recipe.cell), camera=args.camera)
    elif backend_kind(args.cell) != "sim":
        raise InputError("--via-controller needs --cell CELL.yaml: the virtual robot controller runs that cell")
    elif args.controller:
        from actgen.robotcode.session import run_with_program

        report = run_with_program(recipe, library, args.cell, [models], args.controller, seed=args.seed, record=args.record, generated=args.generated)
    else:
        report = run_via_controller(recipe, library, args.cell, [models], seed=args.seed, record=args.record, generated=args.generated)
    if args.json:
        print_json(report)
    else:
        for skill in report["skills"]:
            note = f"  {skill['message']}" if skill["message"] else ""
            print(f"{skill['order']:>4}  {skill['type']:<18} {skill['status']:<10} {skill['seconds']:8.2f} s wall{note}")
        for part in report.get("parts") or []:
            print(f"      part {part['id']}: {part['position_error_mm']} mm, {part['orientation_error_deg']} deg from its target")
        robot = f"the {args.controller} program in its interpreter" if args.controller else "the virtual robot controller"
        print(f"{report['status']} via {robot}: {report.get('sim_seconds')} s simulated, {report['wall_seconds']} s wall")
    return 0 if report["status"] == "succeeded" else 1
