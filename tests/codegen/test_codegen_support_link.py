"""The PC side of the protocol (``support.RobotLink``): keep-alive pings, reply timeouts, a robot
that vanishes mid-run, and malformed data from the robot; all in-process on loopback."""

from __future__ import annotations

import json
import re
import socket
import threading
import time

import pytest
from codegen_standin_robot import StandinRobot

from actgen.wire import protocol as p
from actgen.wire import support
from actgen.wire.skilltable import load_table, table_hash


@pytest.fixture()
def table(shipped_files):
    data = json.loads(shipped_files["skill_table.json"])
    return {s.id: s for s in load_table(data)}, table_hash(data)


def link_for(table, language="krl") -> support.RobotLink:
    signatures, lib_hash = table
    return support.RobotLink(support.RobotConfig("127.0.0.1", 0, language), signatures, lib_hash).listen()


def move_ptp_id(signatures) -> int:
    return next(i for i, s in signatures.items() if s.name == "move_ptp")


def test_idle_link_sends_keepalive_pings(table, monkeypatch):
    monkeypatch.setattr(p, "KEEPALIVE_S", 0.2)
    link = link_for(table)
    robot = StandinRobot(link.port, "krl", *table)
    robot.start()
    link.accept(5)
    deadline = time.monotonic() + 30.0  # until the robot has answered two pings (not a fixed wait)
    while robot.statuses.count(p.Status.OK) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    link.close()
    robot.join(5)
    assert robot.statuses.count(p.Status.OK) >= 2 and robot.calls == []  # pings only, no motion


def test_a_reply_that_never_comes_fails_the_call_within_its_timeout(table):
    signatures, lib_hash = table
    link = link_for(table, "urscript")
    silent = socket.create_connection(("127.0.0.1", link.port))
    silent.sendall(p.encode(p.hello(lib_hash), p.Encoding.ASCII))
    link.accept(5)
    raised: list[BaseException] = []

    def call() -> None:
        try:
            link.call(move_ptp_id(signatures), [0.4, 0, 0.3, 3.14159, 0, 0, 0.5], timeout=0.3)
        except BaseException as exc:  # noqa: BLE001 - handed to the test thread
            raised.append(exc)

    caller = threading.Thread(target=call, daemon=True)
    caller.start()
    caller.join(30)  # does not hang (how close to 0.3 s it ends: make bench, bench_link.py)
    silent.close()
    assert not caller.is_alive(), "the call waited on past its timeout"
    assert len(raised) == 1 and isinstance(raised[0], support.RunError), raised
    assert re.search(r"no reply to move_ptp \(seq 1\) from the robot within 0.3 s", str(raised[0])), raised[0]


def test_a_robot_that_disconnects_mid_run_ends_it_with_a_clear_error(table):
    signatures, lib_hash = table
    link = link_for(table, "rapid")

    def vanish():
        conn = socket.create_connection(("127.0.0.1", link.port))
        conn.sendall(p.encode(p.hello(lib_hash), p.Encoding.DELIMITED))
        conn.recv(4096)  # the first command arrives ...
        conn.close()  # ... and the robot is gone

    threading.Thread(target=vanish, daemon=True).start()
    link.accept(5)
    with pytest.raises(support.RunError, match="robot closed the connection"):
        link.call(move_ptp_id(signatures), [400, 0, 300, 0, 1, 0, 0, 0.5])
    with pytest.raises(support.RunError, match="no robot connection"):
        link.call(move_ptp_id(signatures), [400, 0, 300, 0, 1, 0, 0, 0.5])


def test_malformed_bytes_from_the_robot_close_the_link(table):
    signatures, lib_hash = table
    link = link_for(table, "urscript")

    def garbage():
        conn = socket.create_connection(("127.0.0.1", link.port))
        conn.sendall(p.encode(p.hello(lib_hash), p.Encoding.ASCII))
        conn.recv(4096)
        conn.sendall(b"(2,1,0,nan)\n")
        time.sleep(0.5)
        conn.close()

    threading.Thread(target=garbage, daemon=True).start()
    link.accept(5)
    with pytest.raises(support.RunError, match="malformed data from the robot"):
        link.call(move_ptp_id(signatures), [0.4, 0, 0.3, 3.14159, 0, 0, 0.5])


def test_parameters_that_cannot_be_sent_are_refused_before_sending(table):
    signatures, lib_hash = table
    scan = next(i for i, s in signatures.items() if s.name == "follow_path")
    ctx = support.Context(
        {}, robot=type("Link", (), {"table": signatures, "config": support.RobotConfig("h", 1, "krl"), "call": None})()
    )
    pose = {"position": [0.4, 0.0, 0.3], "quaternion": [0, 1, 0, 0]}
    with pytest.raises(support.RunError, match="33 poses; 1 to 32 can be sent"):
        ctx.robot(scan, {"speed": 0.1, "path": [pose] * 33})
    with pytest.raises(support.RunError, match="cannot encode parameters for krl"):
        ctx.robot(scan, {"speed": 0.1, "path": [{"position": [0, 0]}]})
