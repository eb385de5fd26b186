"""Run a multi-robot task in the pybullet cell: each robot's generated program in actgen's
interpreter, the task controller driving all of them at once over one TCP link each.

Per robot: the skill selector is generated in the robot's own language (``robots[].controller``:
URScript for the UR5e, KRL for the KR 6) for a link to this PC, parsed and run by the interpreter
as that robot's controller against its arm in the shared world (``actgen.sim.tworobot``). The PC
side is one ``RobotLink`` per robot (HELLO with the token and the program's library hash) and one
thread per branch of the task (``actgen.multirobot.plan``): a robot call is one selector case sent
over its robot's link; sends and accepts are the interlock and handover signals between the
threads. The world steps both robots on one physics clock and records robot-robot, robot-part and
robot-table contacts; any robot-robot contact fails the run, as a part outside its tolerance does.
"""

from __future__ import annotations

import json
import tempfile
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from actgen.codegen.generator import config_from_cell
from actgen.errors import ActgenError, InputError, RunError
from actgen.geometry import Pose
from actgen.languages import generate, load_program
from actgen.languages.controller import controller_options
from actgen.library import Library
from actgen.model.elements import Layer
from actgen.multicell import MultiCell, RobotEntry
from actgen.multirobot.plan import Branch, Plan, Step, read_plan
from actgen.robotcode.device import RobotBridge, nominal_durations
from actgen.robotcode.program import ProgramRun
from actgen.sim.report import part_errors
from actgen.sim.tworobot import Lockstep, RobotDevices, TwoRobotWorld, build_world
from actgen.wire import support
from actgen.wire.skilltable import load_table, table_hash

PROGRAM_SUFFIX = {"krl": ".src", "urscript": ".script", "rapid": ".mod"}
ACCEPT_TIMEOUT_S = 60.0
SIGNAL_TIMEOUT_S = 300.0
SETTLE_STEPS = 120  # physics steps after the last skill, so released parts come to rest before judging


class MultiRunError(RunError):
    """The run cannot go on: a robot refused a command, a link was lost, a signal never came."""

    exit_code = 1


@dataclass
class _Robot:
    entry: RobotEntry
    language: str
    program: Path
    link: support.RobotLink
    context: support.Context
    ids: dict[str, int]
    devices: RobotDevices
    bridge: RobotBridge
    run: ProgramRun


@dataclass
class _Shared:
    lockstep: Lockstep
    signals: dict[str, threading.Semaphore] = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock)
    rows: list[dict] = field(default_factory=list)
    failure: str | None = None
    stopped: threading.Event = field(default_factory=threading.Event)

    def signal(self, name: str) -> threading.Semaphore:
        with self.lock:
            return self.signals.setdefault(name, threading.Semaphore(0))

    def fail(self, why: str) -> None:
        with self.lock:
            self.failure = self.failure or why
        self.stopped.set()
        self.lockstep.abort(why)


def _program(library: Library, config: Any, entry: RobotEntry, port: int, folder: Path) -> tuple[Path, dict]:
    """Generate ``entry``'s skill selector for a link to 127.0.0.1:``port``: main file, skill table."""
    config.robot_language, config.host, config.port = entry.controller.value, "127.0.0.1", port
    files = generate(library, [entry.controller.value], config).files
    for name, text in files.items():
        target = folder / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
    suffix = PROGRAM_SUFFIX[entry.controller.value]
    found = sorted(p for p in folder.rglob(f"*{suffix}") if p.is_file())
    if not found:
        raise InputError(f"the {entry.controller.value} generator wrote no {suffix} file")
    return found[0], json.loads(files["skill_table.json"])


