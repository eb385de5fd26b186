"""A serial arm's kinematics from its URDF, and the robot configuration a controller programs.

Cartesian targets reach the same TCP pose in several arm configurations (shoulder in front or
overhead, elbow up or down, wrist flipped or not). Controllers name the one to take: KUKA with
the Status bits of an E6POS, ABB with the ``cfx`` of a robtarget's ``confdata``. The code
generator computes them here from the cell's URDF and its work posture (``robot.home_joints``),
and the KRL interpreter uses the same functions to check a PTP target as the controller does.

KUKA Status (KSS 8.x; the same definition in the Sinumerik programming manual 6FC5398-2EP40,
"STAT", which follows KUKA's): bit 0 is 1 when the wrist root point (where the A4, A5, A6 axes
meet) has a negative x in the A1 coordinate system (overhead area); bit 1 is 1 when A3 is at or
beyond the angle at which the arm is stretched (elbow up; 0 deg for robots whose A3 and A4 axes
intersect, the offset's angle otherwise); bit 2 is 1 when A5 is negative (wrist flipped). Turn
bit i is 1 when axis i+1 is negative. ABB ``cfx`` (RAPID reference, confdata, serial robots): bit
2 the wrist centre behind axis 1, bit 1 behind the lower arm (elbow down), bit 0 axis 5 negative;
``cf1``/``cf4``/``cf6`` are the quadrants floor(angle / 90 deg) of axes 1, 4 and 6.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from actgen.errors import InputError
from actgen.geometry.urdf_path import resolve_urdf  # noqa: F401  (re-exported: cells, backends, tests)

_PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False)
# vendor URDFs carry extension elements with undeclared prefixes (airo_models' UR5e: drake:...)
_LENIENT = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, huge_tree=False, recover=True)
MAX_URDF_BYTES = 4 * 1024 * 1024


@dataclass(frozen=True)
class Joint:
    name: str
    origin: np.ndarray  # 4x4: parent link frame -> joint frame at zero angle
    axis: np.ndarray  # unit vector in the joint frame


@dataclass(frozen=True)
class Chain:
    """The revolute joints from the base link to the flange, in order."""

    joints: tuple[Joint, ...]
    flange: np.ndarray  # 4x4: last joint's frame -> flange link

    def frames(self, q: Sequence[float]) -> list[np.ndarray]:
        """The frame of every joint (after its rotation), base first, then the flange."""
        if len(q) != len(self.joints):
            raise ValueError(f"{len(q)} joint angles for a {len(self.joints)}-axis arm")
        current, out = np.eye(4), []
        for joint, angle in zip(self.joints, q):
            current = current @ joint.origin @ _rotation(joint.axis, float(angle))
            out.append(current)
        out.append(current @ self.flange)
        return out

    def flange_pose(self, q: Sequence[float]) -> np.ndarray:
        return self.frames(q)[-1]


@dataclass(frozen=True)
class Arm:
    """An arm as a controller knows it: chain, joint limits and the posture it starts from."""

    chain: Chain
    limits: tuple[tuple[float, float], ...]
    home: tuple[float, ...]

    def solutions(self, flange: np.ndarray) -> list[np.ndarray]:
        return solutions(self.chain, flange, self.home, self.limits)


def arm_of(urdf: str, flange_link: str, home: Sequence[float]) -> Arm | None:
    """The 6-axis arm of a cell's robot (None for other arms: no configuration bits)."""
    path = resolve_urdf(urdf)
    chain = load_chain(path, flange_link)
    if len(chain.joints) != 6 or len(home) != 6:
        return None
    return Arm(chain, tuple(joint_limits(path, chain)), tuple(float(a) for a in home))


