"""The interactive HTML report: one self-contained file with the swimlane diagram, a player for
simulation traces and verification counterexamples, the Gantt chart, the findings, run results
and the generated code beside the model (``docs/report.md``)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from actgen.errors import InputError
from actgen.report.page import ReportInput, build_report

SUFFIXES = (".html", ".htm")

__all__ = ["ReportInput", "build_report", "check_html_target", "write_report"]


def check_html_target(path: str | os.PathLike) -> Path:
    """``path`` as an HTML file that can be written; checked before any work is done."""
    target = Path(path)
    if target.suffix.lower() not in SUFFIXES:
        raise InputError(f"{target}: a report is an HTML file; use a name ending in .html")
    if not target.parent.is_dir():
        raise InputError(f"{target}: directory {target.parent} does not exist")
    if target.is_dir():
        raise InputError(f"{target}: is a directory")
    return target


def write_report(spec: ReportInput, path: str | os.PathLike) -> Path:
    """Build the report and write it through a temporary file (no partial report on failure)."""
    target = check_html_target(path)
    text = build_report(spec)
    handle, temp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.chmod(temp, 0o666 & ~_umask())
        os.replace(temp, target)
    finally:
        if os.path.exists(temp):
            os.unlink(temp)
    return target


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
