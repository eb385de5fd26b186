"""One error hierarchy and the diagnostic record every checker reports in.

Errors a user can act on name a file, a line and an element, as Jinja2's
``TemplateSyntaxError`` does; the CLI prints them without a traceback.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from enum import Enum

from actgen.records import Record, frozen


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"  # information about a choice actgen made; never a problem to fix


@frozen
class SourceLocation(Record):
    """Where an element came from: a file, a line (1-based) and, for XMI, the element id."""

    __slots__ = FIELDS = ("file", "line", "xmi_id")  # slots: a model of 100,000 nodes holds one per element
    file: str
    line: int | None
    xmi_id: str | None

    def _fill(self, file: str = "", line: int | None = None, xmi_id: str | None = None) -> None:
        self.file = file
        self.line = line
        self.xmi_id = xmi_id
        self.__class__ = SourceLocation

    def __str__(self) -> str:
        if self.line is not None and self.file:
            return f"{self.file}:{self.line}"
        return self.file


_NOWHERE = SourceLocation()


@frozen
class Diagnostic(Record):
    """One problem found in a model, with a stable code tests and tools can match on."""

    __slots__ = FIELDS = ("code", "message", "location", "element", "severity", "activity", "hint")
    code: str
    message: str
    location: SourceLocation
    element: str | None
    severity: Severity
    activity: str | None  # the activity it was found in, when known (scopes checks)
    hint: str | None  # how to fix it, when a rule knows

    def _fill(
        self,
        code: str,
        message: str,
        location: SourceLocation | None = _NOWHERE,
        element: str | None = None,
        severity: Severity = Severity.ERROR,
        activity: str | None = None,
        hint: str | None = None,
    ) -> None:
        self.code = code
        self.message = message
        self.location = location
        self.element = element
        self.severity = severity
        self.activity = activity
        self.hint = hint
        self.__class__ = Diagnostic

    def format(self) -> str:
        where = str(self.location) or "actgen"  # never "<unknown>": no file means a whole-run problem
        element = f' element "{self.element}":' if self.element else ""
        tag = "" if self.severity is Severity.ERROR else f" {self.severity.value}:"
        hint = f"\n    hint: {self.hint}" if self.hint else ""
        return printable(f"{where}:{tag}{element} {self.message}{hint}")

    def to_json(self) -> dict:
        return {
            "severity": self.severity.value,
            "code": self.code,
            "message": self.message,
            "file": self.location.file,
            "line": self.location.line,
            "element": self.element,
            **({"hint": self.hint} if self.hint else {}),
        }


class ActgenError(Exception):
    """Base of every error actgen raises on purpose. ``exit_code`` is what the CLI returns."""

    exit_code = 3


class InputError(ActgenError):
    """Bad input from the user (a file, an argument, a recipe): exit code 2."""

    exit_code = 2


class RunError(ActgenError):
    """A run cannot go on: the robot refused or vanished, a device failed, a bad recipe. Every
    route raises a subclass; callers in other packages catch this base, never a subclass by name."""


class ControlSignal(ActgenError):
    """Not an error: unwinds an interpreter's frames (a loop exit, a return, a halt, a resume).
    Always caught inside the package that raises it; under the root so nothing escapes untyped."""


class ModelError(InputError):
    """One or more diagnostics that make a model unusable."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = tuple(diagnostics)
        super().__init__("\n".join(d.format() for d in self.diagnostics))


_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def printable(text: str) -> str:
    """``text`` with control characters shown as ``\\xNN``: a model file's bytes must never reach
    the user's terminal as escape sequences (a title change, a cursor move, hidden text)."""

    def escaped(match: re.Match[str]) -> str:
        code = ord(match.group())
        return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"

    return _CONTROL.sub(escaped, text)


def source_line(location: SourceLocation) -> str | None:
    """The text of the offending line, for error messages; None when it cannot be read."""
    if not location.file or location.line is None:
        return None
    try:
        with open(location.file, "rb") as handle:  # (not pathlib: validate's start-up does without it)
            for number, raw in enumerate(handle, start=1):
                if number == location.line:
                    return printable(raw.decode("utf-8", errors="replace").rstrip("\r\n")[:200])
                if number > location.line:
                    break
    except OSError:
        return None
    return None


def has_errors(diagnostics: Iterable[Diagnostic]) -> bool:
    return any(d.severity is Severity.ERROR for d in diagnostics)
