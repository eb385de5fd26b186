"""Poses in each robot language's units, and packing parameters into protocol values.

Runtime poses are ``{"position": [x, y, z], "quaternion": [w, x, y, z]}`` in metres. On the wire
and in literals: KRL mm + A, B, C degrees (R = Rz(A) Ry(B) Rx(C)); URScript m + rotation vector
(rad); RAPID mm + unit quaternion q1..q4, w first, then cf1, cf4, cf6, cfx (the configuration
the PC chose for the pose, ``actgen.geometry.configuration``). The conversions themselves are
``actgen.geometry.Pose``'s; this module flattens them into protocol values.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from actgen.wire.encodings import KRL_FRAME, RAPID_POSE, UR_POSE, PoseEncoding, encoding
from actgen.wire.skilltable import Signature, SlotKind

if TYPE_CHECKING:  # numpy (under every Pose) only where a pose is converted
    from actgen.geometry import Pose

to_krl, from_krl = KRL_FRAME.to_values, KRL_FRAME.from_values
to_urscript, from_urscript = UR_POSE.to_values, UR_POSE.from_values
to_rapid, from_rapid = RAPID_POSE.to_values, RAPID_POSE.from_values


KRL_PRECISION_MM = 0.01


def float32_loss(value: float) -> float:
    """How far a number moves when stored in a 32-bit REAL (KRL, RAPID ``num``): rounded to the
    nearest float32 as numpy's ``float32`` does, without importing numpy for it."""
    try:
        stored = struct.unpack("f", struct.pack("f", value))[0]
    except OverflowError:  # beyond float32's range: the REAL overflows
        return math.inf
    return abs(stored - value)


def krl_precision_warnings(signature: Signature, values: Sequence[float]) -> list[str]:
    """Positions (mm) in KRL command values that a 32-bit REAL stores more than 0.01 mm off."""
    warnings, offset = [], 0
    for slot in signature.params:
        count = len(values) - offset if slot.kind is SlotKind.POSE_LIST else slot.size("krl")
        if slot.kind in (SlotKind.POSE, SlotKind.POSE_LIST):
            for start in range(offset, offset + count, KRL_FRAME.size):
                for axis, v in zip("XYZ", values[start : start + 3]):
                    if float32_loss(v) > KRL_PRECISION_MM:
                        warnings.append(
                            f"{signature.name}.{slot.name}: KRL REAL stores {axis} {v:.4f} mm {float32_loss(v):.4f} mm "
                            "off"
                        )
        offset += count
    return warnings


_SCALAR: dict[SlotKind, Any] = {
    SlotKind.FLOAT: float,
    SlotKind.INT: lambda v: float(int(v)),
    SlotKind.BOOL: lambda v: 1.0 if v else 0.0,
}


Configure = Callable[["Pose"], Sequence[int]]  # a TCP pose -> the configuration the robot must take


def pack(
    signature: Signature, params: Mapping[str, Any], language: str, configure: Configure | None = None
) -> list[float]:
    """PC side: the command values for ``params`` (SI poses) in the robot language's units.
    ``configure`` gives each pose's arm configuration where the encoding carries one (RAPID);
    it raises ``GeometryError`` (``Unreachable``) for a pose the arm cannot take."""
    values: list[float] = []
    wire = encoding(language)
    for slot in signature.params:
        if slot.name not in params:
            raise ValueError(f"{signature.name}: parameter {slot.name!r} has no value")
        value = params[slot.name]
        if slot.kind is SlotKind.POSE:
            values.extend(_pose_values(wire, value, configure, slot.name))
        elif slot.kind is SlotKind.POSE_LIST:
            for k, pose in enumerate(value):
                values.extend(_pose_values(wire, pose, configure, f"{slot.name}[{k}]"))
        else:
            values.append(_SCALAR[slot.kind](value))
    return values


def _pose_values(wire: PoseEncoding, value: Any, configure: Configure | None, name: str) -> list[float]:
    values = wire.to_values(value)
    if wire.configuration is not None:
        from actgen.geometry import GeometryError, Pose

        if configure is None:
            raise ValueError(
                f"{wire.name} poses carry the arm configuration ({', '.join(wire.configuration.fields)}) and this "
                "PC side has no arm to compute it (generate the task controller with --cell)"
            )
        try:
            values.extend(float(v) for v in configure(Pose.coerce(value)))
        except GeometryError as exc:
            raise type(exc)(f"{name}: {exc}") from None
    return values


def unpack(slots: Sequence, values: Sequence[float], language: str) -> dict[str, Any]:
    """Robot side (or PC side for outputs): values back into SI poses, floats, ints, bools."""
    result: dict[str, Any] = {}
    offset = 0
    wire = encoding(language)
    size, from_values = wire.size, wire.from_values  # a pose's configuration numbers are not part of it
    for slot in slots:
        if slot.kind is SlotKind.POSE:
            result[slot.name] = from_values(values[offset : offset + size])
            offset += size
        elif slot.kind is SlotKind.POSE_LIST:
            result[slot.name] = [from_values(values[i : i + size]) for i in range(offset, len(values), size)]
            offset = len(values)
        elif slot.kind is SlotKind.BOOL:
            if values[offset] not in (0.0, 1.0):  # "ok = 5" is not a yes
                raise ValueError(f"{slot.name} = {values[offset]!r} is not a bool (0 or 1)")
            result[slot.name] = values[offset] == 1.0
            offset += 1
        elif slot.kind is SlotKind.INT:
            if not float(values[offset]).is_integer():
                raise ValueError(f"{slot.name} = {values[offset]!r} is not an integer")
            result[slot.name] = int(values[offset])
            offset += 1
        else:
            result[slot.name] = float(values[offset])
            offset += 1
    return result
