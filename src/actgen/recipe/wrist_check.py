"""``recipe validate --cell``: linear motions that cross or graze the arm's wrist singularity.

A ``move_lin`` (and each leg of a ``follow_path``) keeps the tool's orientation along a straight
line. Where the line passes the wrist singularity of a 6-axis arm (axes 4 and 6 in line: A5 = 0
on a KUKA or ABB arm, q5 = 0 or pi on a UR), the controller stops before moving (KSS, the KRL
interpreter here) or needs ``SingArea \\Wrist`` (RAPID): a cell layout that puts a low pick close
to the base fails at run time, only for some part positions. This check finds it before the run,
on the cell's own arm (its URDF, work posture and tool): each line is sampled, every sample
solved for the posture the arm takes (the one nearest the work posture, ``Configurator``), and
the angle between axes 4 and 6 measured. Poses in a localised part's frame are checked with the
part where the cell lays it out and at the extremes of the cell's start jitter. A sample the arm
reaches in no posture within its joint limits is an error too: the controller refuses the whole
motion. Arms that are not 6-axis (the iiwa's seven axes) are skipped with no claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from actgen.cell import Cell
from actgen.errors import InputError
from actgen.geometry.configuration import Configurator
from actgen.geometry.kinematics import Arm, joint_limits, load_chain, pose_matrix, resolve_urdf, solve, wrist_clearance
from actgen.geometry.pose import Pose
from actgen.geometry.rotation import GeometryError
from actgen.library import Library
from actgen.recipe.motion_trace import Motion, skill_motions
from actgen.recipe.placement import cell_part_id
from actgen.recipe.source import Findings, PathParts

SINGULAR_DEG = 5.0  # closer than this: the controller stops or the wrist whips (an error)
MARGIN_DEG = 10.0  # closer than this: works on paper, no margin for a part off its nominal pose (a warning)
STEP_M = 0.02  # the line is sampled at least this densely
STEP_DEG = 5.0  # and at least every this many degrees of tool rotation
HINT = "move the part farther from the base, lower the robot, or use an angled tool"
REACH_HINT = "move the part (or the pose) within the arm's reach, or move the robot base"
EXTREMES = ((-1, -1, -1), (1, 1, 1), (1, -1, 1), (-1, 1, -1))  # start jitter corners: signs of x, y, turn


@dataclass
class _Sweep:
    """What the samples of one motion showed."""

    low: float = math.inf
    high: float = -math.inf
    samples: int = 0
    first_out: Pose | None = None  # the first sample out of reach (robot base frame)
    placement: int = 0  # where its part was then: 0 at its start, 1..4 a start jitter extreme
    target: bool = False  # a PTP target, not the samples of a line

    def add(self, degrees: float | None, pose: Pose, placement: int) -> None:
        self.samples += 1
        if degrees is None:
            if self.first_out is None:
                self.first_out, self.placement = pose, placement
        else:
            self.low, self.high = min(self.low, degrees), max(self.high, degrees)


def cell_configurator(cell: Cell) -> Configurator | None:
    """The cell's arm as the controller solves it; None for an arm that is not 6-axis."""
    if len(cell.robot.home_joints) != 6:
        return None
    path = resolve_urdf(cell.robot.urdf)
    chain = load_chain(path, cell.robot.flange_link, lenient=True)  # vendor URDFs carry extension tags
    if len(chain.joints) != 6:
        return None
    arm = Arm(chain, tuple(joint_limits(path, chain, lenient=True)), tuple(cell.robot.home_joints))
    tcp = cell.tool.tcp
    return Configurator(arm, Pose(tcp.position, tcp.quaternion))


