"""ConfJ \\On as the controller applies it: MoveJ reaches the robtarget's programmed configuration
(quadrants of axes 1, 4, 6 and cfx, ``confdata``) or execution stops before any motion.

An axis within ``QUADRANT_TOL_DEG`` of a quadrant boundary counts as in both quadrants: a tool
pointing straight down over the plane of axis 1 has axis 4 at 0 degrees, where the sign of the
angle is rounding (the wire's six decimals, the solver's tolerance), not a configuration."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from actgen.geometry import Pose
from actgen.geometry.kinematics import Arm, abb_confdata, pose_matrix
from actgen.robotcode.errors import ProgramFault
from actgen.robotcode.values import Struct

CONF_FIELDS = ("CF1", "CF4", "CF6", "CFX")
QUADRANT_TOL_DEG = 0.01


def matches(conf: tuple[int, ...], q: Any, wanted: tuple[int, ...]) -> bool:
    """``q`` (radians, configuration ``conf``) is in the programmed configuration ``wanted``."""
    if conf[3] != wanted[3]:
        return False
    for axis, quadrant in zip((0, 3, 5), wanted[:3]):
        angle = math.degrees(float(q[axis]))
        if not 90.0 * quadrant - QUADRANT_TOL_DEG <= angle < 90.0 * (quadrant + 1) + QUADRANT_TOL_DEG:
            return False
    return True


def check_confj(arm: Arm, value: Any, target: Pose, tool: Pose) -> tuple[tuple[int, ...], list[float]] | None:
    """The programmed robconf and the axes (degrees) of the solution in it; None for a target
    without robconf; a ``config`` fault naming the configurations that do reach it otherwise."""
    robconf = value.get("ROBCONF") if isinstance(value, Struct) else None
    if not isinstance(robconf, Struct):
        return None
    wanted = tuple(int(float(robconf.values[k])) for k in CONF_FIELDS)
    tcp = pose_matrix(tool.position, tool.quaternion)
    flange = pose_matrix(target.position, target.quaternion) @ np.linalg.inv(tcp)
    found = [(abb_confdata(arm.chain, q), q) for q in arm.solutions(flange)]
    chosen = [q for conf, q in found if conf == wanted] or [q for conf, q in found if matches(conf, q, wanted)]
    if not chosen:
        offered = ", ".join(str(list(conf)) for conf, _ in found) or "none"
        raise ProgramFault(
            f"MoveJ with ConfJ \\On: the target cannot be reached in configuration {list(wanted)} "
            f"(the arm reaches it in: {offered})",
            code="config",
        )
    return wanted, [round(math.degrees(a), 3) for a in chosen[0]]
