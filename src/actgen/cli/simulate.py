"""``actgen simulate PATH... [--activity NAME] [--input name=value ...] [--json] [--gantt FILE]``.

Runs one activity as timed token flow. Exit 0 when it completes, 1 when it deadlocks, ends with
tokens left or fails, 2 for bad input (unknown activity or parameter, badly typed value). Lines the
model writes with fUML WriteLine are printed first (JSON: ``console``); ReadLine reads actgen's
standard input.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Collection

from actgen.cli.output import print_json
from actgen.cli.report import add_html_option, check_html_option, write_html_option
from actgen.errors import InputError
from actgen.gcpause import paused_gc
from actgen.library import Library
from actgen.model.elements import Layer
from actgen.semantics import DEFAULT_MAX_STEPS, DEVICES, POLICIES, ExecutionResult, execute
from actgen.semantics.compiled import compiled
from actgen.semantics.executor import run_compiled
from actgen.semantics.inputs import parse_assignment, read_inputs_file
from actgen.semantics.trace import Event, EventKind


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "paths", nargs="+", metavar="PATH", help="model files or directories (the whole library the activity needs)"
    )
    parser.add_argument(
        "--activity", metavar="NAME", help="activity to run (default: the only task, or the only activity)"
    )
    parser.add_argument(
        "--input", action="append", default=[], metavar="NAME=VALUE", help="a parameter value (YAML/JSON); repeatable"
    )
    parser.add_argument("--inputs", metavar="FILE", help="a JSON/YAML file mapping parameter names to values")
    parser.add_argument(
        "--sample-inputs",
        action="store_true",
        help="fill required parameters not given with neutral samples (identity poses, zeros)",
    )
    parser.add_argument(
        "--devices",
        choices=sorted(DEVICES),
        default="timing",
        help="timing: nominal durations, outputs null; nominal: also every boolean output true (the success path)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the random policy")
    parser.add_argument(
        "--policy", choices=sorted(POLICIES), default="ordered", help="order among simultaneously enabled nodes"
    )
    parser.add_argument(
        "--max-steps",
        type=int,
        default=DEFAULT_MAX_STEPS,
        metavar="N",
        help="stop a run that fires more nodes than this",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--gantt", metavar="FILE", help="write a Gantt chart (.svg or .png), one row per swimlane")
    add_html_option(parser)


def choose_activity(library: Library, name: str | None) -> str:
    """The named activity, else the library's only task, else its only activity."""
    if name:
        return library.get(name).name
    tasks = [a.name for a in library.by_layer(Layer.TASK)]
    if len(tasks) == 1:
        return tasks[0]
    if len(library.activities) == 1:
        return next(iter(library.activities))
    library.raise_for_errors()  # a broken file explains an empty or ambiguous library better than a list
    known = ", ".join(sorted(library.activities)) or "none"
    raise InputError(f"several activities could run; choose one with --activity NAME (known: {known})")


def gather_inputs(library: Library, name: str, args: argparse.Namespace) -> dict:
    activity = library.get(name)
    given = read_inputs_file(args.inputs) if args.inputs else {}
    unknown = sorted(set(given) - set(activity.parameter_map))
    if unknown:  # name the file here: the executor only knows the activity
        raise InputError(
            f"{args.inputs}: activity {name!r} has no parameter {', '.join(map(repr, unknown))}; "
            f"its parameters: {', '.join(activity.parameter_map) or 'none'}"
        )
    for text in args.input:
        key, value = parse_assignment(activity, text)
        given[key] = value
    if not args.sample_inputs:
        return given
    from actgen.catalogue.samples import sample_inputs

    return sample_inputs(library, name, given)


def run(args: argparse.Namespace) -> int:
    # One pause of the collector for the whole command: load, run and output each build hundreds
    # of thousands of long-lived objects, and a full collection between them rescanned them all.
    with paused_gc(freeze=True):
        return _simulate(args)


def _simulate(args: argparse.Namespace) -> int:
    from actgen.cli import simulate_plan

    key = simulate_plan.key_of(args)
    plan = simulate_plan.cached_plan(key, args.paths) if key is not None else None
    if plan is not None:  # the compiled activity of an earlier run of the same files: no load
        form = compiled(plan.activities[plan.name])
        devices = DEVICES[args.devices]()
        result = run_compiled(
            form, plan.activities, plan.params, devices, args.seed, args.policy, args.max_steps, _standard_input()
        )
        return _report(args, result, outcome_of(result, plan.outputs, lambda: plan.skills, args.devices))
    library = Library.load(args.paths)
    name = choose_activity(library, args.activity)
    library.raise_for_errors(activity=name)  # problems elsewhere in the library do not block this run
    inputs = gather_inputs(library, name, args)
    if args.gantt:
        from actgen.diagrams.output import check_target

        check_target(args.gantt)  # bad picture paths fail before the run, not after it
    check_html_option(args)
    result = execute(
        library,
        name,
        inputs,
        devices=DEVICES[args.devices](),
        seed=args.seed,
        policy=args.policy,
        max_steps=args.max_steps,
        console_input=_standard_input(),
    )
    if key is not None:
        simulate_plan.store_plan(key, library, name)
    outcome = judge(library, result, args.devices)
    if args.gantt:
        from actgen.diagrams.gantt import write_gantt

        write_gantt(result, args.gantt, lanes=[lane.name for lane in library.get(name).lanes])
    write_html_option(args, library, [name], simulations={name: result}, verify=False)
    return _report(args, result, outcome)