def check_wrist(library: Library, findings: Findings, data: dict[str, Any], cell: Cell) -> None:
    """Report every linear motion of the recipe's skills that comes within ``MARGIN_DEG`` of the
    wrist singularity of ``cell``'s arm (an error within ``SINGULAR_DEG``)."""
    try:
        configurator = cell_configurator(cell)
    except InputError as exc:
        findings.warning([], "wrist-unchecked", f"cell {cell.cell!r}: the arm's kinematics cannot be read: {exc}")
        return
    if configurator is None:
        return
    skills = [s for s in data.get("skills", []) if isinstance(s, dict)]
    nominal = {s.get("order"): _nominal(s, cell) for s in skills}
    check = _WristCheck(configurator, cell)
    for index, skill in enumerate(data.get("skills", [])):
        activity = library.activities.get(skill.get("type", "")) if isinstance(skill, dict) else None
        if activity is None:
            continue
        before: _Placed | None = None
        check.carried.clear()
        for motion in skill_motions(library, activity):
            value = skill.get("parameters", {}).get(motion.parameter)
            frame = _frame_of(value, motion, skill, nominal)
            if value is None or (motion.framed and frame is None):
                before = None
                continue
            here = _Placed(_poses(value), frame)
            if motion.kind == "ptp":  # the arm lands in the posture the controller takes for a PTP target
                check.carried.clear()
                target = check.target(here)
                if target.first_out is not None:
                    path = ["skills", index, "parameters", motion.parameter]
                    findings.error(path, "unreachable-pose", _unreachable(_what(motion, skill), target, cell, frame))
                    before = None  # the next line is checked on its own poses: no second error for this one
                    continue
            else:
                sweep = check.motion(before, here)
                _report(findings, ["skills", index, "parameters", motion.parameter], motion, skill, sweep, cell, frame)
            before = _Placed(here.poses[-1:], frame)


@dataclass(frozen=True)
class _Placed:
    """Poses as a recipe gives them: in ``frame`` (a part's nominal pose, world frame) or, with
    ``frame`` None, in the robot's base frame."""

    poses: list[Pose]
    frame: Pose | None


class _WristCheck:
    def __init__(self, configurator: Configurator, cell: Cell):
        if configurator.arm is None:
            raise GeometryError("the wrist check needs a 6-axis arm")
        self.configurator, self.arm = configurator, configurator.arm
        tcp = cell.tool.tcp
        self.flange_of_tcp = np.linalg.inv(pose_matrix(tcp.position, tcp.quaternion))
        base = cell.robot.base
        self.base_inverse = Pose(base.position, base.quaternion).inverse()
        self.jitter, self.turn = cell.sim.start_jitter_m, cell.sim.start_jitter_deg
        self.known: dict[tuple[float, ...], np.ndarray | None] = {}
        self.shoulder, self.reach = _shoulder_and_reach(self.arm.chain)
        self.wrist_point, self.wrist_reach = _wrist_point_reach(self.arm.chain, self.arm.home)
        self.carried: dict[int, np.ndarray | None] = {}  # per placement of the part: the arm's last posture

    def frames(self, nominal: Pose) -> list[Pose]:
        """The part at its nominal pose and at its start jitter's extremes (world frame)."""
        j, turn, (x, y, z) = self.jitter, self.turn, nominal.position
        out = [nominal]
        for sx, sy, sa in EXTREMES:
            shifted = Pose((x + sx * j, y + sy * j, z), nominal.quaternion)
            out.append(shifted * Pose.from_euler_deg([0.0, 0.0, sa * turn]))
        return out

    def variants(self, placed: _Placed) -> list[list[Pose]]:
        """The poses in the base frame, once per placement of their part (once for base-frame poses)."""
        if placed.frame is None:
            return [placed.poses]
        return [[self.base_inverse * f * p for p in placed.poses] for f in self.frames(placed.frame)]

    def motion(self, before: _Placed | None, here: _Placed) -> _Sweep:
        """Sample the legs ``before -> poses[0] -> ... -> poses[-1]`` for every placement of the part,
        each sample solved from the one before (the arm moves continuously along a line). The first
        sample out of reach ends the motion's check: the controller refuses the whole motion."""
        sweep = _Sweep()
        targets, starts = self.variants(here), self.variants(before) if before is not None else [[]]
        for k in range(max(len(targets), len(starts))):
            points = [*starts[k % len(starts)], *targets[k % len(targets)]]
            q = self.carried.get(k)  # where the motion before left the arm
            for a, b in zip(points, points[1:]) if len(points) > 1 else [(points[0], points[0])]:
                for sample in _line(a, b):
                    q = self.follow(sample, q)
                    sweep.add(None if q is None else math.degrees(wrist_clearance(self.arm.chain, q)), sample, k)
                    if q is None:
                        self.carried.clear()  # the next motion starts where the controller puts the arm
                        return sweep
            self.carried[k] = q
        return sweep

    def target(self, here: _Placed) -> _Sweep:
        """A PTP target for every placement of its part: the controller interpolates in joint space
        (no line to sample, no wrist singularity on the way), but refuses a target no posture within
        the joint limits reaches."""
        sweep = _Sweep(target=True)
        for k, poses in enumerate(self.variants(here)):
            if self.follow(poses[-1], None) is None:
                sweep.add(None, poses[-1], k)
                break
        return sweep

    def beyond_reach(self, pose: Pose) -> bool:
        """True when the flange, or the wrist point (where axes 4, 5 and 6 meet, fixed in the flange's
        frame: so placed by the pose's orientation too), is farther from every place axis 2 can be
        than the links after it reach (bounds by the triangle inequality: no solve needed, as an IK
        search that cannot converge costs seconds; a pose they refuse no posture reaches)."""
        if self.shoulder is None:
            return False
        radius, height = self.shoulder
        flange = pose_matrix(pose.position, pose.quaternion) @ self.flange_of_tcp
        for point, reach in ((flange[:3, 3], self.reach), (flange @ self.wrist_point, self.wrist_reach)):
            gap = math.hypot(math.hypot(point[0], point[1]) - radius, point[2] - height)
            if gap > reach + 1e-4:  # 0.1 mm: more than the solver's tolerance could call reached
                return True
        return False

    def follow(self, pose: Pose, seed: np.ndarray | None) -> np.ndarray | None:
        """The posture at ``pose``: from ``seed`` when there is one, else (or when that does not
        converge) the one the controller takes from its work posture; None when unreachable."""
        far = self.beyond_reach(pose)  # then no posture reaches it: no solve
        if seed is not None and not far:
            flange = pose_matrix(pose.position, pose.quaternion) @ self.flange_of_tcp
            q = solve(self.arm.chain, flange, seed, self.arm.limits, iterations=60)
            if q is not None:
                return q
        key = tuple(round(float(v), 6) for v in (*pose.position, *pose.quaternion))
        if key not in self.known:
            try:
                self.known[key] = None if far else self.configurator.posture(pose)
            except GeometryError:
                self.known[key] = None
        return self.known[key]


