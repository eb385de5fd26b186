"""A pre-scan of untrusted STEP text before OpenCascade parses it.

OCCT's STEP parser recurses once per nested parenthesis: 70,000 of them overflow its C stack and
the process dies with SIGSEGV (exit 139), which no ``try`` can catch. Real STEP files nest a few
levels (a list of lists of points at most), so the scan refuses anything deeper than
``MAX_NESTING`` and numbers OCCT would turn into Inf or NaN, each with its line. It also bounds the
file size and refuses FIFOs and devices (``read_limited``). No OCP import: it runs everywhere.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from actgen.errors import InputError
from actgen.loaders.limited import read_limited

MAX_STEP_BYTES = 512 * 1024 * 1024
MAX_NESTING = 64
MAX_MAGNITUDE = 1e12  # millimetres (a million kilometres): beyond this a coordinate is garbage
STEP_MAGIC = b"ISO-10303-21"

# strings ('' escapes a quote) and comments: parentheses inside them do not nest
_QUOTED = re.compile(rb"'(?:[^']|'')*'|/\*.*?\*/", re.DOTALL)
# reals with an exponent, and integer parts too long for any real coordinate; tried only where a
# run of digits starts, after its sign (a match never starts inside a run where it failed at the
# run's start): a third faster than trying every digit
_SUSPECT = re.compile(rb"[-+]?(?<!\d)\d+\.\d*[eE][-+]?\d+|(?<!\d)\d{13,}\.\d*")


def prescan_step(path: str | Path) -> bytes:
    """The bytes of a STEP file that is safe to hand to OCCT; ``InputError`` with a line if not.

    One pass in C per question, not a Python loop over every parenthesis (0.5 s for a 2,000-part
    assembly): quoted text is blanked (same length, so offsets stay), the nesting depth is a
    running sum of the parentheses in numpy, and lines are counted only for the message."""
    name = str(path)
    try:
        data = read_limited(path, MAX_STEP_BYTES)
    except OSError as exc:
        raise InputError(f"{name}: cannot read STEP file: {exc.strerror or exc}") from None
    if not data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(STEP_MAGIC):
        raise InputError(f"{name}:1: not a STEP file (ISO 10303-21 files start with 'ISO-10303-21;')")
    plain = _QUOTED.sub(lambda m: b" " * len(m.group()), data)
    problems = [p for p in (_too_deep(plain), _out_of_range(plain)) if p is not None]
    if problems:
        offset, message = min(problems)
        line = data.count(b"\n", 0, offset) + 1
        raise InputError(f"{name}:{line}: {message}")
    return data


def _too_deep(plain: bytes) -> tuple[int, str] | None:
    """The first ``(`` nested deeper than ``MAX_NESTING``; a stray ``)`` never takes the depth
    below 0 (the depth is the running sum minus its lowest point so far, when that is negative)."""
    chars = np.frombuffer(plain, dtype=np.uint8)
    where = np.flatnonzero((chars == ord("(")) | (chars == ord(")")))
    if not len(where):
        return None
    total = np.cumsum(np.where(chars[where] == ord("("), 1, -1))
    depth = total - np.minimum(np.minimum.accumulate(total), 0)
    deep = np.flatnonzero(depth > MAX_NESTING)
    if not len(deep):
        return None
    return int(where[deep[0]]), f"parentheses nested deeper than {MAX_NESTING} levels; no real STEP file does that"


def _out_of_range(plain: bytes) -> tuple[int, str] | None:
    """The first number OCCT would read as Inf, NaN or an absurd coordinate. A match holds only
    number characters, so the runs of them are found in numpy and only those that could hold one
    are searched (an exponent and four characters, or 13 digits); the first bad number's offset,
    for the message, is looked up again in the whole text only when there is one."""
    runs = np.frombuffer(plain.translate(_NUMBER_CHARS), dtype=np.uint8)
    inside = (runs != 32).astype(np.int8)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], inside, [0]))))
    starts, ends = edges[0::2], edges[1::2]
    exponents = np.concatenate(([0], np.cumsum((runs == ord("e")) | (runs == ord("E")))))
    digits = np.concatenate(([0], np.cumsum((runs >= ord("0")) & (runs <= ord("9")))))
    maybe = ((ends - starts >= 4) & (exponents[ends] > exponents[starts])) | (digits[ends] - digits[starts] >= 13)
    for start, end in zip(starts[maybe].tolist(), ends[maybe].tolist()):
        if any(not _in_range(m) for m in _SUSPECT.finditer(plain, start, end)):
            return next((m.start(), _message(m)) for m in _SUSPECT.finditer(plain) if not _in_range(m))
    return None


_NUMBER_CHARS = bytes(c if chr(c) in "0123456789.eE+-" else 32 for c in range(256))


def _in_range(match: re.Match) -> bool:
    return abs(float(match.group())) <= MAX_MAGNITUDE


def _message(match: re.Match) -> str:
    return f"number {match.group()[:40].decode('ascii')} is out of range (|x| <= {MAX_MAGNITUDE:g} mm)"