def _report(args: argparse.Namespace, result: ExecutionResult, outcome: dict) -> int:
    if args.json:
        print_json({**result.to_json(lazy_events=True), **outcome})
    else:
        print_summary(result)
        print_outcome(outcome)
    return 0 if result.ok and outcome["outcome"] == "succeeded" else 1


def judge(library: Library, result: ExecutionResult, devices: str) -> dict:
    """``outcome_of`` the run, with the activity's outputs and the skills from ``library``."""
    return outcome_of(
        result,
        library.get(result.activity).output_map,
        lambda: {a.name for a in library.by_layer(Layer.SKILL)},
        devices,
    )


def outcome_of(result: ExecutionResult, outputs: Collection[str], skills: Callable[[], set], devices: str) -> dict:
    """Whether the run did what the activity reports as success: a completed run whose ``ok``
    output (one of ``outputs``) is not true has failed, and the first of ``skills()`` that
    reported ``ok`` not true is named."""
    if not result.ok:
        return {"outcome": "failed", "failed_skill": None}
    if "ok" not in outputs or result.outputs.get("ok") is True:
        return {"outcome": "succeeded", "failed_skill": None}
    skill_names = skills()
    failing = [
        e
        for e in sorted(_calls(result), key=lambda e: (e.end, -e.depth))
        if (e.outputs or {}).get("ok", True) is not True
    ]
    first = next((e for e in failing if _callee(e.path) in skill_names), failing[0] if failing else None)
    failed = (
        {"path": first.path, "skill": _callee(first.path), "ok": first.outputs.get("ok")}
        if first is not None and first.outputs is not None
        else None
    )
    note = (
        "--devices timing gives every output pin null, so every check fails; --devices nominal takes the success path"
        if devices == "timing"
        else ""
    )
    return {"outcome": "failed", "failed_skill": failed, "note": note}


def _calls(result: ExecutionResult) -> list[Event]:
    return [e for e in result.events if e.kind is EventKind.CALL and e.outputs is not None and "ok" in e.outputs]


def _callee(path: str) -> str:
    return path.rsplit("/", 1)[-1].split("#", 1)[0]


def print_outcome(outcome: dict, stream=None) -> None:
    stream = stream or sys.stdout
    failed = outcome.get("failed_skill")
    if outcome["outcome"] == "failed" and failed:
        print(
            f"  outcome: failed: skill {failed['skill']} reported ok = {_value(failed['ok'])} at {failed['path']}",
            file=stream,
        )
    elif outcome["outcome"] == "failed":
        print("  outcome: failed", file=stream)
    if outcome.get("note"):
        print(f"  note: {outcome['note']}", file=stream)


def _standard_input():
    """actgen's own standard input, for fUML ReadLine: read a line at a time, only when called."""
    yield from sys.stdin


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return "null" if value is None else repr(value)[:80]


def print_summary(result: ExecutionResult, stream=None) -> None:
    stream = stream or sys.stdout
    for line in result.console:  # what the model wrote with fUML WriteLine, as it wrote it
        print(line, file=stream)
    actions = result.actions()
    print(
        f"{result.activity}: {result.status.value} after {result.makespan:.3f} s ({len(actions)} actions, "
        f"{result.steps} steps)",
        file=stream,
    )
    if result.message and not result.ok:
        print(f"  {result.message}", file=stream)
    lanes: dict[str, float] = {}
    for event in actions:
        lanes[event.lane or "(no lane)"] = lanes.get(event.lane or "(no lane)", 0.0) + event.duration
    for lane, busy in lanes.items():
        share = busy / result.makespan * 100 if result.makespan else 0.0
        print(f"  lane {lane}: busy {busy:.3f} s ({share:.0f}%)", file=stream)
    path = result.critical_path
    if path:
        shown = path if len(path) <= 8 else path[:4] + [f"... {len(path) - 8} more ..."] + path[-4:]
        print(f"  critical path ({len(path)} actions): {' -> '.join(shown)}", file=stream)
    for name, value in result.outputs.items():
        print(f"  output {name} = {_value(value)}", file=stream)
    for entry in result.stuck:
        print(f"  stuck: {entry.format()}", file=stream)