def _shoulder_and_reach(chain: Any) -> tuple[tuple[float, float] | None, float]:
    """Where axis 2's origin circles about axis 1 (its radius and height, robot base frame) and
    the most the links after it can reach; no circle (None) when axis 1 is not the base's z."""
    first = chain.joints[0]
    if first.origin[:2, 3].any() or abs(abs(float((first.origin[:3, :3] @ first.axis)[2])) - 1.0) > 1e-9:
        return None, math.inf
    shoulder = first.origin @ chain.joints[1].origin
    reach = sum(float(np.linalg.norm(j.origin[:3, 3])) for j in chain.joints[2:])
    reach += float(np.linalg.norm(chain.flange[:3, 3]))
    return (float(np.hypot(*shoulder[:2, 3])), float(shoulder[2, 3])), reach


def _wrist_point_reach(chain: Any, home: tuple[float, ...]) -> tuple[np.ndarray, float]:
    """The wrist point in the flange's frame (homogeneous) and how far it can be from axis 2's origin
    (axis 3's offset plus the wrist point's distance from axis 3); no bound (infinite) when the wrist
    is not spherical: the point must stay put in both frames in every posture tried."""
    none = (np.array([0.0, 0.0, 0.0, 1.0]), math.inf)
    in_flange, from_axis3 = [], []
    for turn in (0.0, 0.7, -1.9):
        frames = chain.frames([a + turn * (i + 1) for i, a in enumerate(home)])
        point = np.append(frames[4][:3, 3], 1.0)  # axis 5's origin: on axes 4 and 6 for a spherical wrist
        in_flange.append(np.linalg.inv(frames[-1]) @ point)
        from_axis3.append(float(np.linalg.norm(point[:3] - frames[2][:3, 3])))
    if any(not np.allclose(p, in_flange[0], atol=1e-9) for p in in_flange) or np.ptp(from_axis3) > 1e-9:
        return none
    return in_flange[0], float(np.linalg.norm(chain.joints[2].origin[:3, 3])) + from_axis3[0]


def _line(a: Pose, b: Pose) -> list[Pose]:
    """Poses along the straight line from ``a`` to ``b``, orientation slerped, ends included."""
    length = float(np.linalg.norm(np.subtract(b.position, a.position)))
    rotations = Rotation.from_matrix(np.stack([a.rotation, b.rotation]))
    angle = math.degrees((rotations[0].inv() * rotations[1]).magnitude())
    steps = max(1, math.ceil(length / STEP_M), math.ceil(angle / STEP_DEG))
    slerp = Slerp([0.0, 1.0], rotations)
    out = []
    for t in np.linspace(0.0, 1.0, steps + 1):
        x, y, z, w = slerp([t])[0].as_quat()
        out.append(Pose(tuple(np.add(a.position, t * np.subtract(b.position, a.position))), (w, x, y, z)))
    return out