def pose_matrix(position: Sequence[float], quaternion: Sequence[float]) -> np.ndarray:
    """4x4 of a position and a (w, x, y, z) quaternion."""
    w, x, y, z = (float(v) for v in quaternion)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    out = np.eye(4)
    out[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    out[:3, 3] = [float(v) for v in position]
    return out


def urdf_root(path: Path, lenient: bool = False) -> etree._Element:
    """The root element of a URDF file, read safely (no entities, no network, size-limited);
    ``lenient``: read past undeclared namespace prefixes (extension elements), as pybullet does."""
    if not path.is_file() or path.stat().st_size > MAX_URDF_BYTES:
        raise InputError(f"{path}: no URDF file (or larger than {MAX_URDF_BYTES} bytes)")
    try:
        return etree.parse(str(path), _LENIENT if lenient else _PARSER).getroot()
    except etree.XMLSyntaxError as exc:
        raise InputError(f"{path}:{exc.lineno}: not a URDF this reader takes: {exc.msg}") from None


def load_chain(path: Path, flange_link: str, lenient: bool = False) -> Chain:
    """The revolute chain of a URDF from its root link to ``flange_link`` (fixed joints folded in);
    ``lenient``: read past undeclared namespace prefixes (extension elements), as pybullet does."""
    root = urdf_root(path, lenient)
    by_child = {j.find("child").get("link"): j for j in root.iter("joint") if j.find("child") is not None}
    path_joints, link = [], flange_link
    while link in by_child:
        joint = by_child[link]
        path_joints.append(joint)
        link = joint.find("parent").get("link")
    if not path_joints:
        raise InputError(f"{path}: no joint leads to the flange link {flange_link!r}")
    joints, pending = [], np.eye(4)
    for element in reversed(path_joints):
        origin = pending @ urdf_origin(element)
        if element.get("type") in ("revolute", "continuous"):
            axis = np.array(
                [
                    float(v)
                    for v in (element.find("axis").get("xyz") if element.find("axis") is not None else "1 0 0").split()
                ]
            )
            joints.append(Joint(element.get("name"), origin, axis / np.linalg.norm(axis)))
            pending = np.eye(4)
        elif element.get("type") == "fixed":
            pending = origin
        else:
            raise InputError(f"{path}: joint {element.get('name')!r} of type {element.get('type')!r} is not supported")
    return Chain(tuple(joints), pending)


def beyond_reach(chain: Chain, target: np.ndarray) -> bool:
    """True when no posture puts the flange at ``target``'s position: the joints rotate about their
    own origins, so the origins keep their distances and the flange is never farther from axis 1's
    origin than the sum of the link lengths after it."""
    reach = sum(float(np.linalg.norm(j.origin[:3, 3])) for j in chain.joints[1:]) + float(
        np.linalg.norm(chain.flange[:3, 3])
    )
    return float(np.linalg.norm(target[:3, 3] - chain.joints[0].origin[:3, 3])) > reach + 1e-9


def solve(
    chain: Chain,
    target: np.ndarray,
    seed: Sequence[float],
    limits: Sequence[tuple[float, float]] | None = None,
    iterations: int = 150,
    tolerance: float = 1e-5,
) -> np.ndarray | None:
    """Joint angles putting the flange at ``target`` (4x4), from ``seed`` by damped least squares
    on the geometric Jacobian; None when it does not converge (or leaves ``limits``), at once for a
    target farther from axis 1 than the links reach (a search of such a target took seconds)."""
    if beyond_reach(chain, target):
        return None
    q = np.array(seed, dtype=float)
    for _ in range(iterations):
        frames = chain.frames(q)
        pose = frames[-1]
        error = np.concatenate([target[:3, 3] - pose[:3, 3], _rotation_error(target[:3, :3], pose[:3, :3])])
        if np.linalg.norm(error) < tolerance:
            if limits is not None:
                q = _wrapped(q, limits)
                if any(not lo - 1e-9 <= a <= hi + 1e-9 for a, (lo, hi) in zip(q, limits)):
                    return None
            return q
        jacobian = _jacobian(chain, frames)
        damping = 1e-3
        q = q + jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + damping * np.eye(6), error)
    return None


def _jacobian(chain: Chain, frames: list[np.ndarray]) -> np.ndarray:
    """The geometric Jacobian (6 x joints) at ``frames``: the cross products of all joints in one
    call (the solver's inner loop; one ``np.cross`` per joint cost more than the rest of it)."""
    axes = np.array([frame[:3, :3] @ joint.axis for frame, joint in zip(frames, chain.joints)])
    origins = np.array([frame[:3, 3] for frame in frames[:-1]])
    jacobian = np.empty((6, len(axes)))
    jacobian[:3] = np.cross(axes, frames[-1][:3, 3] - origins).T
    jacobian[3:] = axes.T
    return jacobian


