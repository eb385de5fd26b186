"""``actgen run RECIPE --cell dry|CELL.yaml|tcp://HOST:PORT [--json]``: execute a control recipe.

The recipe is validated first, in the cell its route goes to (``actgen.runtime.early``: what
``recipe validate --cell`` reports; an invalid one never starts, exit 2); the backend is chosen from the
``--cell`` value (and ``--via-controller`` / ``--controller``) by ``actgen.runtime.route_kind``,
and the run is one call (``actgen.runtime.route.run_route``). Each skill's line is printed as it finishes;
then the parts the recipe placed, against their tolerances. Exit 0 when every skill succeeded
and every placed part is within its tolerance, 1 otherwise (the report says which skill, which
part and why), 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from actgen.cell import load_cell
from actgen.cli.output import print_diagnostics, print_json
from actgen.cli.recipe import load_library
from actgen.cli.report import add_html_option, check_html_option, pictures_of, write_html_option
from actgen.errors import InputError
from actgen.recipe import default_library_path
from actgen.runtime import backend_kind
from actgen.runtime.early import checked_recipe
from actgen.runtime.faults import parse_fault
from actgen.runtime.report import print_report, print_skill
from actgen.runtime.route import run_route


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recipe", metavar="RECIPE", help="control recipe JSON file")
    parser.add_argument(
        "--cell", required=True, metavar="CELL", help="'dry', a cell YAML file (pybullet), or tcp://HOST:PORT"
    )
    parser.add_argument(
        "--library", metavar="DIR", help="model tree (default: the recipe's model tree, else ./activity_models)"
    )
    parser.add_argument("--json", action="store_true", help="print the run report as JSON")
    parser.add_argument(
        "--seed",
        type=_seed,
        default=0,
        help="executor seed for the order of simultaneous events; a pybullet cell also seeds the parts' start poses "
        "with it",
    )
    parser.add_argument(
        "--record",
        metavar="DIR",
        help="pybullet cell: write camera and scene pictures, the cell trace and a Gantt chart to DIR",
    )
    parser.add_argument(
        "--via-controller",
        action="store_true",
        help="pybullet cell: run the generated Python task controller against the virtual robot controller over TCP",
    )
    parser.add_argument(
        "--controller",
        choices=["krl", "urscript", "rapid"],
        help="pybullet cell: run the generated skill selector of this language in its interpreter (actgen.robotcode) "
        "as the robot side",
    )
    parser.add_argument(
        "--generated",
        metavar="DIR",
        help="with --via-controller or tcp://: generated code to run (default: generate it for this run)",
    )
    parser.add_argument(
        "--camera",
        metavar="HOST:PORT",
        help="with tcp://: the cell service that provides the camera (vision operations)",
    )
    parser.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="SPEC",
        help="dry cell or cell file: draw this variation for --seed as a sweep sample does (docs/sweep.md); repeatable",
    )
    parser.add_argument(
        "--stuck-input",
        action="append",
        default=[],
        metavar="NAME=true|false",
        help="dry cell: hold a digital input at a value (rehearse a failed grip); repeatable",
    )
    parser.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="SKILL:KIND[:TIMES]",
        help="dry cell or cell file in process: inject a fault into the first TIMES attempts of skill SKILL; KIND is "
        "grip_miss, localization_failure, device_error or timeout (docs/tasks.md); repeatable",
    )
    add_html_option(parser)


def _html(args: argparse.Namespace, library, result: dict) -> None:
    """The ``--html`` report of a run: its results, the skills it ran, the pictures it recorded."""
    names = list(dict.fromkeys(s["type"] for s in result.get("skills", []) if s.get("type") in library.activities))
    write_html_option(
        args, library, names, run=result, simulate=False, pictures=pictures_of(args.record) if args.record else []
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
    check_html_option(args)
    library = load_library(args.library, args.recipe)
    kind = backend_kind(args.cell)
    models = args.library or default_library_path(args.recipe)
    cell = load_cell(args.cell) if kind == "sim" else None  # parsed once, passed to the route
    # what the cell would refuse is refused here, as by 'recipe validate --cell' (docs/runtime.md)
    check, checked_in = checked_recipe(args.recipe, library, kind, cell, models)
    recipe = check.recipe
    if kind == "tcp":
        cell = checked_in  # the recipe's cell file, found once: it also configures the generated code
    if not args.json:
        print_diagnostics(check.warnings, show_source=False)
    options = {
        "stuck_inputs": _stuck_inputs(args.stuck_input),
        "seed": args.seed,
        "record": args.record,
        "via_controller": args.via_controller,
        "controller": args.controller,
        "generated": args.generated,
        "camera": args.camera,
        "library_paths": [str(models)],
        "notify": _notice,
        "skill_faults": [parse_fault(text) for text in args.fault],
    }
    if args.vary:
        if args.via_controller or args.controller or kind == "tcp":
            raise InputError(
                "--vary works with --cell dry or a cell file run in process, not with --via-controller, --controller or tcp://"
            )
        recipe = _varied(args, recipe, cell, options)
    clock = "wall" if kind == "tcp" else "simulated"  # a real robot's time is real time
    result = run_route(
        args.cell,
        recipe,
        library,
        options,
        cell=cell,
        on_skill=None if args.json else lambda skill: print_skill(skill, clock),
    )
    _html(args, library, result)
    if args.json:
        print_json(result)
    else:
        print_report(result)
    return 0 if result["status"] == "succeeded" else 1


def _varied(args: argparse.Namespace, recipe, cell, options: dict):
    """A sweep sample's variation for this seed (``actgen.sweep``): sample k of a sweep is this run."""
    from actgen.sweep import parse_vary, prepare

    prepared = prepare(recipe, cell, parse_vary(args.vary), args.seed)
    options["variation"] = prepared.variation
    return prepared.recipe


def _notice(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _seed(text: str) -> int:
    """A seed is 0 .. 2**32 - 1 (numpy's generators refuse negative ones): argparse says so, exit 2."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if not 0 <= value < 2**32:
        raise argparse.ArgumentTypeError(f"a seed is 0 .. {2**32 - 1}, got {value}")
    return value
