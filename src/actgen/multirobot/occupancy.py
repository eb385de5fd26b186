"""Which zones each robot step occupies: from the volume its links sweep, or declared.

A step's motions are read from its skill in flow order (``move_ptp``/``move_lin`` targets,
``follow_path`` poses, through nested calls) and followed in joint space from where the robot's
previous step left it (its home posture first): ``swept`` tests every link's capsule along the
joint path against the zone boxes. The step occupies a zone when any link enters it at any
moment (approach, action, departure and the paths between them); the zones its last posture is
in it keeps occupying while it stands (``rests``), until its next step moves it. The derivation
over-approximates (docs/multirobot.md, "Zone occupation"): a zone it reports free is free. A zone
may also name skills that occupy it whatever their poses (``zones[].skills``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.geometry.kinematics import joint_limits, load_chain, resolve_urdf
from actgen.library import Library
from actgen.model.elements import Activity, NodeKind, is_boundary_ref
from actgen.multicell import MultiCell, RobotEntry, ZoneSpec
from actgen.multirobot.bind import base_name
from actgen.multirobot.links import RobotBody, robot_body
from actgen.multirobot.plan import Plan, Step
from actgen.multirobot.swept import Motion, Sweep, sweep

MAX_SAMPLE_STEP_M = 0.01  # no link point moves farther between two sampled postures (and never
# farther than the thinnest capsule's radius)
_BODIES: dict[tuple, RobotBody] = {}
_SWEEPS: dict[tuple, Sweep] = {}
CACHE_LIMIT = 4096


TARGET_ARGS = {"move_ptp": "target", "move_lin": "target"}
PATH_ARGS = {"follow_path": "path"}


@dataclass(frozen=True)
class Occupation:
    """A robot step and the zones it occupies (``why``: zone -> "swept" or "declared")."""

    step: Step
    zones: frozenset[str]
    why: Mapping[str, str]  # zone -> "swept" or "declared"
    poses: tuple[tuple[float, float, float], ...]  # the TCP at the motion targets, cell frame, in order
    rests: frozenset[str] = frozenset()  # zones the last posture is in: occupied until the next step moves
    before: frozenset[str] = frozenset()  # zones the robot stands in when the step starts
    sweep: Sweep | None = None  # the swept capsules (None: the step does not move the robot)
    standing: Sweep | None = None  # the sweep whose last posture the robot stands in before the step


def motions(
    library: Library, activity: Activity, args: Mapping[str, Any], depth: int = 0
) -> Iterator[tuple[str, list[Any]]]:
    """``(primitive, pose values)`` of every motion ``activity`` makes, in flow order, with ``args``
    as its parameters (a motion primitive called directly: its own target or path)."""
    if depth > 50:
        return
    if activity.name in TARGET_ARGS:
        yield activity.name, [args.get(TARGET_ARGS[activity.name])]
        return
    if activity.name in PATH_ARGS:
        yield activity.name, list(args.get(PATH_ARGS[activity.name]) or ())
        return
    for node in _flow_order(activity):
        if node.kind is not NodeKind.CALL or not node.behavior:
            continue
        values = {name: _value(v, args) for name, v in node.args.items()}
        callee = library.activities.get(node.behavior)
        if callee is not None:
            inner = {p.name: p.default for p in callee.parameters if p.has_default} | values
            yield from motions(library, callee, inner, depth + 1)


def _value(value: Any, scope: Mapping[str, Any]) -> Any:
    return scope.get(value[1:]) if isinstance(value, str) and is_boundary_ref(value) else value


def _flow_order(activity: Activity) -> list:
    """Nodes in breadth-first order from the initial node along control edges (declaration
    order for nodes no edge reaches), so a skill's motions come in the order they run."""
    order, seen = [], set()
    queue = [n for n in activity.nodes if n.kind is NodeKind.INITIAL]
    while queue:
        node = queue.pop(0)
        if node.id in seen:
            continue
        seen.add(node.id)
        order.append(node)
        queue.extend(
            activity.node(e.target)
            for e in activity.outgoing(node.id)
            if not e.source_pin and e.target in activity.node_map
        )
    return order + [n for n in activity.nodes if n.id not in seen]


def clear_cache() -> None:
    """Forget every robot body and sweep (the benchmark measures the derivation cold)."""
    _BODIES.clear()
    _SWEEPS.clear()


