"""A recipe's expected part pose (a feature set's ``nominal_pose``) against where the cell lays the part.

The recipe's part-frame poses were written for a part expected at ``nominal_pose``; the dry cell
reports exactly that pose as the localisation result, the pybullet cell (and a real camera)
reports where the part is: its cell ``start``, shifted and turned by the start jitter. A nominal
pose farther from the start than the jitter can move the part was written for another layout:
a dry run then rehearses poses the real run never goes to, and the localisation takes the sign
of the part's x axis from a turn the part never has (``docs/cell.md``, "Localisation frame").

The tolerance is the cell's own: how far the start jitter can move the part (its corner,
``sqrt(2) * start_jitter_m`` in x and y, and ``start_jitter_deg`` about z; nothing for a part
with ``jitter: false``) plus the accuracy a localised pick and place is held to (the cell's
``tolerance``, 2 mm and 2 degrees in the shipped cells). Orientations are compared modulo the
turns the localisation cannot tell apart: a box's half turn about z, any turn about a
cylinder's axis.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from actgen.cell import Cell, PartSpec
from actgen.geometry.pose import Pose
from actgen.recipe.placement import cell_part_id
from actgen.recipe.source import Findings

HINT = "write the part's cell start as its nominal_pose, or lay the part out in the cell where the recipe expects it"


def check_nominal_poses(findings: Findings, data: dict[str, Any], cell: Cell) -> None:
    """Warn for every feature set whose ``nominal_pose`` is farther from its part's cell start
    than the cell's start jitter and localisation tolerance allow."""
    known = [p.id for p in cell.parts]
    for index, skill in enumerate(data.get("skills", [])):
        parameters = skill.get("parameters") if isinstance(skill, dict) else None
        for name, value in (parameters or {}).items():
            if not isinstance(value, dict) or not isinstance(value.get("nominal_pose"), dict):
                continue
            part = value.get("part", skill.get("part"))
            cell_id = cell_part_id(part, known) if isinstance(part, str) else None
            if cell_id is None:
                continue
            spec = cell.part(cell_id)
            message = _disagreement(Pose.coerce(value["nominal_pose"]), spec, cell)
            if message:
                findings.warning(
                    ["skills", index, "parameters", name, "nominal_pose"],
                    "nominal-pose",
                    f"skill {skill.get('order')} ({skill.get('type')}): the nominal_pose of part {part} {message}",
                )


def tolerance(spec: PartSpec, cell: Cell) -> tuple[float, float]:
    """(metres, degrees) a nominal pose may differ from the part's start: jitter plus accuracy."""
    jitter_m = math.sqrt(2.0) * cell.sim.start_jitter_m if spec.jitter else 0.0
    jitter_deg = cell.sim.start_jitter_deg if spec.jitter else 0.0
    return jitter_m + cell.tolerance.position_mm / 1000.0, jitter_deg + cell.tolerance.orientation_deg


def _disagreement(nominal: Pose, spec: PartSpec, cell: Cell) -> str | None:
    start = Pose(spec.start.position, spec.start.quaternion)
    distance = float(np.linalg.norm(np.subtract(nominal.position, start.position)))
    angle = _turn_deg(nominal, start, spec.shape)
    limit_m, limit_deg = tolerance(spec, cell)
    if distance <= limit_m and angle <= limit_deg:
        return None
    return (
        f"({_pose_text(nominal)}) is {distance * 1000:.1f} mm and {angle:.1f} deg from its start in cell "
        f"{cell.cell!r} ({_pose_text(start)}); the cell's start jitter and localisation tolerance allow "
        f"{limit_m * 1000:.1f} mm and {limit_deg:.1f} deg: a dry run rehearses poses the cell never has; {HINT}"
    )


def _turn_deg(a: Pose, b: Pose, shape: str) -> float:
    """The angle between two part orientations, modulo what the localisation cannot tell apart."""
    if shape == "cylinder":
        cosine = abs(float(a.rotation[:, 2] @ b.rotation[:, 2]))
        return math.degrees(math.acos(min(1.0, cosine)))
    half_turn = Pose((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    return min(math.degrees(a.distance_to(turned)[1]) for turned in (b, b * half_turn))


def _pose_text(pose: Pose) -> str:
    position = ", ".join(f"{v:.3f}" for v in pose.position)
    turn = ", ".join(f"{v:.4g}" for v in pose.quaternion)
    return f"position [{position}] m, quaternion [{turn}]"
