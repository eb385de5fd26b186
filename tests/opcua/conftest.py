"""Servers shared by the OPC UA tests: one on the dry cell, one on the pybullet cell."""

from __future__ import annotations

import pytest
from opcua_helpers import CELL, ServerProcess


@pytest.fixture(scope="module")
def dry_server():
    """Per module, not per session: a server kept to the session's end keeps its pump threads
    alive, and later tests that fork the test process (tests/forked_cli.py) need it single-threaded."""
    server = ServerProcess("--cell", "dry")
    yield server
    assert server.stop() == 0, "".join(server.errors)[-2000:]


@pytest.fixture(scope="module")
def sim_server():
    server = ServerProcess("--cell", str(CELL), "--seed", "0")
    yield server
    assert server.stop() == 0, "".join(server.errors)[-2000:]
