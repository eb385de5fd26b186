"""Each file in tests/data/invalid triggers one diagnostic, asserted by code and line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import forked_cli
from actgen.library import Library

INVALID = Path(__file__).resolve().parents[1] / "data" / "invalid"
HEADERLESS = {"empty-file.yaml": ("empty-file", 1)}


def expectation(path: Path) -> tuple[str, int]:
    if path.name in HEADERLESS:
        return HEADERLESS[path.name]
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    _, _, code, line = first.split()
    return code, int(line)


CASES = sorted(INVALID.glob("*.yaml"))


def test_every_case_file_names_its_own_code():
    assert len(CASES) >= 40
    for path in CASES:
        assert expectation(path)[0] == path.stem


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_invalid_model_reports_code_at_line(path: Path):
    library = Library.load(path)
    code, line = expectation(path)
    found = [(d.code, d.location.line) for d in library.diagnostics]
    assert found[0] == (code, line), found
    assert all(d.location.file == str(path) for d in library.diagnostics)
    assert not library.ok


def test_unknown_key_lists_allowed_keys():
    library = Library.load(INVALID / "unknown-key.yaml")
    message = library.diagnostics[0].message
    assert "'knd'" in message and "allowed keys: id, kind" in message


def test_unknown_kind_lists_known_kinds():
    library = Library.load(INVALID / "unknown-kind.yaml")
    assert (
        "known kinds: initial, final, flow_final, fork, join, decision, merge, action, call, send, accept"
        in library.diagnostics[0].message
    )


def test_cli_json_reports_diagnostics_and_exit_2():
    out = forked_cli.run(
        ["validate", str(INVALID / "fork-arity.yaml"), "--json"], timeout=60
    )  # forked: python -m actgen is test_shipped_library's
    assert out.returncode == 2
    report = json.loads(out.stdout)
    assert report["diagnostics"][0] == {
        "severity": "error",
        "code": "fork-arity",
        "message": "a fork needs at least two outgoing edges, it has 1",
        "file": str(INVALID / "fork-arity.yaml"),
        "line": 6,
        "element": "split",
    }
    assert "Traceback" not in out.stderr


def test_cli_human_output_is_file_line_element():
    out = forked_cli.run(
        ["validate", str(INVALID / "join-arity.yaml")], timeout=60
    )  # forked: python -m actgen is test_shipped_library's
    assert out.returncode == 2
    assert f'{INVALID / "join-arity.yaml"}:6: element "sync": a join needs at least two incoming edges' in out.stdout