def _start_robot(
    library: Library, cell: MultiCell, entry: RobotEntry, world: TwoRobotWorld, lockstep: Lockstep, folder: Path
) -> _Robot:
    language = entry.controller.value
    view = cell.robot_cell(entry.name)
    token = view.lane("robot").token
    # the table and hash come from the program's own generation; the port is chosen first
    config = config_from_cell(view)  # the robot's arm: the configuration sent with each RAPID pose
    probe = support.RobotLink(support.RobotConfig("127.0.0.1", 0, language, token), {}, 0).listen()
    port = probe.port
    probe.close()
    program, table = _program(library, config, entry, port, folder / entry.name)
    signatures = load_table(table)
    link = support.RobotLink(
        support.RobotConfig("127.0.0.1", port, language, token, arm=config.arm),
        {s.id: s for s in signatures},
        table_hash(table),
    ).listen()
    parsed, lang = load_program(program, language)  # a program the interpreter refuses never meets the cell
    devices = RobotDevices(entry.name, world.scenes[entry.name], lockstep)
    tcp = Pose(tuple(entry.tool.tcp.position), tuple(entry.tool.tcp.quaternion))
    bridge = RobotBridge(
        devices, entry.io, nominal=nominal_durations(library), tcp=tcp, max_joint_speed=entry.robot.max_joint_speed
    )
    run = ProgramRun(parsed, lang, bridge, **controller_options(view, language)).start()
    return _Robot(
        entry,
        language,
        program,
        link,
        support.Context({}, link),
        {s.name: s.id for s in signatures},
        devices,
        bridge,
        run,
    )


def _call(robot: _Robot, step: Step, shared: _Shared) -> None:
    skill = robot.ids.get(step.behavior)
    if skill is None:
        raise MultiRunError(
            f"{step.file}:{step.line}: {step.label}: {step.behavior} is no selector case of the "
            f"{robot.language} program (its cases: {', '.join(sorted(robot.ids))})"
        )
    params = {slot.name: step.args.get(slot.name) for slot in robot.link.table[skill].params}
    lockstep = shared.lockstep
    lockstep.hold(robot.entry.name)
    start = lockstep.clock
    wall = time.perf_counter()
    try:
        outputs = robot.context.robot(skill, params)
    finally:
        lockstep.release(robot.entry.name)
    ok = outputs.get("ok", True) is not False
    shared.rows.append(
        {
            "lane": step.lane,
            "robot": robot.entry.name,
            "step": step.label,
            "skill": step.behavior,
            "start": round(start, 4),
            "end": round(lockstep.clock, 4),
            "ok": ok,
            "wall_seconds": round(time.perf_counter() - wall, 4),
        }
    )
    if not ok:
        raise MultiRunError(f"{step.label}: {step.behavior} on {robot.entry.name} reported ok = false")


def _branch(branch: Branch, robots: Mapping[str, _Robot], shared: _Shared) -> None:
    try:
        for step in branch.steps:
            if shared.stopped.is_set():
                return
            if step.kind == "send":
                shared.signal(step.signal).release()
            elif step.kind == "accept":
                _accept(shared, step)
            elif branch.lane not in robots:
                raise MultiRunError(
                    f"{step.label}: lane {branch.lane} calls {step.behavior} but no robot is bound to it"
                )
            else:
                _call(robots[branch.lane], step, shared)
    except ActgenError as exc:  # the link's RunError derives from errors.RunError, an ActgenError
        shared.fail(f"{branch.lane}: {exc}")
    except Exception as exc:  # noqa: BLE001 - a thread's failure must end the whole run, with its message
        shared.fail(f"{branch.lane}: {type(exc).__name__}: {exc}")


def _accept(shared: _Shared, step: Step) -> None:
    waited, semaphore = 0.0, shared.signal(step.signal)
    while not semaphore.acquire(timeout=0.2):
        waited += 0.2
        if shared.stopped.is_set():
            return
        if waited >= SIGNAL_TIMEOUT_S:
            raise MultiRunError(f"{step.label}: signal {step.signal} never came within {SIGNAL_TIMEOUT_S:g} s")


def run_task(
    library: Library, task: str, cell: MultiCell, seed: int | None = None, on_step: Callable[[dict], None] | None = None
) -> dict[str, Any]:
    """Run ``task`` in the pybullet world of ``cell``; the report (``status``, ``makespan_s``, the
    robot ``steps`` on the physics clock, ``parts`` judged, ``robot_contacts``, ``part_contacts``,
    ``robots`` (language, program, how it ended))."""
    started = time.perf_counter()
    plan = read_plan(library, task)
    used = [cell.robot_of_lane(lane) for lane in plan.lanes() if cell.robot_of_lane(lane) is not None]
    programs = Library.from_activities(a for a in library.activities.values() if a.layer is not Layer.TASK)
    world = build_world(cell, seed)
    shared = _Shared(Lockstep(world))
    robots: dict[str, _Robot] = {}
    try:
        with tempfile.TemporaryDirectory(prefix="actgen-multirobot-") as scratch:
            for entry in used:
                robots[entry.lane] = _start_robot(programs, cell, entry, world, shared.lockstep, Path(scratch))  # type: ignore[union-attr]
            for robot in robots.values():
                robot.link.accept(ACCEPT_TIMEOUT_S)
            _drive(plan, robots, shared, on_step)
            report = _report(task, cell, world, shared, robots)
    except RunError as exc:
        raise MultiRunError(str(exc)) from None
    finally:
        _shutdown(robots)
        world.close()
    report["wall_seconds"] = round(time.perf_counter() - started, 3)
    return report