def solutions(
    chain: Chain, target: np.ndarray, home: Sequence[float], limits: Sequence[tuple[float, float]]
) -> list[np.ndarray]:
    """The distinct postures reaching ``target``: the one nearest ``home`` (solved from it; from
    the fallback seeds when that fails, preferring a solution whose shoulder is on the same side
    as home's over one reaching back overhead), the solution with the elbow mirrored about the
    stretched arm (solved from the mirrored seed), the wrist-flipped twin of each (A4 and A6 half
    a turn, A5 mirrored: exact for a spherical wrist, checked by forward kinematics), then each
    of those with axes a whole turn away where the limits allow; only those inside the limits."""
    phi = stretched_angle(chain)
    first = _first(chain, target, home, limits)
    if first is None:
        return []
    mirrored = first.copy()
    mirrored[1] += mirrored[2] - phi
    mirrored[2] = 2 * phi - mirrored[2]
    found: list[np.ndarray] = []
    for q in (first, solve(chain, target, mirrored, limits, iterations=300)):
        if q is None:
            continue
        for candidate in (q, _wrist_twin(q, limits)):
            if candidate is None or any(np.allclose(candidate, other, atol=1e-3) for other in found):
                continue
            if np.allclose(chain.flange_pose(candidate), target, atol=1e-5):
                found.append(candidate)
    return found + [turned for q in list(found) for turned in _turns(q, limits)]


def _first(
    chain: Chain, target: np.ndarray, home: Sequence[float], limits: Sequence[tuple[float, float]]
) -> np.ndarray | None:
    """The first solution from the seeds whose shoulder (wrist root in front of or behind axis 1)
    is home's; the first solution at all when none is."""
    side, fallback = _behind_axis1(chain, home), None
    for seed in _seeds(chain, target, home, limits):
        q = solve(chain, target, seed, limits, iterations=300)
        if q is not None and _behind_axis1(chain, q) == side:
            return q
        fallback = q if fallback is None else fallback
    return fallback


def _behind_axis1(chain: Chain, q: Sequence[float]) -> bool:
    frames = chain.frames(q)
    return bool((np.linalg.inv(frames[0]) @ np.append(frames[4][:3, 3], 1.0))[0] < 0)


def _turns(q: np.ndarray, limits: Sequence[tuple[float, float]]) -> list[np.ndarray]:
    """``q`` with one or more axes a whole turn away, where the limits allow (A6 of +-350 degrees
    reaches a pose at +10 and at -350 degrees: two postures, two ABB quadrants, two KUKA Turns)."""
    options = [
        [a + k * 2 * math.pi for k in (0, -1, 1) if lo - 1e-9 <= a + k * 2 * math.pi <= hi + 1e-9]
        for a, (lo, hi) in zip(q, limits)
    ]
    variants = [np.array(c) for c in itertools.product(*options)]
    return [v for v in variants if not np.allclose(v, q)]


def _seeds(
    chain: Chain, target: np.ndarray, home: Sequence[float], limits: Sequence[tuple[float, float]]
) -> list[np.ndarray]:
    """Start postures for the solver: ``home`` turned about axis 1 towards the target (so a target
    beside the robot is not reached the long way), then ``home`` itself."""
    base = np.array(home, dtype=float)
    have = chain.flange_pose(base)[:3, 3]
    turn = math.atan2(target[1, 3], target[0, 3]) - math.atan2(have[1], have[0])
    sense = float(np.sign(chain.joints[0].axis[2]) or 1.0)  # axis 1 may point down (KUKA: A1 about -z)
    seeds = []
    for extra in (0.0, 2 * math.pi, -2 * math.pi):
        seed = base.copy()
        seed[0] += sense * math.remainder(turn, 2 * math.pi) + extra
        if limits[0][0] <= seed[0] <= limits[0][1]:
            seeds.append(seed)
    # a work posture near the stretched arm (ABB's calibration posture) or a target low beside the
    # base is a poor start: the same seeds with axes 2 and 3 moved, for when those do not converge
    bent = [seed + [0.0, d2, d3, 0.0, 0.0, 0.0] for d2, d3 in ELBOW_STEPS for seed in seeds]
    decoupled = [q for q in (_decoupled(chain, target, seed) for seed in seeds[:1]) if q is not None]
    return [*seeds, base, *decoupled, *(b for b in bent if all(lo <= a <= hi for a, (lo, hi) in zip(b, limits)))]


def _decoupled(chain: Chain, target: np.ndarray, seed: np.ndarray) -> np.ndarray | None:
    """A start at a solution when the wrist is near its singularity (axis 5 near 0, where the full
    solver crawls): axes 1-3 put the wrist point (where axes 4, 5, 6 meet) in place, a small
    well-conditioned problem, then axes 4-6 are the wrist rotation's Euler angles (``_wrist``)."""
    q = np.array(seed, dtype=float)
    frames = chain.frames(q)
    want = (target @ np.linalg.inv(frames[-1]) @ np.append(frames[4][:3, 3], 1.0))[:3]
    for _ in range(100):
        frames = chain.frames(q)
        point = frames[4][:3, 3]
        error = want - point
        if np.linalg.norm(error) < 1e-7:
            q[:3] = [s + math.remainder(a - s, 2 * math.pi) for a, s in zip(q[:3], seed[:3])]
            return _wrist(chain, q, target)
        axes = [frames[i][:3, :3] @ chain.joints[i].axis for i in range(3)]
        jacobian = np.column_stack([np.cross(a, point - frames[i][:3, 3]) for i, a in enumerate(axes)])
        q[:3] += jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + 1e-4 * np.eye(3), error)
    return None


