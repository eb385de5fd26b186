"""The PC side of the robot link (``actgen.wire.support.RobotLink``): a reply that never comes ends
the call at its timeout, not later.

Goal (``GOAL`` line, goals.py; once a timed assert in tests/codegen/test_codegen_support_link.py,
which keeps asserting the error and that the call does not hang): a call with ``timeout=0.3`` to a
robot that greeted and then went silent raises within 2 s. Floor, measured in the same run: a plain
socket ``recv`` with a 0.3 s timeout on a silent loopback connection (what the operating system
itself takes to give up). Run: .venv/bin/python benchmarks/bench_link.py
"""

from __future__ import annotations

import json
import socket
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from goals import goal, seconds  # noqa: E402  (this folder is not a package)

from actgen.cell import load_cell  # noqa: E402
from actgen.codegen.generator import config_from_cell  # noqa: E402
from actgen.languages import generate  # noqa: E402
from actgen.library import Library  # noqa: E402
from actgen.wire import protocol as p  # noqa: E402
from actgen.wire import support  # noqa: E402
from actgen.wire.skilltable import load_table, table_hash  # noqa: E402

MODELS = HERE.parent / "activity_models"
TIMEOUT_S = 0.3
GOAL_S = 2.0


def skill_table() -> tuple[dict, str]:
    """The shipped library's skill signatures and hash, as the generated controller has them."""
    files = generate(Library.load(MODELS), config=config_from_cell(load_cell(MODELS / "cells" / "iiwa_cell.yaml"))).files
    data = json.loads(files["skill_table.json"])
    return {s.id: s for s in load_table(data)}, table_hash(data)


def silent_call(signatures: dict, lib_hash: str) -> float:
    """Seconds from a move_ptp call to its timeout error, the robot having said HELLO only."""
    link = support.RobotLink(support.RobotConfig("127.0.0.1", 0, "urscript"), signatures, lib_hash).listen()
    silent = socket.create_connection(("127.0.0.1", link.port))
    silent.sendall(p.encode(p.hello(lib_hash), p.Encoding.ASCII))
    link.accept(5)
    move = next(i for i, s in signatures.items() if s.name == "move_ptp")
    began = time.perf_counter()
    try:
        link.call(move, [0.4, 0, 0.3, 3.14159, 0, 0, 0.5], timeout=TIMEOUT_S)
    except support.RunError as error:
        assert f"within {TIMEOUT_S:g} s" in str(error), error
    else:
        raise AssertionError("a silent robot's call returned")
    took = time.perf_counter() - began
    link.close()
    silent.close()
    return took


def socket_floor() -> float:
    """Seconds a plain ``recv`` with the same timeout takes on a silent loopback connection."""
    with socket.create_server(("127.0.0.1", 0)) as server:
        client = socket.create_connection(server.getsockname())
        peer, _ = server.accept()
        peer.settimeout(TIMEOUT_S)
        began = time.perf_counter()
        try:
            peer.recv(1)
        except TimeoutError:
            pass
        took = time.perf_counter() - began
        peer.close()
        client.close()
    return took


def main() -> None:
    signatures, lib_hash = skill_table()
    took = min(silent_call(signatures, lib_hash) for _ in range(3))
    floor = min(socket_floor() for _ in range(3))
    goal(f"robot link: a silent robot's call with timeout {TIMEOUT_S:g} s raises", seconds(took),
         f"{seconds(floor)} (a socket recv with the same timeout)", took / floor, f"< {GOAL_S:g} s", took < GOAL_S)


if __name__ == "__main__":
    main()
