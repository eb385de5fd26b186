"""Where a cell's ``robot.urdf`` is, without the kinematics (lxml): a cache key reads its bytes."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from actgen.errors import InputError


def resolve_urdf(text: str) -> Path:
    """``package://MODULE/path`` inside an installed package, a path relative to pybullet_data, or
    an absolute path (as the pybullet cell resolves a cell's ``robot.urdf``)."""
    if text.startswith("package://"):
        module, _, inner = text.removeprefix("package://").partition("/")
        spec = importlib.util.find_spec(module) if module.isidentifier() else None
        if spec is None or not spec.submodule_search_locations:
            raise InputError(f"robot.urdf {text!r}: Python package {module!r} is not installed")
        return Path(list(spec.submodule_search_locations)[0]) / inner
    path = Path(text)
    if path.is_absolute():
        return path
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / path