def _wrist(chain: Chain, q: np.ndarray, target: np.ndarray) -> np.ndarray | None:
    """``q`` with axes 4-6 turning the flange to ``target``: the flange rotation with axes 1-3 and
    the fixed joint rotations taken out is Rz(q4) Ry(q5) Rz(+-q6) in the basis (axis 5 x axis 4,
    axis 5, axis 4), so ZYZ Euler angles, axis 5 on the side of ``q``'s (None: not a spherical wrist)."""
    rot = [j.origin[:3, :3] for j in chain.joints[3:]]
    w4, w5, w6 = (j.axis for j in chain.joints[3:])
    before = chain.frames(q)[2][:3, :3] @ rot[0]
    b, bc = rot[1], rot[1] @ rot[2]
    u, v = b @ w5, bc @ w6
    if abs(abs(float(v @ w4)) - 1.0) > 1e-6 or abs(float(u @ w4)) > 1e-6:
        return None
    basis = np.column_stack([np.cross(u, w4), u, w4])
    m = basis.T @ before.T @ target[:3, :3] @ chain.flange[:3, :3].T @ bc.T @ basis
    beta = math.atan2(math.hypot(m[0, 2], m[1, 2]), m[2, 2])
    if math.sin(beta) > 1e-9:
        alpha, gamma = math.atan2(m[1, 2], m[0, 2]), math.atan2(m[2, 1], -m[2, 0])
    else:  # axes 4 and 6 in line: keep axis 4 where it is, axis 6 takes the rest of the turn
        alpha = float(q[3])
        gamma = math.atan2(m[1, 0], m[0, 0]) - alpha
    if q[4] < 0:
        alpha, beta, gamma = alpha + math.pi, -beta, gamma + math.pi
    out = q.copy()
    sign = 1.0 if v @ w4 > 0 else -1.0
    for i, angle in ((3, alpha), (4, beta), (5, sign * gamma)):
        out[i] = q[i] + math.remainder(angle - q[i], 2 * math.pi)
    return out


# rad added to axes 2 and 3 in the fallback seeds, nearest first
ELBOW_STEPS = sorted(
    ((d2, d3) for d2 in (-0.6, -0.3, 0.0, 0.3, 0.6) for d3 in (-0.6, -0.3, 0.0, 0.3, 0.6) if d2 or d3),
    key=lambda step: (abs(step[0]) + abs(step[1]), step),
)


def _wrapped(q: np.ndarray, limits: Sequence[tuple[float, float]]) -> np.ndarray:
    """``q`` with each angle moved by whole turns into its limits where that is possible (the
    solver may end a turn away from the same posture)."""
    out = q.copy()
    for i, (lo, hi) in enumerate(limits):
        if not lo - 1e-9 <= out[i] <= hi + 1e-9:
            turned = out[i] - 2 * math.pi * math.floor((out[i] - lo) / (2 * math.pi))
            out[i] = turned if turned <= hi + 1e-9 else out[i]
    return out


def _wrist_twin(q: np.ndarray, limits: Sequence[tuple[float, float]]) -> np.ndarray | None:
    twin = q.copy()
    for i in (3, 5):
        up, down = twin[i] + math.pi, twin[i] - math.pi
        twin[i] = up if up <= limits[i][1] and (down < limits[i][0] or abs(up) <= abs(down)) else down
    twin[4] = -twin[4]
    return twin if all(lo - 1e-9 <= a <= hi + 1e-9 for a, (lo, hi) in zip(twin, limits)) else None


def joint_limits(path: Path, chain: Chain, lenient: bool = False) -> list[tuple[float, float]]:
    """(lower, upper) of each chain joint, from the URDF's <limit> elements."""
    root = urdf_root(path, lenient)
    found = {j.get("name"): j.find("limit") for j in root.iter("joint")}
    out = []
    for joint in chain.joints:
        limit = found.get(joint.name)
        out.append(
            (float(limit.get("lower", -math.pi)), float(limit.get("upper", math.pi)))
            if limit is not None
            else (-math.pi, math.pi)
        )
    return out


