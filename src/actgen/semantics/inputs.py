"""Start-time inputs of an activity: binding, type checks, command-line values and samples.

A parameter with a default takes it when no input names it; a missing required input, an unknown
name or a value of the wrong type is an ``InputError`` that names the parameter and its type.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

from actgen.errors import InputError
from actgen.model.elements import Activity, Parameter
from actgen.model.types import ValueType, parse_type, value_matches
from actgen.suggest import did_you_mean

IDENTITY_QUATERNION = [1.0, 0.0, 0.0, 0.0]


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def _describe(value: Any) -> str:
    return repr(value)[:80]


def check_value(activity: Activity, param: Parameter, value: Any) -> Any:
    """``value`` if it fits ``param``'s declared type (ints are accepted as floats)."""
    expected = parse_type(param.type) or ValueType.ANY
    if value is None or value_matches(value, expected):
        if (
            param.range is not None
            and isinstance(value, (int, float))
            and not isinstance(value, bool)
            and not param.range[0] <= value <= param.range[1]
        ):
            raise InputError(  # verify's "sound" covers the declared range only
                f"{param.loc}: input {param.name!r} of activity {activity.name!r} is {_describe(value)}, outside its "
                f"declared range [{param.range[0]}, {param.range[1]}]"
            )
        return float(value) if expected is ValueType.FLOAT and value is not None else value
    raise InputError(
        f"{param.loc}: input {param.name!r} of activity {activity.name!r} expects {expected.value}, got "
        f"{_describe(value)}"
    )


def bind_inputs(activity: Activity, inputs: Mapping[str, Any] | None) -> dict[str, Any]:
    """Every parameter's start value: the given input, else its default; unknown names fail."""
    inputs = dict(inputs or {})
    known = activity.parameter_map
    unknown = sorted(name for name in inputs if name not in known)
    if unknown:
        names = ", ".join(known) or "none"
        raise InputError(
            f"activity {activity.name!r} has no parameter {', '.join(map(repr, unknown))}; its parameters: {names}"
        )
    bound: dict[str, Any] = {}
    missing = []
    for param in activity.parameters:
        if param.name in inputs:
            bound[param.name] = check_value(activity, param, inputs[param.name])
        elif param.has_default:
            bound[param.name] = param.default
        else:
            missing.append(f"{param.name} ({param.type})")
    if missing:
        raise InputError(
            f"activity {activity.name!r} needs input(s) {', '.join(missing)}; on the command line give them with "
            "--input NAME=VALUE, or --sample-inputs"
        )
    return bound


def parse_assignment(activity: Activity, text: str) -> tuple[str, Any]:
    """``name=value`` from the command line; the value is read as YAML/JSON, then type-checked."""
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise InputError(f"--input {text!r}: expected NAME=VALUE")
    param = activity.parameter_map.get(name)
    if param is None:
        names = ", ".join(activity.parameter_map) or "none"
        raise InputError(
            f"--input {name}: activity {activity.name!r} has no parameter "
            f"{name!r}{did_you_mean(name, activity.parameter_map)}; "
            f"its parameters: {names}"
        )
    expected = parse_type(param.type) or ValueType.ANY
    if expected is ValueType.STR:
        return name, raw
    from actgen.loaders.yaml_tree import YamlTreeError, load_tree, plain  # PyYAML only for a value to read

    try:
        value = plain(load_tree(f"--input {name}", raw)) if raw.strip() else None
    except YamlTreeError:
        raise InputError(
            f"--input {name}: cannot read {raw[:60]!r} as a value (parameter {name!r} expects {expected.value})"
        ) from None
    if expected is ValueType.FLOAT and isinstance(value, str) and _NUMBER.fullmatch(value.strip()):
        value = float(value)  # YAML 1.1 reads "1e300" (no dot) as text; it is the number it spells
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(f"--input {name}: {raw!r} is not a finite number")
    return name, check_value(activity, param, value)


def read_inputs_file(path: str) -> dict[str, Any]:
    """A JSON or YAML mapping of parameter names to values."""
    from actgen.loaders.documents import read_yaml_mapping
    from actgen.loaders.yaml_tree import plain

    return plain(read_yaml_mapping(path, "inputs file (a mapping of parameter names to values)"))


def _sample(param: Parameter) -> Any:
    value = SAMPLES.get(parse_type(param.type) or ValueType.ANY, lambda p: None)(param)
    if (
        param.range is not None
        and isinstance(value, (int, float))
        and not isinstance(value, bool)
        and not param.range[0] <= value <= param.range[1]
    ):
        return type(value)(param.range[0])  # zero is outside the declared range: its low end
    return value


SAMPLES: dict[ValueType, Any] = {
    ValueType.POSE: lambda p: {"position": [0.0, 0.0, 0.0], "quaternion": list(IDENTITY_QUATERNION)},
    ValueType.POSE_LIST: lambda p: [],
    ValueType.FLOAT: lambda p: 0.0,
    ValueType.INT: lambda p: 0,
    ValueType.BOOL: lambda p: True,
    ValueType.STR: lambda p: "",
    ValueType.FEATURES: lambda p: {"part": p.name, "features": []},
    ValueType.JOINTS: lambda p: [],
}


def sample_inputs(activity: Activity, given: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """``given`` plus a neutral sample for every required parameter it lacks (identity poses,
    zeros, empty lists), so a model can be simulated for its timing without real data."""
    filled = dict(given or {})
    for param in activity.parameters:
        if param.name not in filled and not param.has_default:
            filled[param.name] = _sample(param)
    return filled
