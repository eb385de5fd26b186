"""A robot program's interpreter set up as the cell file says the robot's controller is set up.

The arm (the cell's URDF) makes KRL check every Cartesian PTP's Status and RAPID every MoveJ's
robconf under ``ConfJ \\On``; KRL also gets its taught TOOL_DATA / BASE_DATA entries. The one-robot
cell process and the two-robot run both take their options here, so neither controller is laxer.
"""

from __future__ import annotations

from typing import Any

from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.geometry.kinematics import arm_of
from actgen.languages.krl.runtime import taught_frames

CONFIGURATION_CHECKED = ("krl", "rapid")  # the languages whose controllers check a target's configuration


def controller_options(cell: Any, language: str) -> dict[str, Any]:
    """``ProgramRun`` keyword options for ``language``'s program on ``cell``'s robot (a one-robot
    cell, or one robot's view of a multi-robot cell)."""
    options: dict[str, Any] = {}
    if language in CONFIGURATION_CHECKED:
        try:
            options["arm"] = arm_of(cell.robot.urdf, cell.robot.flange_link, cell.robot.home_joints)
        except InputError:  # a URDF this reader cannot take: the program runs without configuration checks
            options["arm"] = None
    if language == "krl":
        lane = next((d for d in cell.deployment.values() if d.controller.value == "krl"), None)
        options.update(taught_frames(lane, Pose(tuple(cell.tool.tcp.position), tuple(cell.tool.tcp.quaternion))))
    return options
