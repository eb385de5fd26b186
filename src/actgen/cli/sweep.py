"""``actgen sweep RECIPE --cell CELL --samples N [--vary SPEC]...``: a robustness sweep.

Runs the recipe N times, each sample with its own seed derived from ``--seed`` and its own draw
of the ``--vary`` specifications, on local worker processes (``--jobs``) or a Ray cluster
(``--engine ray``), and reports success with 95% Wilson intervals, part errors against tolerance,
failures by reason and skill, and the worst seeds with the ``actgen run`` command reproducing
each. Exit 0 when the sweep completed (whatever its success rate; ``--min-rate`` makes a lower
rate exit 1), 1 when samples were lost, 2 on bad input, 130 when interrupted (partial report kept).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from actgen.atomic import staged_tree
from actgen.cli.output import print_diagnostics, print_json
from actgen.errors import InputError
from actgen.recipe import default_library_path
from actgen.runtime import backend_kind
from actgen.runtime.early import checked_recipe
from actgen.sweep import Sweep, envelope, parse_vary, prepare, report
from actgen.sweep.sample import load_inputs
from actgen.sweep.stats import reason_of

DEFAULT_TOLERANCE = (2.0, 2.0)  # mm, deg: actgen.sim.report.within's defaults


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("recipe", metavar="RECIPE", help="control recipe JSON file")
    parser.add_argument(
        "--cell", required=True, metavar="CELL", help="'dry' (fault probabilities only) or a cell YAML file (pybullet)"
    )
    parser.add_argument("--samples", type=int, required=True, metavar="N", help="number of samples")
    parser.add_argument("--seed", type=int, default=0, help="base seed; sample k's seed derives from it and k")
    parser.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="SPEC",
        help="NAME=DIST:VALUE, e.g. part.position=uniform:2 (mm), part.angle=uniform:2 (deg), camera.noise=normal... "
        "see docs/sweep.md; repeatable",
    )
    parser.add_argument("--library", metavar="DIR", help="model tree (default: the recipe's model tree)")
    parser.add_argument(
        "--engine", choices=["local", "ray"], default="local", help="local worker processes (default) or a Ray cluster"
    )
    parser.add_argument(
        "--jobs", type=int, default=None, metavar="J", help="local worker processes (default: the number of cores)"
    )
    parser.add_argument(
        "--address",
        metavar="ADDR",
        help="with --engine ray: the cluster (e.g. 10.0.0.5:6379, or auto); default: a local Ray",
    )
    parser.add_argument("--out", metavar="DIR", help="write sweep.json and the pictures here (default: out/sweep)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON on standard output")
    parser.add_argument("--worst", type=int, default=5, metavar="K", help="list the K worst seeds (default 5)")
    parser.add_argument(
        "--envelope",
        metavar="PARAM",
        help="bisect the magnitude of --vary PARAM for the largest one keeping success >= --target",
    )
    parser.add_argument(
        "--target", type=float, default=0.95, help="with --envelope: the success rate to keep (default 0.95)"
    )
    parser.add_argument(
        "--steps", type=int, default=4, help="with --envelope: bisection steps after the end points (default 4)"
    )
    parser.add_argument("--min-rate", type=float, default=None, help="exit 1 when the success rate is below this")


def _check(args: argparse.Namespace) -> None:
    if backend_kind(args.cell) not in ("dry", "sim"):
        raise InputError(f"--cell {args.cell}: a sweep runs on 'dry' or a cell file (each sample opens its own cell)")
    if args.samples < 1:
        raise InputError(f"--samples {args.samples}: at least 1")
    if args.jobs is not None and args.jobs < 1:
        raise InputError(f"--jobs {args.jobs}: at least 1")
    if args.address and args.engine != "ray":
        raise InputError("--address works only with --engine ray")
    if not 0.0 <= args.target <= 1.0:
        raise InputError(f"--target {args.target}: a rate in [0, 1]")


def run(args: argparse.Namespace) -> int:
    _check(args)
    specs = parse_vary(args.vary)
    import os

    sweep = Sweep(
        args.recipe,
        args.cell,
        args.samples,
        args.seed,
        specs,
        args.library,
        args.engine,
        args.jobs or os.cpu_count() or 1,
        args.address,
    )
    recipe, library, cell = load_inputs(
        args.recipe, args.library, args.cell
    )  # bad input stops here, before any worker starts
    # what the cell would refuse is refused here, as by 'actgen run' and 'recipe validate --cell'
    check, _ = checked_recipe(
        args.recipe, library, backend_kind(args.cell), cell, args.library or default_library_path(args.recipe)
    )
    if not args.json:
        print_diagnostics(check.warnings, show_source=False)
    prepare(recipe, cell, specs, 0)
    tolerance = _tolerances(cell)
    with sweep.pooled():  # the envelope's probes run on the sweep's workers
        ran = sweep.run(progress=sys.stderr)
        result = report(sweep, ran, tolerance, args.worst)
        if args.envelope and not ran["interrupted"]:
            try:
                result["envelope"] = envelope(sweep, args.envelope, args.target, args.steps, progress=sys.stderr)
            except KeyboardInterrupt:
                result["interrupted"] = True
    written = _write(Path(args.out or "out/sweep"), result, tolerance)
    if args.json:
        print_json(result)
    else:
        _print(result, written)
    if result["interrupted"]:
        return 130
    if result["lost"] or (args.min_rate is not None and (result["overall"]["rate"] or 0.0) < args.min_rate):
        return 1
    return 0


def _tolerances(cell: Any) -> dict[str, tuple[float, float]]:
    """Part id -> (mm, deg): a cell's own part tolerance where it gives one, else the defaults."""
    if cell is None:
        return {}
    rows = {}
    for part in cell.parts:
        tolerance = getattr(part, "tolerance", None)
        mm = getattr(tolerance, "position_mm", None) if tolerance is not None else None
        deg = getattr(tolerance, "orientation_deg", None) if tolerance is not None else None
        rows[part.id] = (
            float(mm if mm is not None else DEFAULT_TOLERANCE[0]),
            float(deg if deg is not None else DEFAULT_TOLERANCE[1]),
        )
    return rows


