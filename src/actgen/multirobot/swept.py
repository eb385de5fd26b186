"""The volume a robot's links sweep along a step's motions, tested against the zone boxes.

The joint path is the one the cell's arm takes: a PTP target is solved by IK from the joints the
arm has (the nearest solution, as the arm's controller does) and the joints move on a straight line
in joint space; a LIN target is cut into Cartesian waypoints exactly as the arm plans it (every
``lin_step_m``, orientation slerped) and each solved from the previous. Between two joint knots
the capsules (``links``) are sampled so densely that no point of a link moves more than ``step``
between samples: a joint turning by ``dq`` moves a point at most ``dq`` times its distance from
the axis, bounded by the link lengths along the chain (``RobotBody.reach``). Every capsule is then
grown by ``step / 2`` (any posture between two samples is that close to one of them), so the
sampled test contains the continuous sweep: **the occupation is an over-approximation**, never an
under-approximation of where the links go. Capsule-box distance is a golden-section search on the
convex distance along the segment, taken as its lower bound.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from actgen.errors import InputError
from actgen.geometry.kinematics import solutions, solve
from actgen.geometry.rotation import (
    matrix_to_quaternion,
    quaternion_multiply,
    quaternion_to_matrix,
    quaternion_to_rotvec,
    rotvec_to_quaternion,
)
from actgen.multirobot.links import RobotBody

GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
SEARCH_ROUNDS = 48  # the bracket shrinks to 0.618**48 (1e-10) of the segment
TURN_STEP_RAD = 0.05  # the arm's LIN planner: a waypoint at least every 0.05 rad of tool turn


@dataclass(frozen=True)
class Motion:
    """``ptp`` to one target, or ``lin`` through targets: TCP poses (4x4) in the robot's base frame."""

    kind: str
    targets: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class Sweep:
    """What one step's motions do: the zones any link entered, the zones its last posture is in,
    that posture, and the TCP's positions at the targets (cell frame)."""

    zones: frozenset[str]
    rests: frozenset[str]
    end: tuple[float, ...]
    tcp: tuple[tuple[float, float, float], ...]
    samples: int
    volume: tuple[np.ndarray, np.ndarray, np.ndarray]  # the sampled capsules (a, b, radius), cell frame
    standing: tuple[np.ndarray, np.ndarray, np.ndarray]  # the capsules of the last posture


def capsules_hit_box(
    a: np.ndarray, b: np.ndarray, radius: np.ndarray, low: Sequence[float], high: Sequence[float]
) -> bool:
    """Whether any capsule (segment ``a[i]``-``b[i]``, ``radius[i]``) meets the box: bounding boxes
    first (disjoint: no), a segment inside or through the box (yes), the distance for the rest."""
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    near = np.all((np.minimum(a, b) - radius[:, None] <= high) & (np.maximum(a, b) + radius[:, None] >= low), axis=1)
    if not np.any(near):
        return False
    a, b, radius = a[near], b[near], radius[near]
    inside = np.all((a >= low) & (a <= high), axis=1) | np.all((b >= low) & (b <= high), axis=1)
    return bool(np.any(inside) or np.any(segment_box_distance(a, b, low, high) <= radius))


def segment_box_distance(a: np.ndarray, b: np.ndarray, low: Sequence[float], high: Sequence[float]) -> np.ndarray:
    """A lower bound (within 1e-9 of exact) on the distance of each segment ``a[i]``-``b[i]`` to the box."""
    low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
    d = b - a

    def f(t: np.ndarray) -> np.ndarray:
        p = a + t[:, None] * d
        return np.linalg.norm(np.maximum(np.maximum(low - p, p - high), 0.0), axis=1)

    lo, hi = np.zeros(len(a)), np.ones(len(a))
    x1, x2 = hi - GOLDEN, lo + GOLDEN
    f1, f2 = f(x1), f(x2)
    for _ in range(SEARCH_ROUNDS):
        left = f1 <= f2  # convex: the minimum is in [lo, x2]
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
        new1, new2 = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
        x1, x2 = new1, new2
        f1, f2 = f(x1), f(x2)
    best = np.minimum(np.minimum(f1, f2), np.minimum(f(np.zeros(len(a))), f(np.ones(len(a)))))
    return np.maximum(best - np.linalg.norm(d, axis=1) * (hi - lo), 0.0)


