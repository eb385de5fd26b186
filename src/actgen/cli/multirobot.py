"""``actgen multirobot verify|simulate|run PATH... --task NAME --cell CELL``: tasks for several robots.

``verify``: the zone check (no two robots in one zone at once, in any interleaving; deadlocks)
and the synchronisation of the task with its robot lanes bound; exit 1 on a finding (with
``--expect KIND``, for a task that must be refused: exit 0 only when such a finding is reported).
``simulate``: the bound task with nominal durations: makespan, critical path, zone occupation,
``--gantt FILE``. ``run``: the task in the pybullet cell, each robot's generated program in
actgen's interpreter, over one TCP link each; ``--compare TASK`` runs a second task (the
one-robot baseline) and prints both makespans. Exit 1 when the run fails (a robot refused, a part
outside its tolerance, any robot-robot contact), 2 on bad input. docs/multirobot.md.
"""

from __future__ import annotations

import argparse
from typing import Any

from actgen.cli.output import print_json
from actgen.cli.verify import print_finding
from actgen.library import Library
from actgen.multicell import MultiCell, load_multi_cell
from actgen.verify.findings import ZONE_KINDS
from actgen.verify.zones import DEFAULT_MAX_STATES, ZoneResult, verify_task_zones


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    for name, text in (
        ("verify", "zone conflicts and deadlocks of a multi-robot task, with traces"),
        ("simulate", "timed run of a multi-robot task: makespan, critical path, zone occupation"),
        ("run", "run a multi-robot task in the pybullet cell with each robot's program interpreted"),
    ):
        action = sub.add_parser(name, help=text, description=text)
        action.add_argument(
            "paths", nargs="+", metavar="PATH", help="model files or directories (the task and its skills)"
        )
        action.add_argument("--task", required=True, metavar="NAME", help="the multi-robot task activity")
        action.add_argument(
            "--cell", required=True, metavar="CELL.yaml", help="the multi-robot cell (robots, lanes, zones)"
        )
        action.add_argument("--json", action="store_true", help="print a machine-readable report")
        if name == "verify":
            action.add_argument("--max-states", type=int, default=DEFAULT_MAX_STATES, metavar="N")
            action.add_argument(
                "--expect",
                choices=ZONE_KINDS,
                metavar="KIND",
                help="a task that must be refused: exit 0 only when a finding of this kind is reported",
            )
        else:
            action.add_argument(
                "--gantt", metavar="FILE.svg|png", help="write the Gantt chart (robot lanes and zone rows)"
            )
        if name == "run":
            action.add_argument("--seed", type=int, default=None, metavar="N")
            action.add_argument(
                "--compare", metavar="TASK", help="also run this task (a one-robot baseline) and compare makespans"
            )


def _load(args: argparse.Namespace) -> tuple[Library, MultiCell]:
    cell = load_multi_cell(args.cell)
    library = Library.load(args.paths)
    library.raise_for_errors()
    library.get(args.task)
    return library, cell


def run(args: argparse.Namespace) -> int:
    library, cell = _load(args)
    return {"verify": _verify, "simulate": _simulate, "run": _run}[args.action](args, library, cell)


def _verify(args: argparse.Namespace, library: Library, cell: MultiCell) -> int:
    result = verify_task_zones(library, args.task, cell, max_states=args.max_states)
    if args.json:
        print_json(result.to_json())
    else:
        print_zone_result(result, cell)
    if args.expect:
        caught = any(f.kind == args.expect for f in result.findings)
        if not args.json:
            print(f"expected a {args.expect} finding: {'reported' if caught else 'NOT reported'}")
        return 0 if caught else 1
    return 0 if result.sound else 1


def print_zone_result(result: ZoneResult, cell: MultiCell) -> None:
    print(f"{result.task} in {cell.cell}: {result.verdict} ({result.states} states, {result.seconds * 1000:.1f} ms)")
    users: dict[str, dict[str, int]] = {}
    for row in result.occupations:
        for zone in row["zones"]:
            users.setdefault(zone, {}).setdefault(row["lane"], 0)
            users[zone][row["lane"]] += 1
    for zone in cell.zones:
        who = ", ".join(f"{lane} {n} step(s)" for lane, n in sorted(users.get(zone.name, {}).items())) or "no step"
        print(f"  zone {zone.name}: {who}")
    sync = result.synchronisation
    if sync is not None:
        print(
            f"  synchronisation of the bound task (robot lanes {', '.join(cell.lanes)}): "
            f"{sync.verdict} ({sync.states} states)"
        )
    if result.note:
        print(f"  note: {result.note}")
    for finding in result.findings:
        print_finding(finding)