def _poses(value: Any) -> list[Pose]:
    """The pose or path a parameter value gives (``local`` of an output reference)."""
    if isinstance(value, dict) and "output_of" in value:
        value = value.get("local")
    if isinstance(value, list):
        return [Pose.coerce(p) for p in value]
    return [Pose.coerce(value)]


def _nominal(skill: dict[str, Any], cell: Cell) -> Pose | None:
    """Where the skill's part lies before it is localised (world frame): at its start in the cell
    (where it really is), turned as the recipe's localisation frame (its feature set's
    ``nominal_pose``); the ``nominal_pose`` itself for a part the cell does not lay out."""
    features = next(
        (v for v in (skill.get("parameters") or {}).values() if isinstance(v, dict) and "nominal_pose" in v), None
    )
    if features is None or not isinstance(features["nominal_pose"], dict):
        return None
    nominal = Pose.coerce(features["nominal_pose"])
    part = features.get("part", skill.get("part"))
    known = cell_part_id(part, (p.id for p in cell.parts)) if isinstance(part, str) else None
    return Pose(cell.part(known).start.position, nominal.quaternion) if known else nominal


def _frame_of(value: Any, motion: Motion, skill: dict[str, Any], nominal: dict[Any, Pose | None]) -> Pose | None:
    """The part frame a value is given in: the skill's own localisation, or the one an output
    reference takes (the referenced skill's part); None for a world pose."""
    if isinstance(value, dict) and isinstance(value.get("output_of"), dict) and "local" in value:
        return nominal.get(value["output_of"].get("order"))
    return nominal.get(skill.get("order")) if motion.framed else None


def _report(
    findings: Findings,
    path: PathParts,
    motion: Motion,
    skill: dict[str, Any],
    sweep: _Sweep,
    cell: Cell,
    frame: Pose | None,
) -> None:
    what = _what(motion, skill)
    if sweep.first_out is not None:
        findings.error(path, "unreachable-pose", _unreachable(what, sweep, cell, frame))
    if sweep.low >= MARGIN_DEG:  # also when no sample was reachable: low stays infinite
        return
    where = (
        f"{what} comes within {sweep.low:.1f} deg of the wrist singularity of the arm of cell {cell.cell!r} (A5, the "
        f"angle between axes 4 and 6, from {sweep.low:.1f} to {sweep.high:.1f} deg along the line"
    )
    jitter = cell.sim.start_jitter_m * 1000, cell.sim.start_jitter_deg
    placed = f", the part at its start in the cell and its start jitter extremes +-{jitter[0]:g} mm +-{jitter[1]:g} deg"
    where += f"{placed})" if frame is not None else ")"
    if sweep.low < SINGULAR_DEG:
        findings.error(path, "wrist-singularity", f"{where}: the controller stops there or the wrist whips; {HINT}")
    else:
        findings.warning(path, "wrist-margin", f"{where}, less than {MARGIN_DEG:g} deg of margin; {HINT}")


def _what(motion: Motion, skill: dict[str, Any]) -> str:
    label = skill.get("label") or f"skill {skill.get('order')} ({skill.get('type')}, part {skill.get('part')})"
    return f"{motion.primitive} of {label}"


def _unreachable(what: str, sweep: _Sweep, cell: Cell, frame: Pose | None) -> str:
    """The message of a PTP target or a line's sample point no posture within the joint limits reaches."""
    assert sweep.first_out is not None
    position = ", ".join(f"{v:.3f}" for v in sweep.first_out.position)
    turn = ", ".join(f"{v:.4g}" for v in sweep.first_out.quaternion)
    placed = ""
    if frame is not None:
        placed = ", the part at its start in the cell"
        if sweep.placement:
            sx, sy, sa = EXTREMES[sweep.placement - 1]
            j, angle = cell.sim.start_jitter_m * 1000, cell.sim.start_jitter_deg
            placed += f" shifted {sx * j:+g} mm in x, {sy * j:+g} mm in y and turned {sa * angle:+g} deg (its jitter)"
    if sweep.target:
        where, before = "has its target out of the reach", ""
    else:
        where, before = "leaves the reach", f"; {sweep.samples - 1} sample point(s) before it reached"
    return (
        f"{what} {where} of the arm of cell {cell.cell!r} (no posture within its joint limits) at TCP "
        f"[{position}] m, quaternion [{turn}] (robot base frame{placed}{before}): the controller refuses the motion; "
        f"{REACH_HINT}"
    )
