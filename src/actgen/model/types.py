"""The closed vocabulary of value types that parameters, outputs and pins may carry.

Type names are what model authors write (``Pose``, ``float``, ``bool`` ...); UML primitive type
names from XMI (``Real``, ``Integer``, ``Boolean``, ``String``) are accepted as aliases.
"""

from __future__ import annotations

import math
from enum import Enum

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any


class ValueType(str, Enum):
    POSE = "Pose"
    POSE_LIST = "PoseList"
    FLOAT = "float"
    INT = "int"
    BOOL = "bool"
    STR = "str"
    POINT_CLOUD = "PointCloud"
    FEATURES = "FeatureSet"
    JOINTS = "Joints"
    ANY = "any"


ALIASES: dict[str, ValueType] = {
    "pose": ValueType.POSE,
    "frame": ValueType.POSE,
    "poselist": ValueType.POSE_LIST,
    "path": ValueType.POSE_LIST,
    "float": ValueType.FLOAT,
    "real": ValueType.FLOAT,
    "double": ValueType.FLOAT,
    "number": ValueType.FLOAT,
    "int": ValueType.INT,
    "integer": ValueType.INT,
    "unlimitednatural": ValueType.INT,
    "bool": ValueType.BOOL,
    "boolean": ValueType.BOOL,
    "str": ValueType.STR,
    "string": ValueType.STR,
    "pointcloud": ValueType.POINT_CLOUD,
    "featureset": ValueType.FEATURES,
    "features": ValueType.FEATURES,
    "joints": ValueType.JOINTS,
    "any": ValueType.ANY,
}


def known_type_names() -> list[str]:
    return [t.value for t in ValueType]


def parse_type(name: str) -> ValueType | None:
    """The type a model author meant, or None when the name is not a known type."""
    return ALIASES.get(str(name).strip().lower())


def value_matches(value: Any, expected: ValueType) -> bool:
    """Whether a literal from a model or recipe fits a declared type (pose shape included)."""
    if expected is ValueType.ANY:
        return True
    if expected is ValueType.BOOL:
        return isinstance(value, bool)
    if expected is ValueType.INT:
        return isinstance(value, int) and not isinstance(value, bool)
    if expected is ValueType.FLOAT:
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if expected is ValueType.STR:
        return isinstance(value, str)
    if expected is ValueType.POSE:
        return is_pose_literal(value)
    if expected is ValueType.POSE_LIST:
        return isinstance(value, (list, tuple)) and all(is_pose_literal(v) for v in value)
    if expected is ValueType.JOINTS:
        return isinstance(value, (list, tuple)) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value
        )
    return True  # point clouds and feature sets are produced at run time, never literals


def is_pose_literal(value: Any) -> bool:
    """A pose written in a model or recipe: ``{position: [x,y,z], quaternion: [w,x,y,z]}`` (m)."""
    if not isinstance(value, dict):
        return False
    position = value.get("position")
    quaternion = value.get("quaternion", [1.0, 0.0, 0.0, 0.0])
    return _finite_vector(position, 3) and _finite_vector(quaternion, 4)


def _finite_vector(value: Any, length: int) -> bool:
    return (
        isinstance(value, (list, tuple))
        and len(value) == length
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    )