def _simulate(args: argparse.Namespace, library: Library, cell: MultiCell) -> int:
    from actgen.multirobot.timed import simulate_task, zone_gantt

    timed = simulate_task(library, args.task, cell)
    if args.gantt:
        zone_gantt(timed, args.gantt)
    if args.json:
        print_json(timed.to_json())
    else:
        result = timed.result
        print(f"{args.task}: {result.status.value}, makespan {result.makespan:.2f} s (nominal durations)")
        print(f"  critical path: {' > '.join(critical_steps(result.critical_path))}")
        for zone in timed.zones:
            print(f"  zone {zone.zone}: {zone.lane} {zone.step} {zone.start:.2f}-{zone.end:.2f} s")
        if args.gantt:
            print(f"Gantt chart written to {args.gantt}")
    return 0 if timed.result.ok else 1


def critical_steps(paths: list[str]) -> list[str]:
    """The task's calls along the critical path (``lane:step``), each once, in order."""
    steps: list[str] = []
    for path in paths:
        parts = path.split("/")
        if len(parts) > 1:
            skill, _, lane = parts[1].split("#")[0].partition("@")
            label = f"{lane}:{skill}" if lane else skill
            if not steps or steps[-1] != label:
                steps.append(label)
    return steps


def _run(args: argparse.Namespace, library: Library, cell: MultiCell) -> int:
    from actgen.runtime.multirobot import run_task

    def progress(row: dict[str, Any]) -> None:
        if not args.json:
            state = "ok" if row["ok"] else "FAILED"
            print(
                f"  {row['lane']:<6} {row['step']:<22} {row['start']:7.2f} - {row['end']:7.2f} s  {state}", flush=True
            )

    _check_motions(args, library, cell)
    report = run_task(library, args.task, cell, seed=args.seed, on_step=progress)
    reports = [report]
    if args.compare:
        library.get(args.compare)
        reports.append(run_task(library, args.compare, cell, seed=args.seed, on_step=progress))
    if args.gantt:
        from actgen.multirobot.timed import run_gantt

        run_gantt(report, library, cell, args.gantt)
    if args.json:
        print_json(report if not args.compare else {"runs": reports, "speedup": _speedup(reports)})
    else:
        for one in reports:
            print_run(one)
        if args.compare:
            print(
                f"makespan {args.compare} {reports[1]['makespan_s']:.2f} s vs "
                f"{args.task} {report['makespan_s']:.2f} s: "
                f"{_speedup(reports):.2f} times shorter"
            )
    return 0 if all(r["status"] == "completed" for r in reports) else 1


def _check_motions(args: argparse.Namespace, library: Library, cell: MultiCell) -> None:
    """What each robot's controller would refuse (a line through its wrist singularity, a pose out
    of its reach) stops the run before anything moves, exit 2; warnings are printed once."""
    from actgen.cli.output import print_diagnostics
    from actgen.errors import ModelError, has_errors
    from actgen.runtime.early import task_motion_findings

    found = [d for task in (args.task, args.compare) if task for d in task_motion_findings(library, task, cell)]
    if has_errors(found):
        raise ModelError(found)
    if found and not args.json:
        print_diagnostics(found, show_source=False)


def _speedup(reports: list[dict[str, Any]]) -> float:
    return round(reports[1]["makespan_s"] / reports[0]["makespan_s"], 3) if reports[0]["makespan_s"] else 0.0


def print_run(report: dict[str, Any]) -> None:
    programs = ", ".join(f"{r['robot']} {r['language']} ({r['motions']} motions)" for r in report["robots"])
    print(f"{report['task']}: programs {programs}")
    for part in report["parts"]:
        verdict = "within tolerance" if part["within_tolerance"] else "OUTSIDE tolerance"
        where = (
            "missing"
            if not part["present"]
            else f"{part['position_error_mm']:.2f} mm, {part['orientation_error_deg']:.2f} deg"
        )
        print(f"  part {part['id']}: {where} from its target: {verdict}")
    touching = ", ".join(
        f"{k.replace('|', '-')} {v['first']:.2f}-{v['last']:.2f} s" for k, v in report["robot_contacts"].items()
    )
    print(f"  robot-robot contacts: {touching or 'none'}; robot-part contacts: {len(report['part_contacts'])} pair(s)")
    inside = sum(p["within_tolerance"] for p in report["parts"])
    tail = f"; {report['failure']}" if report["failure"] else ""
    print(
        f"{report['status']}: makespan {report['makespan_s']:.2f} s (physics clock), "
        f"{inside}/{len(report['parts'])} parts "
        f"within tolerance{tail}"
    )
