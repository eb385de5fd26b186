"""ABB RAPID: one ``.mod``; ``TEST`` dispatch, mm and w-first quaternions, named I/O signals.

Digital I/O is reached through signal variables ``do_<name>`` / ``di_<name>`` bound with
``AliasIO`` to the controller's ``DO_<n>`` / ``DI_<n>`` (numbers from the cell's io table).
Every robtarget carries the configuration of its pose (``robconf``): the PC's for wire poses,
the generator's for literals, both from ``actgen.geometry.configuration``; on a 6-axis arm
``MoveJ`` runs under ``ConfJ \\On`` (docs/codegen.md, "Robot configuration").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from actgen.codegen import ir
from actgen.codegen.backends.base import codegen_error, number, warn
from actgen.codegen.backends.robot import CaseView, RobotBackend
from actgen.errors import InputError
from actgen.wire.encodings import ABB_CONFDATA
from actgen.wire.skilltable import SlotKind
from actgen.wire.units import to_rapid

LINK_PROBE_S = 0.01  # LinkCheck's read timeout after each motion: silence means the PC is there
FRAME_TOLERANCE_MM, FRAME_TOLERANCE_DEG = 0.1, 0.01  # controller tool/wobj vs the cell: rounding only
MIN_MASS_KG = 0.001  # RAPID refuses a tool load of 0 kg (load0 holds 0.001 kg)
# a wire pose's numbers, in order, as robtarget fields (ParPose)
RAPID_POSE_FIELDS = ("trans.x", "trans.y", "trans.z", "rot.q1", "rot.q2", "rot.q3", "rot.q4") + tuple(
    f"robconf.{f}" for f in ABB_CONFDATA.fields
)


class RapidBackend(RobotBackend):
    files = (("selector.mod.j2", "{program}.mod", True),)
    selector_file = "selector.mod.j2"

    def filters(self) -> dict[str, Callable]:
        filters = super().filters()
        filters["dionum"] = self.dionum
        return filters

    def value_ref(self, index: int) -> str:
        return f"rx_v{{{index}}}"

    def pose_ref(self, index: str) -> str:
        return f"ParPose({index})"

    def pose_literal(self, value: Any) -> str:
        x, y, z, *q = to_rapid(value)
        trans = ", ".join(number(v, 4) for v in (x, y, z))
        rot = ", ".join(number(v, 8) for v in q)
        configurator = self.configurator()
        try:
            if configurator:
                from actgen.geometry.pose import Pose  # numpy: in the process that renders RAPID only

                conf = configurator.confdata(Pose.coerce(value))
            else:
                conf = (0, 0, 0, 0)
        except InputError as exc:  # the robot would stop on it: a model error, found before deployment
            raise codegen_error(f"pose literal {[float(v) for v in (x, y, z)]} mm: {exc}") from None
        return f"[[{trans}], [{rot}], [{', '.join(map(str, conf))}], [9E9, 9E9, 9E9, 9E9, 9E9, 9E9]]"

    def configurator(self) -> Any:
        """The cell's arm (None without a cell): the configuration of literal targets and the
        quadrants the program accepts (a warning when the cell's URDF cannot be read)."""
        if not hasattr(self, "_configurator"):
            arm = self.config.arm
            self._configurator = arm.configurator() if arm is not None else None
            if self._configurator is not None and self._configurator.unreadable:
                warn(
                    self.config,
                    f"RAPID targets carry no arm configuration for this cell ({self._configurator.unchecked}): "
                    "MoveJ runs ConfJ \\Off and the PC sends [0, 0, 0, 0]",
                    f"cell {self.config.cell}",
                    "robot.urdf",
                )
        return self._configurator

    def conf_ranges(self) -> list[tuple[int, int]]:
        """What ``PoseOk`` accepts as cf1, cf4, cf6, cfx: the quadrants the arm's axes 1, 4 and 6
        can take (their joint limits), cfx 0..7; the wire's general ranges without a 6-axis arm."""
        configurator = self.configurator()
        quadrants = configurator.quadrant_ranges() if configurator is not None else None
        if quadrants is None:
            return list(ABB_CONFDATA.ranges)
        return [*quadrants, ABB_CONFDATA.ranges[3]]

    def tool_literal(self) -> str:
        """A ``tooldata`` held by the robot: the cell's TCP and the tool's own load (``tool.mass``)."""
        tcp = self.config.tcp
        x, y, z, *q = to_rapid({"position": list(tcp.position), "quaternion": list(tcp.quaternion)})
        trans = ", ".join(number(v, 4) for v in (x, y, z))
        rot = ", ".join(number(v, 8) for v in q)
        cog = number(z / 2, 4)
        mass = number(max(self.config.tool_mass, MIN_MASS_KG))
        return f"[TRUE, [[{trans}], [{rot}]], [{mass}, [0, 0, {cog}], [1, 0, 0, 0], 0, 0, 0]]"

    def load_literals(self) -> dict[str, str]:
        """The part's ``loaddata`` for ``GripLoad`` (tool frame, mm: half the part below the TCP)."""
        config = self.config
        mass = max(config.part_mass, MIN_MASS_KG)
        return {"part": f"[{number(mass, 4)}, [0, 0, {number(config.part_height * 500, 3)}], [1, 0, 0, 0], 0, 0, 0]"}

    def io_out(self, name: str) -> str:
        return self.signal("do", name, super().io_out(name))

    def io_in(self, expr: ir.Expr) -> str:
        number_ = super().io_in(expr)
        return self.signal("di", str(expr.value), number_)  # type: ignore[union-attr]

    def signal(self, prefix: str, name: str, io_number: int) -> str:
        ident = self.names.ident(f"{prefix}_{name}", f"io {name}", self.config.cell)
        self.signals[ident] = f"{prefix.upper()}_{io_number}"
        return ident

    def dionum(self, expr: ir.Expr, view: CaseView) -> str:
        if isinstance(expr, ir.Lit) and isinstance(expr.value, bool):
            return "1" if expr.value else "0"
        if isinstance(expr, ir.Param) and expr.kind is SlotKind.BOOL:
            return self.value_ref(view.offsets[expr.name])
        raise codegen_error("wait_input's value must be a literal or a bool parameter in RAPID")

    def context(self) -> dict[str, Any]:
        context = super().context()
        self.signals = {}
        for io in sorted(self.config.io_outputs):
            self.io_out(io)
        for io in sorted(self.config.io_inputs):
            self.io_in(ir.Lit(io))
        context["signals"] = sorted(self.signals.items())
        context["link_probe_s"] = LINK_PROBE_S
        configurator = self.configurator()
        context["conf_on"] = configurator is not None and configurator.checked
        context["conf_ranges"] = self.conf_ranges()
        context["pose_fields"] = RAPID_POSE_FIELDS
        context["tool_name"] = self.frame_name(self.config.tool_name, "tool_name") or "tActgen"
        context["wobj_name"] = self.frame_name(self.config.wobj_name, "wobj_name") or "wobj0"
        tcp = self.config.tcp
        x, y, z, *q = to_rapid({"position": list(tcp.position), "quaternion": list(tcp.quaternion)})
        context["tcp_trans"] = [number(v, 4) for v in (x, y, z)]
        context["tcp_rot"] = [number(v, 8) for v in q]
        context["frame_tolerance_mm"] = number(FRAME_TOLERANCE_MM, 3)
        context["frame_tolerance_dot"] = number(math.cos(math.radians(FRAME_TOLERANCE_DEG) / 2), 9)
        return context

    def frame_name(self, name: str | None, field: str) -> str | None:
        """The controller's tooldata/wobjdata name from the cell, used as written: a name the
        generator would have to change could not be the controller's data, so it is an error."""
        if name is None:
            return None
        ident = self.names.ident(name, f"deployment {field}", self.config.cell)
        if ident != name:
            raise codegen_error(f"deployment {field} {name!r} is not a usable RAPID name (it would be {ident!r})")
        return ident
