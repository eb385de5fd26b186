"""``actgen cad``: STEP assemblies for CAD-based task programming (paper, section IV.A).

    actgen cad parts FILE.step [--json]
    actgen cad annotate FILE.step --task TASK.yaml [--session S.yaml] [--target NODE=ID;ID] --out OUT.step [--style ...]
    actgen cad skills FILE.step [--json]
    actgen cad recipe FILE.step --session S.yaml --out RECIPE.json   (also: actgen recipe make S.yaml --step FILE.step)
    actgen cad view FILE.step [--session S.yaml] --out FILE.png|svg

OpenCascade is imported only inside these commands.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from typing import Any

from actgen.cli.output import print_json
from actgen.errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="cad_command", metavar="CAD_COMMAND", required=True)
    parts = sub.add_parser("parts", help="the assembly tree: ids, world poses, bounding boxes, faces")
    parts.add_argument("step", help="a STEP file with an assembly")
    parts.add_argument("--json", action="store_true", help="machine-readable output")

    annotate = sub.add_parser("annotate", help="write a task's skill sequence into the STEP file")
    annotate.add_argument("step", help="the assembly STEP file")
    annotate.add_argument("--task", required=True, help="the task model (YAML/XMI)")
    annotate.add_argument(
        "--session",
        help="session file (geometry: {step: ..., annotations: true}) whose 'targets' give each task step its parts "
        "(default: NAME.session.yaml next to NAME.step, if present)",
    )
    annotate.add_argument(
        "--target",
        action="append",
        default=[],
        metavar="NODE=ID[;ID]",
        help="target parts of one task step (overrides the session; repeatable)",
    )
    annotate.add_argument("--library", help="model library the task calls into (default: the task's ../)")
    annotate.add_argument(
        "--style",
        choices=("metadata", "dimension", "both"),
        default="metadata",
        help="AP242 part metadata (default), the paper's dimension-with-comment workaround, or both",
    )
    annotate.add_argument("--out", required=True, help="the annotated STEP file to write")
    annotate.add_argument("--json", action="store_true")

    skills = sub.add_parser("skills", help="read the skill sequence back from an annotated STEP file")
    skills.add_argument("step")
    skills.add_argument("--json", action="store_true")

    recipe = sub.add_parser(
        "recipe", help="derive the control recipe from an annotated STEP file (= recipe make --step)"
    )
    recipe.add_argument("step", help="the annotated STEP file")
    recipe.add_argument("--session", required=True, help="session file (annotations: true) with the geometry rules")
    recipe.add_argument("--out", required=True, help="the recipe JSON to write")
    recipe.add_argument("--library", help="model library (default: the session's 'library', else the task file's ../)")

    view = sub.add_parser("view", help="render the assembly with selected vertices, poses and features")
    view.add_argument("step")
    view.add_argument(
        "--session", help="session file (annotations: true): draw the poses and features its rules derive"
    )
    view.add_argument("--out", required=True, help="PNG or SVG file")


def run(args: argparse.Namespace) -> int:
    # before numpy is imported: its OpenBLAS would start a thread per core that spins about 0.1 s
    # of CPU before it sleeps (a third of numpy's import); the CAD commands multiply 3x3 and Nx3
    # arrays, far too small for threads to pay
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    return HANDLERS[args.cad_command](args)


def _parts(args: argparse.Namespace) -> int:
    from actgen.cad.assembly import read_assembly
    from actgen.cad.geometry import cad_parts
    from actgen.gcpause import paused_gc

    with paused_gc(freeze=True):  # thousands of instances live until the command ends: no cycles to find
        return _print_parts(args, cad_parts(read_assembly(args.step)))


def _print_parts(args: argparse.Namespace, parts: list[Any]) -> int:
    from actgen.cad.geometry import parts_to_json

    if args.json:  # compact: the C encoder; indenting 2,000 parts with faces costs seconds
        sys.stdout.write(json.dumps({"file": args.step, "parts": parts_to_json(parts)}) + "\n")
        return 0
    print(f"{args.step}: {len(parts)} part instance(s)")
    shown: set[tuple[str, ...]] = set()
    for part in parts:
        path = part.instance.path
        for depth in range(1, len(path)):  # the sub-assembly instances above this part, once each
            if path[:depth] not in shown:
                shown.add(path[:depth])
                print(f"{'  ' * depth}{path[depth - 1]}/")
        pose = part.pose
        low, high = part.bounding_box()
        print(
            f"{'  ' * len(path)}{part.id}  at {_vector(pose.position)} q {_vector(pose.quaternion, 4)}  "
            f"box {_vector(low)}..{_vector(high)}  {len(part.prototype.faces)} faces"
        )
    return 0


def _vector(values: Any, digits: int = 4) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]"


def _targets(args: argparse.Namespace, session: Any) -> dict[str, list[str]]:
    targets = {node: list(ids) for node, ids in (session.data.targets.items() if session else ())}
    for item in args.target:
        node, sep, ids = item.partition("=")
        if not sep or not node or not ids:
            raise InputError(f"--target {item!r}: expected NODE=ID or NODE=ID;ID")
        targets[node] = [part.strip() for part in ids.split(";")]
    return targets


def _session_next_to(step: str) -> str | None:
    """``NAME.session.yaml`` beside ``NAME.step`` (or ``NAME.annotated.step``), when there is one."""
    from pathlib import Path

    path = Path(step)
    candidate = path.with_name(path.name.split(".")[0] + ".session.yaml")
    return str(candidate) if candidate.is_file() else None


def _annotate(args: argparse.Namespace) -> int:
    from actgen.cad.annotations import plan_annotations, task_sequence
    from actgen.cad.assembly import read_assembly
    from actgen.cad.occt import write_step
    from actgen.cad.session import load_session
    from actgen.cad.stepnotes import Style, write_annotations

    session_path = args.session or _session_next_to(args.step)
    session = load_session(session_path) if session_path else None
    task_name, steps = task_sequence(args.task, args.library)
    targets = _targets(args, session)
    overridden = {item.partition("=")[0] for item in args.target}

    def where(node: str) -> str:
        if session and node in session.data.targets and node not in overridden:
            return str(session.line("targets", node))
        return "--target" if node in overridden or not session else str(session.path)

    assembly = read_assembly(args.step)
    annotations = plan_annotations(task_name, steps, targets, assembly, where)
    write_annotations(assembly, annotations, Style(args.style))
    write_step(assembly.document, args.out)
    if args.json:
        print_json(
            {"file": args.out, "task": task_name, "style": args.style, "skills": [a.to_json() for a in annotations]}
        )
    else:
        print(f"wrote {args.out}: {len(annotations)} skill annotation(s) of task {task_name!r} as {args.style}")
    return 0


def _skills(args: argparse.Namespace) -> int:
    from actgen.cad.assembly import read_assembly
    from actgen.cad.stepnotes import read_annotations

    found = read_annotations(read_assembly(args.step))
    if args.json:
        print_json({"file": args.step, "skills": [f.to_json() for f in found]})
        return 0
    if not found:
        print(f"{args.step}: no skill annotations")
    for skill in found:
        a = skill.annotation
        print(f"{a.order:3d}  {a.type:<16} {';'.join(a.targets)}  [{', '.join(sorted(skill.styles))}]")
    return 0


def make_recipe_file(step: str | None, session: str, out: str, library: str | None = None) -> int:
    """Derive, validate and write the recipe (shared with ``actgen recipe make --step``)."""
    from pathlib import Path

    from actgen.cad.recipe import make_recipe
    from actgen.cli.output import print_diagnostics
    from actgen.errors import ModelError, Severity
    from actgen.recipe.source import write_json_atomic

    if Path(out).suffix.lower() != ".json":
        raise InputError(f"--out {out!r}: a recipe is written as a .json file")
    check = make_recipe(step, session, library)
    if not check.ok:
        raise ModelError([d for d in check.diagnostics if d.severity is Severity.ERROR])
    print_diagnostics(check.warnings, show_source=False)
    write_json_atomic(out, check.recipe.to_json())
    print(f"wrote {out}: {len(check.recipe.skills)} skill(s) for task {check.recipe.task!r} from {step}")
    return 0


def _recipe(args: argparse.Namespace) -> int:
    return make_recipe_file(args.step, args.session, args.out, args.library)


def _view(args: argparse.Namespace) -> int:
    from actgen.cad.view import render

    print(f"wrote {render(args.step, args.session, args.out)}")
    return 0


HANDLERS: dict[str, Callable[[argparse.Namespace], int]] = {
    "parts": _parts,
    "annotate": _annotate,
    "skills": _skills,
    "recipe": _recipe,
    "view": _view,
}
