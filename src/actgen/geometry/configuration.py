"""The arm configuration the PC sends with each Cartesian target (RAPID ``confdata``).

A TCP pose is reached in several configurations, and RAPID's ``MoveJ`` under ``ConfJ \\On`` goes
only to the one its robtarget names (``cf1``, ``cf4``, ``cf6`` the quadrants of axes 1, 4, 6, and
``cfx``) or stops before moving. The quadrants of axes 1, 4 and 6 change across a cell's
workspace, so no fixed configuration fits every target: the PC, which knows the cell's arm (URDF,
flange, work posture, tool), solves each target and sends the configuration of the solution
nearest the work posture (``robot.home_joints``, where the arm works from), chosen among the same
solutions (``kinematics.solutions``) the RAPID interpreter checks a robtarget against. A pose the
arm cannot reach within its joint limits is refused here, before anything is sent.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from actgen.errors import InputError
from actgen.geometry.armspec import ArmSpec
from actgen.geometry.kinematics import Arm, abb_confdata, arm_of, pose_matrix, quadrant
from actgen.geometry.pose import Pose
from actgen.geometry.rotation import GeometryError

Confdata = tuple[int, int, int, int]
MAX_KNOWN = 4096  # poses whose configuration is kept (a recipe repeats its poses)


class Unreachable(GeometryError):
    """A target pose no posture of the arm reaches within its joint limits."""


@cache
def _configurator(spec: ArmSpec) -> Configurator:
    """One per arm and process: the URDF is read once, solutions are kept per pose."""
    tcp, arm = Pose(spec.tcp_position, spec.tcp_quaternion), None
    if len(spec.home) != 6:
        return Configurator(None, tcp, "the cell gives no 6-axis work posture (robot.home_joints)")
    try:
        arm = arm_of(spec.urdf, spec.flange_link, spec.home)
    except InputError as exc:  # the same on both sides: the generator and the PC call this
        found = Configurator(None, tcp, f"the cell's robot.urdf cannot be read for its kinematics: {exc}")
        found.unreadable = True
        return found
    return Configurator(arm, tcp, "" if arm is not None else "the cell's arm is not a 6-axis arm")


class Configurator:
    """Configurations of target poses for one arm and tool; ``arm`` None for arms that are not
    6-axis or whose URDF this reader cannot take (confdata is defined for serial 6-axis arms:
    their targets carry [0, 0, 0, 0] and the robot program does not check it, ``ConfJ \\Off``)."""

    def __init__(self, arm: Arm | None, tcp: Pose, unchecked: str = ""):
        self.arm, self.tcp = arm, tcp
        self.unchecked = unchecked  # why targets carry zeros (arm None)
        self.unreadable = False  # the URDF could not be read (the generator warns)
        self._flange_of_tcp = np.linalg.inv(pose_matrix(tcp.position, tcp.quaternion))
        self._known: dict[tuple[float, ...], Confdata] = {}

    @property
    def checked(self) -> bool:
        """True when targets are solved (a 6-axis arm), False when they carry zeros."""
        return self.arm is not None

    def posture(self, pose: Pose) -> np.ndarray:
        """The joint angles (radians) the arm takes for ``pose`` (a TCP pose, robot base frame)."""
        if self.arm is None:
            raise GeometryError("this arm is not a 6-axis arm: no configuration to solve")
        flange = pose_matrix(pose.position, pose.quaternion) @ self._flange_of_tcp
        found = self.arm.solutions(flange)
        if not found:
            position = [round(float(v), 4) for v in pose.position]
            raise Unreachable(
                f"the arm reaches TCP pose {position} m (quaternion {[round(float(v), 4) for v in pose.quaternion]}) "
                "in no posture within its joint limits"
            )
        home = np.asarray(self.arm.home, dtype=float)
        return min(found, key=lambda q: float(np.sum((q - home) ** 2)))

    def confdata(self, pose: Pose) -> Confdata:
        """``(cf1, cf4, cf6, cfx)`` of the posture ``posture(pose)`` (zeros for other arms)."""
        if self.arm is None:
            return (0, 0, 0, 0)
        key = (*pose.position, *pose.quaternion)
        if key not in self._known:
            if len(self._known) >= MAX_KNOWN:  # a long run sends many poses: keep the memory bounded
                self._known.clear()
            self._known[key] = abb_confdata(self.arm.chain, self.posture(pose))
        return self._known[key]

    def quadrant_ranges(self) -> tuple[tuple[int, int], tuple[int, int], tuple[int, int]] | None:
        """The quadrants axes 1, 4 and 6 can be in (from their joint limits): what the robot
        program accepts as ``cf1``, ``cf4``, ``cf6``; None without a 6-axis arm."""
        if self.arm is None:
            return None
        lo1, lo4, lo6 = (quadrant(self.arm.limits[i][0]) for i in (0, 3, 5))
        hi1, hi4, hi6 = (quadrant(self.arm.limits[i][1]) for i in (0, 3, 5))
        return ((lo1, hi1), (lo4, hi4), (lo6, hi6))
