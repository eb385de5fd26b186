"""Shared printing for commands: diagnostics as ``file:line: element "id": message``, JSON.

JSON is compact by default (the stdlib encoder is in C only without ``indent``: pretty printing a
100,000-event trace took longer than running it); ``--pretty`` indents it for reading. A value
that is an iterator (a run's events) is written in batches as it is produced, never held whole.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Iterable, Iterator
from itertools import islice

from actgen.errors import Diagnostic, printable
from actgen.loaders.limited import read_limited

TYPE_CHECKING = False  # (typing.TYPE_CHECKING without importing typing: start-up time)
if TYPE_CHECKING:
    from typing import Any, TextIO

_BATCH = 4096
_pretty = False  # set once per command from the global --pretty option


def set_pretty(pretty: bool) -> None:
    """Whether ``print_json`` indents (the ``--pretty`` option every command takes)."""
    global _pretty
    _pretty = bool(pretty)


class SourceLines:
    """The lines of the files diagnostics point at, each file read once (it was read per
    diagnostic: 100,000 warnings in one file read it 100,000 times)."""

    def __init__(self) -> None:
        self._files: dict[str, list[bytes] | None] = {}

    def line(self, diagnostic: Diagnostic) -> str | None:
        location = diagnostic.location
        if not location.file or location.line is None:
            return None
        lines = self._files.get(location.file, ())
        if lines == ():
            try:  # within the input limit; a FIFO or device is never read
                lines = read_limited(location.file).split(b"\n")
            except OSError:
                lines = None
            self._files[location.file] = lines
        if lines is None or not 0 < location.line <= len(lines):
            return None
        return printable(lines[location.line - 1].decode("utf-8", errors="replace").rstrip("\r")[:200])


def print_diagnostics(
    diagnostics: Iterable[Diagnostic], stream: TextIO | None = None, show_source: bool = True
) -> None:
    stream = stream or sys.stdout
    sources = SourceLines()
    for diagnostic in diagnostics:
        print(diagnostic.format(), file=stream)
        text = sources.line(diagnostic) if show_source else None
        if text is not None and text.strip():
            print(f"    {text.strip()}", file=stream)


def print_json(payload: Any, stream: TextIO | None = None, pretty: bool | None = None) -> None:
    """``payload`` as JSON and a newline; iterator values of a top-level dict are streamed."""
    stream = stream or sys.stdout
    pretty = _pretty if pretty is None else pretty
    if pretty:
        if isinstance(payload, dict):
            payload = {k: list(v) if isinstance(v, Iterator) else v for k, v in payload.items()}
        json.dump(payload, stream, indent=2, default=str)
    elif isinstance(payload, dict) and any(isinstance(v, Iterator) for v in payload.values()):
        _streamed(payload, stream)
    else:
        stream.write(json.dumps(payload, separators=(",", ":"), default=str))
    stream.write("\n")


def _batches(items: Iterator) -> Iterator[list]:
    while batch := list(islice(items, _BATCH)):
        yield batch


def _streamed(payload: dict, stream: TextIO) -> None:
    encode = json.JSONEncoder(separators=(",", ":"), default=str).encode
    stream.write("{")
    for number, (key, value) in enumerate(payload.items()):
        stream.write(("," if number else "") + encode(str(key)) + ":")
        if not isinstance(value, Iterator):
            stream.write(encode(value))
            continue
        stream.write("[")
        first = True
        encoded = getattr(value, "encoded", None)  # items that come as JSON text (semantics.trace.EventStream)
        pieces = encoded(_BATCH) if encoded else (encode(batch)[1:-1] for batch in _batches(value))
        for piece in pieces:
            if piece:
                stream.write(("" if first else ",") + piece)
                first = False
        stream.write("]")
    stream.write("}")