def _rotation_error(want: np.ndarray, have: np.ndarray) -> np.ndarray:
    """The small rotation (axis times angle) turning ``have`` into ``want``, in the base frame."""
    delta = want @ have.T
    angle = math.acos(max(-1.0, min(1.0, (np.trace(delta) - 1) / 2)))
    if angle < 1e-9:
        return np.zeros(3)
    axis = np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0], delta[1, 0] - delta[0, 1]])
    norm = np.linalg.norm(axis)
    if norm < 1e-9:  # a half turn: any axis of the symmetric part
        w, v = np.linalg.eigh((delta + delta.T) / 2)
        axis = v[:, int(np.argmax(w))]
        norm = 1.0
    return axis / norm * angle


def kuka_status(chain: Chain, q: Sequence[float]) -> int:
    """The Status bits of a 6-axis KUKA arm in posture ``q`` (radians, KUKA axis signs)."""
    _six(chain)
    frames = chain.frames(q)
    wrist = frames[4][:3, 3]  # the A5 axis meets A4 and A6 at the wrist root point
    a1 = frames[0]
    local = np.linalg.inv(a1) @ np.append(wrist, 1.0)
    overhead = local[0] < 0
    elbow = q[2] >= stretched_angle(chain)
    flipped = q[4] < 0
    return int(overhead) | int(elbow) << 1 | int(flipped) << 2


def kuka_turn(q: Sequence[float]) -> int:
    """Turn bit i is 1 when axis i+1 is negative."""
    return sum(1 << i for i, angle in enumerate(q) if angle < 0)


def abb_confdata(chain: Chain, q: Sequence[float]) -> tuple[int, int, int, int]:
    """(cf1, cf4, cf6, cfx) of a 6-axis ABB arm in posture ``q`` (radians)."""
    _six(chain)
    frames = chain.frames(q)
    wrist = frames[4][:3, 3]
    local = np.linalg.inv(frames[0]) @ np.append(wrist, 1.0)
    behind_axis1 = local[0] < 0
    behind_lower_arm = q[2] < stretched_angle(chain)
    cfx = int(behind_axis1) << 2 | int(behind_lower_arm) << 1 | int(q[4] < 0)
    return quadrant(q[0]), quadrant(q[3]), quadrant(q[5]), cfx


def wrist_clearance(chain: Chain, q: Sequence[float]) -> float:
    """Radians between the axes of joints 4 and 6, folded into [0, pi/2]: 0 where they line up, the
    wrist singularity of a 6-axis arm (A5 = 0 of a spherical wrist, q5 = 0 or pi of a UR arm), where
    a straight-line motion needs unbounded wrist speed and controllers stop."""
    _six(chain)
    frames = chain.frames(q)
    axis4, axis6 = (frames[i][:3, :3] @ chain.joints[i].axis for i in (3, 5))
    return math.acos(min(1.0, abs(float(axis4 @ axis6))))


def quadrant(angle: float) -> int:
    """ABB's quadrant number: floor(angle / 90 degrees)."""
    return math.floor(math.degrees(angle) / 90.0 + 1e-9)


def stretched_angle(chain: Chain) -> float:
    """The axis-3 angle at which the wrist point lies on the line through axes 2 and 3 (the arm
    stretched): 0 when axes 3 and 4 intersect, the offset's angle otherwise."""
    wrist_in_3 = np.eye(4)
    for joint in chain.joints[3:5]:
        wrist_in_3 = wrist_in_3 @ joint.origin
    upper = wrist_in_3[:3, 3]  # axis 3 -> wrist point, in axis 3's frame at zero
    lower = chain.joints[2].origin[:3, 3]  # axis 2 -> axis 3, in axis 2's frame
    axis = chain.joints[2].axis
    # the angle about axis 3 that turns `upper` onto the direction of `lower`
    u = upper - axis * (upper @ axis)
    v = lower - axis * (lower @ axis)
    return math.atan2(float(np.cross(v, u) @ axis), float(u @ v)) * -1.0


def _six(chain: Chain) -> None:
    if len(chain.joints) != 6:
        raise InputError(f"robot configuration bits are defined for 6-axis arms; this one has {len(chain.joints)} axes")


def urdf_origin(element: etree._Element) -> np.ndarray:
    """The 4x4 transform of an element's <origin> (identity when it has none)."""
    origin = element.find("origin")
    xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
    rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
    out = np.eye(4)
    out[:3, :3] = _rpy(*rpy)
    out[:3, 3] = xyz
    return out


def _rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    out = np.eye(4)
    out[:3, :3] = [
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ]
    return out
