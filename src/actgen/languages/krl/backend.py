"""KUKA KRL: ``.src`` + ``.dat`` + EthernetKRL channel XML; ``SWITCH`` dispatch, mm and degrees.

KRL's REAL is a 32-bit float: a pose literal whose millimetres change by more than 0.01 mm when
stored that way is reported as a warning with the model element it came from.
"""

from __future__ import annotations

import math
from typing import Any

from actgen.codegen.backends.base import number, warn
from actgen.codegen.backends.robot import RobotBackend
from actgen.errors import InputError
from actgen.wire.units import KRL_PRECISION_MM, float32_loss, to_krl

FIELDS = ("X", "Y", "Z", "A", "B", "C")
FRAME_TOLERANCE_MM, FRAME_TOLERANCE_DEG = 0.1, 0.01  # TOOL_DATA/BASE_DATA vs the cell: rounding only
CONNECT_TIMEOUT_MS = 2000  # EKI_Open gives up after this (channel TIMEOUT Connect), then the selector retries


def work_status(config: Any) -> int | None:
    """The Status bits of the cell's work posture (``robot.home_joints``) from its URDF, which every
    Cartesian PTP target keeps (docs/codegen.md, "Robot configuration"); None for arms that are
    not 6-axis or cells without a home posture: their PTP targets stay FRAMEs."""
    if not config.from_cell or len(config.home_joints) != 6:
        return None
    from actgen.geometry.kinematics import kuka_status, load_chain, resolve_urdf  # numpy: 6-axis arms only

    try:
        chain = load_chain(resolve_urdf(config.robot_model), config.robot_flange)
        return kuka_status(chain, config.home_joints) if len(chain.joints) == 6 else None
    except (InputError, OSError):
        return None


class KrlBackend(RobotBackend):
    files = (
        ("selector.src.j2", "{program}.src", True),
        ("selector.dat.j2", "{program}.dat", True),
        ("channel.xml.j2", "{program}.xml", False),
    )
    selector_file = "selector.src.j2"

    def context(self) -> dict[str, Any]:
        context = super().context()
        header, data, alive = self.config.eki_flags
        context["flags"] = {"header": header, "data": data, "alive": alive}
        context["timers"] = dict(zip(("frame", "wait"), self.config.timers))
        context["connect_timeout_ms"] = CONNECT_TIMEOUT_MS
        context["irq"] = self.config.interrupt
        context["tool_number"], context["base_number"] = self.config.tool_number, self.config.base_number
        context["status"] = work_status(self.config)
        context["tool_fields"] = list(zip(FIELDS, (number(v, 4) for v in to_krl(self._tcp_json()))))
        context["frame_tolerance"] = {
            "mm": number(FRAME_TOLERANCE_MM, 3),
            "deg": number(FRAME_TOLERANCE_DEG, 3),
            "half_sin": number(math.sin(math.radians(FRAME_TOLERANCE_DEG) / 2), 9),
        }
        return context

    def _tcp_json(self) -> dict[str, list[float]]:
        tcp = self.config.tcp
        return {"position": list(tcp.position), "quaternion": list(tcp.quaternion)}

    def load_literals(self) -> dict[str, str]:
        """``$LOAD`` (flange frame, mm): the tool alone, and ``M``/``CM.Z`` while holding a part."""
        (tool_m, tool_z), (held_m, held_z) = self.loads()
        literal = "{M %s, CM {X 0.0, Y 0.0, Z %s, A 0.0, B 0.0, C 0.0}, J {X 0.0, Y 0.0, Z 0.0}}"
        return {
            "tool": literal % (number(tool_m, 4), number(tool_z * 1000, 3)),
            "tool_mass": number(tool_m, 4),
            "tool_cog": number(tool_z * 1000, 3),
            "held_mass": number(held_m, 4),
            "held_cog": number(held_z * 1000, 3),
        }

    def value_ref(self, index: int) -> str:
        return f"rx_v[{index}]"

    def pose_ref(self, index: str) -> str:
        return f"ParPose({index})"

    def pose_literal(self, value: Any) -> str:
        values = to_krl(value)
        for name, v in zip(FIELDS[:3], values[:3]):
            lost = float32_loss(v)
            if lost > KRL_PRECISION_MM:
                warn(
                    self.config,
                    f"KRL REAL (32-bit) stores {name} {v:.4f} mm with an error of {lost:.4f} mm (> {KRL_PRECISION_MM} "
                    "mm)",
                )
        return "{" + ", ".join(f"{name} {number(v, 4)}" for name, v in zip(FIELDS, values)) + "}"
