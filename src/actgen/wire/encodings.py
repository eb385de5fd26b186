"""How a pose travels on the wire: one ``PoseEncoding`` per encoding, registered by name.

A robot language's description names the encoding its programs read (``wire_encoding``); the
shipped three are KRL frames (mm, A/B/C degrees), URScript poses (m, rotation vector) and RAPID
poses (mm, unit quaternion w first). A plug-in language reuses one of them or registers its own
with ``register``. The conversions themselves are ``actgen.geometry.Pose``'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from actgen.errors import InputError

if TYPE_CHECKING:  # numpy (under every Pose) only when a pose is converted, not to describe an encoding
    from actgen.geometry import Pose

Vector = list[float]
ANGLE_TOL = 1e-6
QUAT_TOL = 1e-3


@dataclass(frozen=True)
class PoseEncoding:
    """One pose as ``size`` numbers: positions times ``position_scale`` per metre, then the rotation."""

    name: str
    size: int
    position_scale: float  # wire units per metre
    encode: Callable[[Pose], Sequence[float]]
    decode: Callable[[Sequence[float]], Pose]
    rotation_ok: Callable[[Sequence[float]], bool]  # the rotation part is in range (NaN fails)

    def to_values(self, pose: Any) -> Vector:
        from actgen.geometry import GeometryError, Pose

        try:
            values = self.encode(Pose.coerce(pose))
        except GeometryError as exc:
            raise ValueError(str(exc)) from None
        return [0.0 if abs(v) < 1e-12 else float(v) for v in values]

    def from_values(self, values: Sequence[float]) -> dict:
        return self.decode(list(values)).to_json()


def _krl_rotation(values: Sequence[float]) -> bool:
    a, b, c = values[3:6]
    return abs(a) <= 180 + ANGLE_TOL and abs(b) <= 90 + ANGLE_TOL and abs(c) <= 180 + ANGLE_TOL


def _rotvec_rotation(values: Sequence[float]) -> bool:
    return math.sqrt(sum(v * v for v in values[3:6])) <= math.pi + ANGLE_TOL


def _quaternion_rotation(values: Sequence[float]) -> bool:
    return abs(math.sqrt(sum(v * v for v in values[3:7])) - 1.0) <= QUAT_TOL


def _rapid_encode(pose: Pose) -> list[float]:
    rapid = pose.to_rapid()
    return [*rapid.trans, *rapid.rot]


def _decoder(method: str, shape: Callable[[Sequence[float]], Any] = list) -> Callable[[Sequence[float]], Pose]:
    def decode(values: Sequence[float]) -> Pose:
        from actgen.geometry import Pose

        return getattr(Pose, method)(shape(values))

    return decode


KRL_FRAME = PoseEncoding("krl", 6, 1000.0, lambda p: list(p.to_krl()), _decoder("from_krl"), _krl_rotation)
UR_POSE = PoseEncoding("urscript", 6, 1.0, lambda p: list(p.to_urscript()), _decoder("from_urscript"), _rotvec_rotation)
RAPID_POSE = PoseEncoding(
    "rapid", 7, 1000.0, _rapid_encode, _decoder("from_rapid", lambda v: [v[:3], v[3:7]]), _quaternion_rotation
)

ENCODINGS: dict[str, PoseEncoding] = {e.name: e for e in (KRL_FRAME, UR_POSE, RAPID_POSE)}


def register(encoding: PoseEncoding) -> PoseEncoding:
    """Add a plug-in language's own encoding; a name is registered once, with one meaning."""
    known = ENCODINGS.get(encoding.name)
    if known is not None and known != encoding:
        raise InputError(f"wire encoding {encoding.name!r} is already registered with another meaning")
    ENCODINGS[encoding.name] = encoding
    return encoding


def encoding(name: str) -> PoseEncoding:
    try:
        return ENCODINGS[name]
    except KeyError:
        raise InputError(f"unknown wire encoding {name!r} (known: {', '.join(sorted(ENCODINGS))})") from None