def _drive(plan: Plan, robots: Mapping[str, _Robot], shared: _Shared, on_step: Callable[[dict], None] | None) -> None:
    threads = [
        threading.Thread(target=_branch, args=(b, robots, shared), name=f"branch-{b.lane}", daemon=True)
        for b in plan.branches
    ]
    for thread in threads:
        thread.start()
    reported = 0
    while any(t.is_alive() for t in threads):
        for thread in threads:
            thread.join(0.1)
        reported = _tell(shared, on_step, reported)
    _tell(shared, on_step, reported)
    if shared.failure is None:
        for _ in range(SETTLE_STEPS):  # nobody holds the world now: let released parts come to rest
            shared.lockstep.step("settle")
        shared.lockstep.release("settle")


def _tell(shared: _Shared, on_step: Callable[[dict], None] | None, reported: int) -> int:
    rows = list(shared.rows)
    if on_step is not None:
        for row in rows[reported:]:
            on_step(row)
    return len(rows)


def _report(
    task: str, cell: MultiCell, world: TwoRobotWorld, shared: _Shared, robots: Mapping[str, _Robot]
) -> dict[str, Any]:
    scene = next(iter(world.scenes.values()))
    tolerance = cell.tolerance
    parts = []
    for row in part_errors(scene):
        ok = (
            row["present"]
            and row["position_error_mm"] <= tolerance.position_mm
            and row["orientation_error_deg"] <= tolerance.orientation_deg
        )
        parts.append(dict(row, within_tolerance=bool(ok)))
    failure = shared.failure
    ended = {lane: _ended(r) for lane, r in robots.items()}
    if failure is not None:
        faults = [f"{robots[lane].entry.name}: {why}" for lane, why in sorted(ended.items()) if why]
        failure += f" ({'; '.join(faults)})" if faults else ""
    if failure is None and world.robot_contacts:
        first = min(world.robot_contacts.items(), key=lambda kv: kv[1].first)
        failure = f"robots {first[0].replace('|', ' and ')} touched at {first[1].first:.2f} s (physics clock)"
    if failure is None and not all(p["within_tolerance"] for p in parts):
        off = [p["id"] for p in parts if not p["within_tolerance"]]
        limit = f"{tolerance.position_mm:g} mm, {tolerance.orientation_deg:g} deg"
        failure = f"part(s) {', '.join(off)} outside the tolerance ({limit})"
    makespan = max((r["end"] for r in shared.rows), default=0.0)
    return {
        "task": task,
        "cell": cell.cell,
        "status": "failed" if failure else "completed",
        "failure": failure,
        "makespan_s": round(makespan, 4),
        "steps": sorted(shared.rows, key=lambda r: (r["start"], r["lane"])),
        "parts": parts,
        "tolerance": {"position_mm": tolerance.position_mm, "orientation_deg": tolerance.orientation_deg},
        "robot_contacts": {k: v.to_json() for k, v in sorted(world.robot_contacts.items())},
        "part_contacts": {k: v.to_json() for k, v in sorted(world.part_contacts.items())},
        "table_contacts": {k: v.to_json() for k, v in sorted(world.table_contacts.items())},
        "robots": [
            {
                "robot": r.entry.name,
                "lane": lane,
                "language": r.language,
                "program": r.program.name,
                "motions": len(r.bridge.motions),
                # PTP targets the controller checked against their configuration (KRL Status, RAPID ConfJ \On)
                "configurations_checked": len(getattr(r.run.runtime, "solutions", [])),
                "fault": ended[lane],
            }
            for lane, r in sorted(robots.items())
        ],
    }


def _ended(robot: _Robot) -> str | None:
    """Why the robot's program stopped while the run was on (None: it is still serving)."""
    error = robot.run.error
    return None if error is None else error.format()


def _shutdown(robots: Mapping[str, _Robot]) -> None:
    for robot in robots.values():
        robot.link.close()
    for robot in robots.values():
        robot.run.stop(10.0)