def joint_knots(body: RobotBody, start: np.ndarray, motion: Motion, lin_step: float, home: np.ndarray) -> list:
    """The joint postures the arm passes through, joint-linear between consecutive ones."""
    knots, q = [start], start
    here = _tcp(body, start)
    for target in motion.targets:
        if motion.kind == "ptp":
            q = _ik(body, target, q, home)
            knots.append(q)
        else:
            length = float(np.linalg.norm(target[:3, 3] - here[:3, 3]))
            q0, q1 = _quaternion(here), _quaternion(target)
            turn = float(np.linalg.norm(quaternion_to_rotvec(quaternion_multiply(_conjugate(q0), q1))))
            count = max(1, math.ceil(max(length / lin_step, turn / TURN_STEP_RAD)))
            for i in range(1, count + 1):
                t = i / count
                waypoint = np.eye(4)
                waypoint[:3, :3] = _slerp_matrix(q0, q1, t)
                waypoint[:3, 3] = here[:3, 3] + t * (target[:3, 3] - here[:3, 3])
                q = _ik(body, waypoint, q, home)
                knots.append(q)
        here = target
    return knots


def sweep(
    body: RobotBody,
    start: Sequence[float],
    motions: Sequence[Motion],
    zones: Sequence[tuple[str, Sequence[float], Sequence[float]]],
    lin_step: float,
    home: Sequence[float],
    step: float,
) -> Sweep:
    """The zones the links enter along ``motions`` from ``start`` (joint angles), and where it ends."""
    q = np.asarray(start, dtype=float)
    knots = [q]
    for motion in motions:
        knots += joint_knots(body, knots[-1], motion, lin_step, np.asarray(home, dtype=float))[1:]
    postures = _samples(body, knots, step)
    a, b = (v.reshape(-1, 3) for v in body.batch_segments(np.array(postures)))
    radius = np.tile(body.radii() + step / 2, len(postures))
    touched = frozenset(name for name, low, high in zones if capsules_hit_box(a, b, radius, low, high))
    end_a, end_b = body.segments(knots[-1])
    rests = frozenset(name for name, low, high in zones if capsules_hit_box(end_a, end_b, body.radii(), low, high))
    tcp = tuple(_point(body.base @ t) for m in motions for t in m.targets)
    end = tuple(float(v) for v in knots[-1])
    return Sweep(touched, rests, end, tcp, len(postures), (a, b, radius), (end_a, end_b, body.radii()))


def _samples(body: RobotBody, knots: list[np.ndarray], step: float) -> list[np.ndarray]:
    """Postures along the joint-linear pieces, no link point moving more than ``step`` between two."""
    reach = body.reach()
    out = [knots[0]]
    for q0, q1 in zip(knots, knots[1:]):
        moved = float(np.max(np.abs(q1 - q0) @ reach))
        count = max(1, math.ceil(moved / step))
        out += [q0 + (i / count) * (q1 - q0) for i in range(1, count + 1)]
    return out


def _ik(body: RobotBody, tcp: np.ndarray, seed: np.ndarray, home: np.ndarray) -> np.ndarray:
    """The solution the arm's controller takes: solved from the joints it has (the nearest), else
    the nearest to them of the postures solved from home turned towards the target."""
    flange = body.flange_target(tcp)
    q = solve(body.chain, flange, seed, body.limits, iterations=300)
    if q is not None:
        return q
    found = solutions(body.chain, flange, home, body.limits)
    if found:
        return min(found, key=lambda candidate: float(np.max(np.abs(candidate - seed))))
    x, y, z = (round(float(v), 4) for v in (body.base @ tcp)[:3, 3])
    raise InputError(f"a motion target at [{x}, {y}, {z}] (cell frame) is out of the arm's reach")


def _tcp(body: RobotBody, q: np.ndarray) -> np.ndarray:
    return body.chain.flange_pose(q) @ body.tcp


def _point(matrix: np.ndarray) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in matrix[:3, 3])
    return (x, y, z)


def _quaternion(matrix: np.ndarray) -> np.ndarray:
    return matrix_to_quaternion(matrix[:3, :3], check=False)


def _conjugate(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def _slerp_matrix(q0: np.ndarray, q1: np.ndarray, t: float) -> np.ndarray:
    if float(np.dot(q0, q1)) < 0:
        q1 = -q1
    delta = quaternion_to_rotvec(quaternion_multiply(_conjugate(q0), q1))
    return quaternion_to_matrix(quaternion_multiply(q0, rotvec_to_quaternion(delta * t)))
