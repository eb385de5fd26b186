"""The STEP pre-scan (numpy running sum, blanked quotes) decides exactly as the plain token loop it
replaced: the same files pass, the same files are refused, with the same line and message. The
loop is kept here as the reference; the inputs mix the characters the scan cares about."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from actgen.cad.prescan import MAX_MAGNITUDE, MAX_NESTING, prescan_step
from actgen.errors import InputError

_TOKENS = re.compile(rb"'(?:[^']|'')*'|/\*.*?\*/|[()\n]|[-+]?\d+\.\d*[eE][-+]?\d+|\d{13,}\.\d*", re.DOTALL)


def reference(name: str, data: bytes) -> str | None:
    """The former scan, token by token: the refusal's text, or None when the file passes."""
    depth, line = 0, 1
    for match in _TOKENS.finditer(data):
        token = match.group()
        first = token[:1]
        if first == b"(":
            depth += 1
            if depth > MAX_NESTING:
                return (
                    f"{name}:{line}: parentheses nested deeper than {MAX_NESTING} levels; no real STEP file does that"
                )
        elif first == b")":
            depth = max(depth - 1, 0)
        elif first == b"\n":
            line += 1
        elif first in (b"'", b"/"):
            line += token.count(b"\n")
        elif not abs(float(token)) <= MAX_MAGNITUDE:
            return f"{name}:{line}: number {token[:40].decode('ascii')} is out of range (|x| <= {MAX_MAGNITUDE:g} mm)"
    return None


def verdict(path) -> str | None:
    try:
        prescan_step(path)
    except InputError as exc:
        return str(exc)
    return None


PIECES = st.sampled_from(
    [
        b"(",
        b")",
        b"(" * 40,
        b")" * 20,
        b"\n",
        b"'",
        b"''",
        b"'a(b'",
        b"/*",
        b"*/",
        b"/* ( \n */",
        b"1.5E3",
        b"-2.E+400",
        b"1.0e20",
        b"12345678901234.5",
        b"#12",
        b"=",
        b",",
        b";",
        b" ",
        b"nan",
        b"1E5",
    ]
)


@settings(max_examples=400, deadline=5000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(PIECES, max_size=60))
def test_the_prescan_decides_as_the_token_loop(tmp_path, pieces):
    data = b"ISO-10303-21;\n" + b"".join(pieces)
    path = tmp_path / "mixed.step"
    path.write_bytes(data)
    assert verdict(path) == reference(str(path), data)


@pytest.mark.parametrize(
    "body, line",
    [
        (b"\n" * 5 + b"(" * (MAX_NESTING + 1), 6),  # the first parenthesis too deep, on line 6
        (b")" * 10 + b"(" * MAX_NESTING, None),  # stray closers do not take the depth below 0 ...
        (b")" * 10 + b"(" * (MAX_NESTING + 1), 1),  # ... so they do not hide a deep nesting either
        (b"'" + b"(" * 100 + b"'\n(1.0E999)", 2),  # quoted parentheses do not nest; the number is on line 2
        (b"/*\n\n" + b"(" * 100 + b"*/ 1.0E999", 3),  # a comment's lines count
        (b"(" * 65 + b"\n1.0E999", 1),  # two problems: the earlier in the file is named
    ],
)
def test_the_prescan_names_the_first_problem_and_its_line(tmp_path, body, line):
    path = tmp_path / "case.step"
    path.write_bytes(b"ISO-10303-21;\n" + body)
    found = verdict(path)
    assert found == reference(str(path), b"ISO-10303-21;\n" + body)
    assert (found is None) == (line is None)
    if line is not None:
        assert found.startswith(f"{path}:{line + 1}: ")