def body_of(robot: RobotEntry) -> RobotBody:
    """The robot's capsule body, built once per content (URDF file, flange, base, tool, margin)."""
    path = resolve_urdf(robot.robot.urdf)
    stat = path.stat() if path.is_file() else None
    tool = robot.tool
    key = (
        str(path),
        stat and (stat.st_mtime_ns, stat.st_size),
        robot.robot.flange_link,
        robot.robot.base.position,
        robot.robot.base.quaternion,
        tool.tcp.position,
        tool.tcp.quaternion,
        tool.cup_radius,
        tool.length,
        robot.zone_margin_m,
    )
    if key not in _BODIES:
        chain = load_chain(path, robot.robot.flange_link, lenient=True)
        _BODIES[key] = robot_body(
            path,
            robot.robot.flange_link,
            (robot.robot.base.position, robot.robot.base.quaternion),
            (tool.tcp.position, tool.tcp.quaternion),
            (tool.cup_radius, tool.length),
            robot.zone_margin_m,
            joint_limits(path, chain, lenient=True),
        )
    return _BODIES[key]


def _declared(zone: ZoneSpec, step: Step) -> bool:
    return base_name(step.behavior) in zone.skills or bool(step.group and step.group in zone.skills)


def occupations(library: Library, plan: Plan, cell: MultiCell) -> dict[tuple[str, ...], Occupation]:
    """Step path -> its occupation, for every robot call of the plan."""
    found: dict[tuple[str, ...], Occupation] = {}
    boxes = tuple((z.name, z.min, z.max) for z in cell.zones)
    for branch in plan.branches:
        robot = cell.robot_of_lane(branch.lane)
        if robot is None:
            continue
        body = body_of(robot)
        q = tuple(float(a) for a in robot.robot.home_joints) or (0.0,) * len(body.chain.joints)
        home = sweep(body, q, [], boxes, cell.sim.lin_step_m, q, MAX_SAMPLE_STEP_M)  # standing at home
        standing, last = home.rests, home
        for step in branch.steps:
            if step.kind != "call":
                continue
            moves = _motions(library, step, body)
            swept = _swept(body, q, moves, boxes, cell, robot, step) if moves else None
            why = {z.name: "declared" for z in cell.zones if _declared(z, step)}
            if swept is not None:
                why |= {name: "swept" for name in sorted(swept.zones) if name not in why}
                q = swept.end
            rests = swept.rests if swept is not None else standing  # no motion: it stays where it stood
            poses = swept.tcp if swept is not None else ()
            found[step.path] = Occupation(step, frozenset(why), why, poses, rests, standing, swept, last)
            standing, last = rests, swept or last
    return found


def _motions(library: Library, step: Step, body: RobotBody) -> list[Motion]:
    out = []
    for primitive, values in motions(library, library.get(step.behavior), step.args):
        targets = tuple(_local(value, step) for value in values)
        if targets:
            out.append(Motion("ptp" if primitive == "move_ptp" else "lin", targets))
    return out


def _swept(
    body: RobotBody,
    q: tuple[float, ...],
    moves: list[Motion],
    boxes: tuple,
    cell: MultiCell,
    robot: RobotEntry,
    step: Step,
) -> Sweep:
    """The sweep of one step, cached by content (the same posture, motions and zones give the same answer)."""
    spacing = min(MAX_SAMPLE_STEP_M, float(np.min(body.radii())))
    key = (id(body), q, tuple((m.kind, tuple(t.tobytes() for t in m.targets)) for m in moves), boxes, spacing)
    key += (cell.sim.lin_step_m, robot.robot.home_joints)
    if key not in _SWEEPS:
        if len(_SWEEPS) >= CACHE_LIMIT:
            _SWEEPS.clear()
        try:
            _SWEEPS[key] = sweep(body, q, moves, boxes, cell.sim.lin_step_m, robot.robot.home_joints or q, spacing)
        except InputError as exc:
            raise InputError(
                f"{step.file}:{step.line}: {step.label} ({step.behavior}) on {robot.name}: {exc}"
            ) from None
    return _SWEEPS[key]


def _local(value: Any, step: Step) -> np.ndarray:
    """A motion target as a 4x4 in the robot's base frame."""
    if value is None:
        raise InputError(
            f"{step.file}:{step.line}: {step.label}: a motion target of {step.behavior} has no value "
            "(its zone occupation cannot be derived; give the pose or declare the zone in zones[].skills)"
        )
    try:
        return Pose.coerce(value).to_matrix()
    except (TypeError, ValueError, KeyError, InputError) as exc:
        raise InputError(
            f"{step.file}:{step.line}: {step.label}: a motion target of {step.behavior} is not a pose: {exc}"
        ) from None
