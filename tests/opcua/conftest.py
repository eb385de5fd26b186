"""Servers shared by the OPC UA tests: one on the dry cell, one on the pybullet cell."""

from __future__ import annotations

import pytest
from opcua_helpers import CELL, ServerProcess

_running: dict[str, ServerProcess] = {}  # the dry server, while consecutive tests use it


@pytest.fixture
def dry_server():
    """One dry server for a run of consecutive tests that use it (test_opcua_docs.py, then
    test_opcua_dry.py: each server start pays asyncua's standard address space, ~2 s of CPU), stopped
    as soon as the next test does not use it (``pytest_runtest_teardown``): a server kept to the
    session's end keeps its pump threads alive, and later tests that fork the test process
    (tests/forked_cli.py) need it single-threaded."""
    if "dry" not in _running:
        _running["dry"] = ServerProcess("--cell", "dry")
    return _running["dry"]


def pytest_runtest_teardown(item, nextitem):
    if "dry" in _running and (nextitem is None or "dry_server" not in nextitem.fixturenames):
        server = _running.pop("dry")
        assert server.stop() == 0, "".join(server.errors)[-2000:]


@pytest.fixture(scope="module")
def sim_server():
    server = ServerProcess("--cell", str(CELL), "--seed", "0")
    yield server
    assert server.stop() == 0, "".join(server.errors)[-2000:]
