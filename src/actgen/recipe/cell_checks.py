"""What the cell would refuse or contradict, checked on a well-formed recipe before anything moves.

One function for ``actgen recipe validate --cell`` and ``actgen run`` (every route): the feature
sets' ``nominal_pose`` against the parts' cell starts (``nominal_check``, a warning), and every
linear motion on the cell's arm (``wrist_check``: the wrist singularity, sample points out of
reach). The motion check samples hundreds of poses through inverse kinematics (about half a
second, and 0.35 s of scipy and kinematics imports), so its findings are kept in the user cache
(``actgen.loaders.cache``) under a key of everything they depend on: the recipe's content, the
cell's content and its URDF's bytes, every model file of the library, actgen's version and the
size and time of the checking code. A hit replays the findings, each located again in the
recipe's own lines. Only a process that has not imported the checking code yet uses the cache (a
program or a test that did may have patched it); a damaged entry is ignored and rebuilt.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

from actgen import __version__
from actgen.cell import Cell
from actgen.errors import InputError, Severity
from actgen.geometry.urdf_path import resolve_urdf
from actgen.library import Library
from actgen.loaders import CACHEABLE, cache
from actgen.recipe.nominal_check import check_nominal_poses
from actgen.recipe.source import Findings, PathParts

FORMAT = 1
CHECKER = "actgen.recipe.wrist_check"
_PACKAGE = Path(__file__).resolve().parents[1]  # src/actgen
_CODE = ("recipe/wrist_check.py", "recipe/motion_trace.py", "recipe/placement.py", "cell.py", "geometry")
Record = tuple[list[str | int], str, str, str]  # JSON path parts, code, message, severity


class _Recorder(Findings):
    """Findings that also keep each one's JSON path parts, so that a cached one can be located again."""

    def __init__(self, source: str, lines: Any):
        super().__init__(source, lines)
        self.records: list[Record] = []

    def add(self, parts: PathParts, code: str, message: str, severity: Severity = Severity.ERROR) -> None:
        super().add(parts, code, message, severity)
        self.records.append((list(parts), code, message, severity.value))


def check_on_cell(library: Library, findings: Findings, data: dict[str, Any], cell: Cell) -> None:
    """Add what ``cell`` says about the well-formed recipe ``data`` to ``findings``: the motions'
    findings, then the nominal poses' (the motions' errors first: they stop a run)."""
    if len(cell.robot.home_joints) == 6:  # else no 6-axis arm (the iiwa): no motion claim, no kinematics import
        _check_motions(library, findings, data, cell)
    check_nominal_poses(findings, data, cell)


def _check_motions(library: Library, findings: Findings, data: dict[str, Any], cell: Cell) -> None:
    for parts, code, message, severity in motion_records(library, data, cell, findings):
        findings.add(parts, code, message, Severity(severity))


def motion_records(
    library: Library, data: dict[str, Any], cell: Cell, findings: Findings | None = None
) -> list[Record]:
    """``wrist_check`` of the skills of ``data`` on ``cell``'s arm, from the cache when it is there:
    each finding's JSON path parts (``skills[i].parameters.NAME``), code, message, severity."""
    key = motion_key(library, data, cell)
    records = _read(key) if key else None
    if records is None:
        from actgen.recipe.wrist_check import check_wrist  # kinematics and scipy cost 0.35 s to import

        recorder = _Recorder(findings.source if findings else "<recipe>", findings.lines if findings else None)
        check_wrist(library, recorder, data, cell)
        records = recorder.records
        if key:
            _write(key, records)
    return records


def motion_key(library: Library, data: dict[str, Any], cell: Cell) -> str | None:
    """The cache key of the motion check, or None (cache off, checker already imported, a model
    file that is not YAML, an unreadable file)."""
    if cache.cache_dir() is None or CHECKER in sys.modules:
        return None
    if not all(Path(path).suffix.lower() in CACHEABLE for path in library.files):
        return None
    digest = hashlib.blake2b(f"{__version__}\0{FORMAT}\0{_code_stamp()}\0".encode(), digest_size=20)
    try:
        digest.update(json.dumps(data, sort_keys=True, default=str).encode())
        digest.update(cell.model_dump_json().encode())
        digest.update(resolve_urdf(cell.robot.urdf).read_bytes())
        for path in library.files:
            content = Path(path).read_bytes()
            digest.update(f"\0{path}\0{len(content)}\0".encode())
            digest.update(content)
    except (OSError, ValueError, TypeError, InputError):  # an unreadable file, a URDF package not installed
        return None
    return digest.hexdigest()


def _code_stamp() -> str:
    """Size and time of every file of the checking code (an edit misses, even at one version)."""
    parts = []
    for name in _CODE:
        target = _PACKAGE / name
        for path in sorted(target.glob("*.py")) if target.is_dir() else [target]:
            info = path.stat()
            parts.append(f"{path.name}:{info.st_size}:{info.st_mtime_ns}")
    return "\n".join(parts)


def _read(key: str) -> list[Record] | None:
    """The stored findings, or None (no entry, or one that does not decode exactly)."""
    return cache.read_entry("cellcheck", key, FORMAT, "findings", _records)


def _records(body: Any) -> list[Record]:
    records = []
    for parts, code, message, severity in body:
        if not all(isinstance(p, (str, int)) for p in parts) or not isinstance(code, str):
            raise ValueError("not a finding")
        records.append((list(parts), code, str(message), Severity(severity).value))
    return records


def _write(key: str, records: list[Record]) -> None:
    cache.write_entry("cellcheck", key, FORMAT, "findings", records)
