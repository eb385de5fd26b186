"""The cell's arm as plain data (``ArmSpec``): what the PC needs to choose each target's
configuration, written into the generated task controller. Its own module, without numpy, so
that code generation and the controller's start read it without importing the kinematics
(``configuration``), which ``configurator()`` imports on first use."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from actgen.geometry.configuration import Configurator


@dataclass(frozen=True)
class ArmSpec:
    """What the PC needs of the cell's arm to choose configurations (written into the generated
    task controller, so it carries the same cell facts as the robot program it talks to)."""

    urdf: str
    flange_link: str
    home: tuple[float, ...]
    tcp_position: tuple[float, float, float]
    tcp_quaternion: tuple[float, float, float, float]  # w, x, y, z

    @classmethod
    def of(
        cls, urdf: str, flange_link: str, home: Sequence[float], position: Sequence[float], quaternion: Sequence[float]
    ) -> ArmSpec:
        """From a cell's robot (``urdf``, ``flange_link``, ``home_joints``) and tool TCP, as numbers
        or lists (the generated controller writes them as literals)."""
        x, y, z = (float(v) for v in position)
        w, qx, qy, qz = (float(v) for v in quaternion)
        return cls(str(urdf), str(flange_link), tuple(float(a) for a in home), (x, y, z), (w, qx, qy, qz))

    def configurator(self) -> Configurator:
        """The arm's configurations (its kinematics: numpy, the URDF read once per process)."""
        from actgen.geometry.configuration import _configurator

        return _configurator(self)
