"""Where two robots can touch although no zone keeps them apart: the zone layout's own check.

The zone check proves that no two robots are inside one zone at once; that keeps them apart only
where the zones cover the places their links can meet. ``gaps`` tests it for a task: each robot's
run is cut into phases (moving through a step: the swept capsules and the zones they enter;
standing after it: the last posture's capsules and zones), and every pair of phases of two robots
whose capsules come within reach of each other must share a zone (which the zone check then
keeps exclusive, or lets both in as a declared ``together`` pair, the handover). A pair that can
touch and shares no zone is a gap: ``verify`` reports it as ``zone_gap`` with the place, so a
zone can be drawn there. Like the occupation, the test is conservative (capsules grown by the
margin and the sampling step): a gap may be a near miss, a covered layout is never a miss.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from actgen.multicell import MultiCell
from actgen.multirobot.occupancy import Occupation

Capsules = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Phase:
    occupation: Occupation
    moving: bool  # moving through the step; else standing after it (or before the first step)
    zones: frozenset[str]
    capsules: Capsules

    @property
    def text(self) -> str:
        step = self.occupation.step
        return f"{step.lane} {'in' if self.moving else 'standing after'} {step.label}"


@dataclass(frozen=True)
class Gap:
    first: Phase
    second: Phase
    point: tuple[float, float, float]  # the cell-frame point between the nearest capsules
    depth: float  # how far the grown capsules overlap (m)


def phases(found: Mapping[tuple[str, ...], Occupation]) -> dict[str, list[Phase]]:
    """Each robot lane's phases in order."""
    out: dict[str, list[Phase]] = {}
    for occupation in found.values():
        mine = out.setdefault(occupation.step.lane, [])
        if not mine and occupation.standing is not None:
            mine.append(Phase(occupation, False, occupation.before, occupation.standing.standing))
        if occupation.sweep is None:
            continue
        mine.append(Phase(occupation, True, occupation.zones, occupation.sweep.volume))
        mine.append(Phase(occupation, False, occupation.rests, occupation.sweep.standing))
    return out


def gaps(found: Mapping[tuple[str, ...], Occupation], cell: MultiCell) -> list[Gap]:
    """Phase pairs of two robots that can touch and share no zone (the first per pair of steps).
    A declared ``together`` pair (the handover halves) is close by design, kept in step by its
    signals: exempt."""
    together = {frozenset(pair) for zone in cell.zones for pair in zone.together}
    lanes = phases(found)
    names = sorted(lanes)
    out, seen = [], set()
    for i, lane in enumerate(names):
        for other in names[i + 1 :]:
            for x in lanes[lane]:
                for y in lanes[other]:
                    key = (x.occupation.step.path, y.occupation.step.path)
                    groups = frozenset((x.occupation.step.group, y.occupation.step.group))
                    if x.zones & y.zones or key in seen or groups in together:
                        continue
                    hit = nearest(x.capsules, y.capsules)
                    if hit is not None:
                        seen.add(key)
                        out.append(Gap(x, y, *hit))
    return out


def nearest(first: Capsules, second: Capsules) -> tuple[tuple[float, float, float], float] | None:
    """Where two capsule sets overlap most (midpoint of the nearest segment points, overlap depth),
    or None when they do not meet."""
    a1, b1, r1 = first
    a2, b2, r2 = second
    lo1, hi1 = np.minimum(a1, b1) - r1[:, None], np.maximum(a1, b1) + r1[:, None]
    lo2, hi2 = np.minimum(a2, b2) - r2[:, None], np.maximum(a2, b2) + r2[:, None]
    if np.any(lo1.min(0) > hi2.max(0)) or np.any(lo2.min(0) > hi1.max(0)):
        return None
    keep1 = np.all((lo1 <= hi2.max(0)) & (hi1 >= lo2.min(0)), axis=1)
    keep2 = np.all((lo2 <= hi1.max(0)) & (hi2 >= lo1.min(0)), axis=1)
    i1, i2 = np.nonzero(keep1)[0], np.nonzero(keep2)[0]
    if not len(i1) or not len(i2):
        return None
    pairs = np.all((lo1[i1, None] <= hi2[None, i2]) & (hi1[i1, None] >= lo2[None, i2]), axis=2)
    p, q = np.nonzero(pairs)
    if not len(p):
        return None
    p, q = i1[p], i2[q]
    c1, c2 = segment_closest(a1[p], b1[p], a2[q], b2[q])
    depth = r1[p] + r2[q] - np.linalg.norm(c1 - c2, axis=1)
    k = int(np.argmax(depth))
    if depth[k] < 0:
        return None
    x, y, z = (float(v) for v in (c1[k] + c2[k]) / 2)
    return (x, y, z), float(depth[k])


def segment_closest(a1: np.ndarray, b1: np.ndarray, a2: np.ndarray, b2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closest points of segment pairs a1[i]-b1[i], a2[i]-b2[i] (Ericson, Real-Time Collision
    Detection 5.1.9, vectorised; degenerate segments are points)."""
    d1, d2, r = b1 - a1, b2 - a2, a1 - a2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    eps = 1e-12
    denom = a * e - b * b
    safe_a, safe_e = np.where(a > eps, a, 1.0), np.where(e > eps, e, 1.0)
    s = np.where(denom > eps, np.clip((b * f - c * e) / np.where(denom > eps, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / safe_e
    s = np.where(t < 0, np.clip(-c / safe_a, 0.0, 1.0), np.where(t > 1, np.clip((b - c) / safe_a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    # a point first segment: s = 0, t from the point; a point second segment: t = 0, s from the point
    s = np.where(a <= eps, 0.0, np.where(e <= eps, np.clip(-c / safe_a, 0.0, 1.0), s))
    t = np.where(e <= eps, 0.0, np.where(a <= eps, np.clip(f / safe_e, 0.0, 1.0), t))
    return a1 + s[:, None] * d1, a2 + t[:, None] * d2
