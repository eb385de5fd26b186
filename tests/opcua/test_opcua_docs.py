"""docs/opcua.md's client example runs as written and prints what the page says it prints."""

from __future__ import annotations

import contextlib
import io
import re

import pytest
from opcua_helpers import ROOT

pytestmark = pytest.mark.opcua
PAGE = ROOT / "docs" / "opcua.md"


def _blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", PAGE.read_text(encoding="utf-8"), flags=re.S)


def test_the_client_example_prints_the_documented_output(dry_server, monkeypatch):
    """The example as a script in this process (asyncua is imported here already; a fresh
    interpreter paid ~1 s for it), its output captured; an exception in it fails the test."""
    (example,) = _blocks("python")
    documented = next(b for b in _blocks("text") if b.startswith("Ready -> Running"))
    monkeypatch.setenv("ACTGEN_OPCUA_URL", dry_server.url)
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(example, str(PAGE), "exec"), {"__name__": "__main__"})
    assert out.getvalue() == documented
