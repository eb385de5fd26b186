"""The cell's defaults as plain data: the limits the robot side accepts and the identity tool pose
(``generate`` and ``validate`` without ``--cell``).

``actgen.cell`` declares its pydantic models' defaults from these, so there is one set of numbers;
the checks and the generator read either a cell's ``LimitsSpec``/``PoseSpec`` or these (the same
attributes), and a command without a cell never imports pydantic for them (issue 21).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Limits:
    """What the robot side accepts in a command (docs/codegen.md, "Value ranges"): a KUKA LBR
    iiwa 14's, conservative for a collaborative cell. Workspace: robot base frame, metres."""

    ptp_speed: float = 1.0  # largest move_ptp speed (fraction)
    tcp_speed: float = 0.5  # largest move_lin/follow_path speed, m/s
    dwell_s: float = 60.0  # longest dwell, s
    timeout_s: float = 60.0  # longest wait_input timeout, s
    workspace_min: tuple[float, float, float] = (-1.1, -1.1, -0.02)
    workspace_max: tuple[float, float, float] = (1.1, 1.1, 1.45)


@dataclass(frozen=True)
class Pose:
    """A pose as the cell file writes it: metres, unit quaternion w first."""

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


DEFAULT_LIMITS = Limits()
IDENTITY_POSE = Pose()
