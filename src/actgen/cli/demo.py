"""``actgen demo``: the whole pipeline on the shipped models, cell and CAD assembly.

Each stage is an ordinary actgen command (the same contract users script against), run in this
process; the demo stops at the first stage that fails and says which.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from actgen.errors import InputError

ROOT = Path(__file__).resolve().parents[3]


@dataclass(frozen=True)
class Stage:
    """One step of the pipeline: an actgen command line, or a function for the summary tables."""

    title: str
    argv: tuple[str, ...] = ()
    call: Callable[[], int] | None = None

    def describe(self) -> str:
        return "actgen " + " ".join(_short(a) for a in self.argv) if self.argv else "(in process)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--models", type=Path, default=ROOT / "activity_models", help="the model library (default: the shipped one)")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "demo", help="where pictures, code and reports go")
    parser.add_argument("--quick", action="store_true", help="skip the robot-code interpreter runs")


def stages(models: Path, out: Path, quick: bool) -> list[Stage]:
    """The pipeline, in order; each stage names the files it writes under ``out``."""
    cells = models / "cells" / "iiwa_cell.yaml"
    cad = models / "cad"
    recipe = out / "assembly_recipe.json"
    session = cad / "assembly.session.yaml"
    annotated = out / "assembly_annotated.step"
    result = [
        Stage("Validate the model library", ("validate", str(models))),
        Stage("Verify fork/join synchronisation of every activity", ("verify", str(models))),
        Stage(
            "Simulate the assembly task (timed token flow) and draw its Gantt chart",
            ("simulate", str(models), "--activity", "assembly", "--sample-inputs", "--devices", "nominal", "--gantt", str(out / "assembly_gantt.svg")),
        ),
        Stage("Draw the skills with their swimlanes", ("diagram", str(models), "--all", "--layer", "skill", "--out", str(out / "diagrams"))),
        Stage("Generate Python, KRL, URScript and RAPID", ("generate", str(models), "--target", "all", "--cell", str(cells), "--out", str(out / "generated"))),
        Stage("List the CAD assembly's parts", ("cad", "parts", str(cad / "assembly.step"))),
        Stage(
            "Annotate the task's skill sequence into the STEP file (AP242 metadata and dimension comments)",
            (
                "cad", "annotate", str(cad / "assembly.step"), "--task", str(models / "tasks" / "assembly.yaml"),
                "--session", str(session), "--style", "both", "--out", str(annotated),
            ),
        ),
        Stage("Read the skill annotations back", ("cad", "skills", str(annotated))),
        Stage("Draw the assembly with selected vertices, poses and features", ("cad", "view", str(annotated), "--session", str(session), "--out", str(out / "cad_view.png"))),
        Stage(
            "Derive the control recipe from the annotated CAD geometry",
            ("recipe", "make", "--step", str(annotated), "--session", str(session), "--out", str(recipe)),
        ),
        Stage("Validate the recipe against the library", ("recipe", "validate", str(recipe), "--library", str(models))),
        Stage(
            "Run the recipe in the pybullet cell: generated Python task controller <-> virtual robot controller over TCP",
            ("run", str(recipe), "--cell", str(cells), "--library", str(models), "--via-controller", "--generated", str(out / "generated"), "--record", str(out / "run_virtual"),
             "--html", str(out / "run_report.html")),
        ),
    ]
    if not quick:
        result.append(
            Stage(
                "Run the recipe once per generated robot program (KRL, URScript, RAPID) in actgen's interpreters",
                call=lambda: compare_robot_programs(models, cells, recipe, out / "run_programs"),
            )
        )
    return result


def compare_robot_programs(models: Path, cell: Path, recipe_path: Path, record: Path) -> int:
    """The three interpreted skill selectors beside the virtual controller, as one table."""
    from actgen.library import Library
    from actgen.recipe import load_recipe
    from actgen.robotcode.session import compare_controllers

    library = Library.load(models)
    library.raise_for_errors()
    recipe = load_recipe(str(recipe_path), library).raise_for_errors()
    rows = compare_controllers(recipe, library, str(cell), [str(models)], record=record)
    reference = rows[0]
    print(f"    {'robot side':<10} {'status':<10} {'skills ok':>9} {'max pos err':>12} {'max rot err':>12} {'sim s':>7} {'wall s':>7}  same as virtual")
    for row in rows:
        parts = row["parts"] or []
        position = max((p["position_error_mm"] for p in parts if p["position_error_mm"] is not None), default=float("nan"))
        rotation = max((p["orientation_error_deg"] for p in parts if p["orientation_error_deg"] is not None), default=float("nan"))
        done = sum(status == "succeeded" for _, status in row["skills"])
        same = "-" if row is reference else ("yes" if _same_run(reference, row) else "NO")
        print(
            f"    {row['controller']:<10} {row['status']:<10} {done:>5}/{len(row['skills']):<3} {position:>9.3f} mm"
            f" {rotation:>8.3f} deg {row['sim_seconds'] or 0:>7.1f} {row['wall_seconds'] or 0:>7.2f}  {same}"
        )
    return 0 if all(r["status"] == "succeeded" and (r is reference or _same_run(reference, r)) for r in rows) else 1


def _same_run(reference: dict, row: dict, tolerance_mm: float = 1.0) -> bool:
    """Same skills with the same statuses, and every part within 1 mm of the reference run."""
    if row["skills"] != reference["skills"]:
        return False
    poses, ref_poses = row.get("final_part_poses") or {}, reference.get("final_part_poses") or {}
    for part, pose in ref_poses.items():
        other = poses.get(part)
        if other is None:
            return False
        if max(abs(a - b) for a, b in zip(pose["position"], other["position"])) * 1000.0 > tolerance_mm:
            return False
    return True


def run(args: argparse.Namespace) -> int:
    from actgen.cli import main as actgen_main

    if not args.models.is_dir():
        raise InputError(f"{args.models}: no such model directory")
    args.out.mkdir(parents=True, exist_ok=True)
    plan = stages(args.models, args.out, args.quick)
    started = time.perf_counter()
    for number, stage in enumerate(plan, start=1):
        _banner(f"[{number}/{len(plan)}] {stage.title}", stage.describe())
        code = _timed(stage.call or (lambda: actgen_main(list(stage.argv))))
        if code != 0:
            print(f"\ndemo stopped: stage {number} ({stage.title}) exited with {code}")
            return 1
    print(f"\ndemo complete in {time.perf_counter() - started:.1f} s; pictures, code and reports are in {args.out}")
    return 0


def _timed(step: Callable[[], int]) -> int:
    start = time.perf_counter()
    code = step()
    print(f"    ({time.perf_counter() - start:.2f} s)")
    return code


def _banner(title: str, command: str) -> None:
    print(f"\n== {title}\n   $ {command}", flush=True)


def _short(arg: str) -> str:
    try:
        return str(Path(arg).resolve().relative_to(Path.cwd()))
    except ValueError:
        return arg