def _write(out: Path, result: dict[str, Any], tolerance: dict[str, tuple[float, float]]) -> list[Path]:
    """sweep.json first and on its own, so that a failure while drawing loses no sample."""
    from actgen.atomic import write_file

    written = [write_file(out / "sweep.json", json.dumps(result, indent=2) + "\n")]
    from actgen.sweep.plots import error_histograms, success_vs_noise  # matplotlib: after the results are safe

    with staged_tree(out) as tree:
        success_vs_noise(result["results"], result.get("envelope"), tolerance, tree.path("success_vs_noise.png"))
        if any(r.get("parts") for r in result["results"]):
            error_histograms(result["results"], tolerance, tree.path("part_errors.png"))
    return written + sorted(p for p in out.iterdir() if p.name in ("success_vs_noise.png", "part_errors.png"))


def _percent(row: dict[str, Any]) -> str:
    if row["rate"] is None:
        return "  n/a"
    low, high = row["ci95"]
    return f"{row['rate'] * 100:5.1f}% [{low * 100:.1f}, {high * 100:.1f}] ({row['succeeded']}/{row['total']})"


def _print(result: dict[str, Any], written: list[Path]) -> None:
    print(
        f"{result['completed']}/{result['samples']} sample(s) in {result['wall_seconds']:.1f} s on {result['engine']}"
        + (" (interrupted)" if result["interrupted"] else "")
    )
    print(f"success  {_percent(result['overall'])}   95% Wilson interval")
    for skill in result["skills"]:
        print(f"  {skill['order']:>3} {skill['type']:<18} {_percent(skill)}")
    for part in result["parts"]:
        pos, ang = part["position_mm"] or {}, part["orientation_deg"] or {}
        print(
            f"  part {part['id']:<10} within {part['tolerance_mm']} mm / {part['tolerance_deg']} deg: "
            f"{_percent(part['within_tolerance'])};"
            f" position median {pos.get('median')} p95 {pos.get('p95')} max {pos.get('max')} mm;"
            f" angle median {ang.get('median')} p95 {ang.get('p95')} max {ang.get('max')} deg"
        )
    for failure in result["failures"]:
        print(f"  failed {failure['count']:>4}x  skill {failure['skill']}: {failure['reason']}")
    for retry in result["retried"]:
        print(f"  retried sample {retry['index']} (attempt {retry['attempt']}): {retry['reason']}")
    for lost in result["lost"]:
        print(f"  LOST sample {lost['index']}: {lost['reason']}")
    if result["worst"]:
        print("worst seeds (reproduce with):")
        for row in result["worst"]:
            why = (
                f"  {row['failure']['skill']}: {reason_of(row['failure']['message'])}"
                if row["failure"]
                else f"  part error {row['worst_part_ratio']}x tolerance"
            )
            print(f"  {row['command']}\n      {row['status']}{why}")
    if "envelope" in result:
        env = result["envelope"]
        print(
            f"envelope {env['parameter']}: largest {env['largest']} keeping success >= {env['target']:.0%}"
            + (" (holds at the given value)" if env["holds_at_given"] else "")
        )
    for path in written:
        print(f"wrote {path}")
