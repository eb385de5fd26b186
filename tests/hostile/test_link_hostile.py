"""The robot link: a pre-shared token in HELLO (compared in constant time), stray and hostile
clients dropped while the PC keeps listening for the real robot, and whole-message frame
deadlines on both sides that a byte-by-byte sender cannot stretch."""

from __future__ import annotations

import json
import socket
import threading
import time

import pytest
from hostile_helpers import CELL, MODELS, ROOT

from actgen.linktoken import ROBOT_TOKEN_ENV, TokenError, groups_match, token_groups
from actgen.sim.controller import VirtualController
from actgen.wire import protocol as p
from actgen.wire import support
from actgen.wire.skilltable import library_hash, load_table

TOKEN = "314159-265358-979323-846264"
GROUPS = token_groups(TOKEN)


@pytest.fixture(scope="module")
def table():
    signatures = load_table(json.loads((ROOT / "generated" / "skill_table.json").read_text()))
    return {s.id: s for s in signatures}, library_hash(signatures)


def link(table, token=TOKEN, language="krl") -> support.RobotLink:
    signatures, lib_hash = table
    return support.RobotLink(support.RobotConfig("127.0.0.1", 0, language, token), signatures, lib_hash).listen()


def connect(port: int) -> socket.socket:
    return socket.create_connection(("127.0.0.1", port), timeout=5)


def test_token_format_and_constant_time_match():
    assert GROUPS == (314159, 265358, 979323, 846264)
    assert token_groups("314159265358979323846264") == GROUPS and token_groups(None) == (0, 0, 0, 0)
    for bad in ("secret", "31415-265358-979323-846264", "314159-265358-979323-84626x", "1" * 25):
        with pytest.raises(TokenError):
            token_groups(bad)
    assert groups_match([float(g) for g in GROUPS], GROUPS)
    for wrong in (
        [314159, 265358, 979323],
        [314159, 265358, 979323, 846265],
        [314159.5, 265358, 979323, 846264],
        [float("nan")] * 4,
        [1e6, 265358, 979323, 846264],
    ):
        assert not groups_match(wrong, GROUPS)


def test_stray_and_hostile_clients_are_dropped_and_the_real_robot_is_accepted(table, monkeypatch):
    monkeypatch.setattr(p, "HELLO_TIMEOUT_S", 0.6)
    signatures, lib_hash = table
    pc = link(table)
    silent = connect(pc.port)  # says nothing
    garbage = connect(pc.port)
    garbage.sendall(b"GET / HTTP/1.1\r\n\r\n" * 20)
    no_token = connect(pc.port)
    no_token.sendall(p.encode(p.hello(lib_hash), p.Encoding.XML))
    wrong_token = connect(pc.port)
    wrong_token.sendall(p.encode(p.hello(lib_hash, token_groups("000000-000000-000000-000001")), p.Encoding.XML))
    command = connect(pc.port)  # a client that pretends to be the PC
    command.sendall(p.encode(p.command(1, 1, []), p.Encoding.XML))
    robot_ready = threading.Event()

    def real_robot():
        deadline = time.monotonic() + 30.0  # after the silent one timed out: the listener must still be open
        while not any("no HELLO within" in reason for reason in pc.rejected) and time.monotonic() < deadline:
            time.sleep(0.01)
        sock = connect(pc.port)
        sock.sendall(p.encode(p.hello(lib_hash, GROUPS), p.Encoding.XML))
        robot_ready.set()
        data = sock.recv(4096)  # the ping
        decoder = p.Decoder(p.Encoding.XML)
        [ping] = decoder.feed(data)
        sock.sendall(p.encode(p.reply(ping.seq, p.Status.OK), p.Encoding.XML))
        time.sleep(0.5)
        sock.close()

    threading.Thread(target=real_robot, daemon=True).start()
    pc.accept(10)
    assert robot_ready.is_set()
    assert pc.call(p.PING_SKILL_ID, ()) == ()
    reasons = " | ".join(pc.rejected)
    assert "no HELLO within" in reasons and "malformed data" in reasons and "without the pre-shared token" in reasons
    assert "not a HELLO" in reasons
    for sock in (silent, garbage, no_token, wrong_token, command):
        sock.settimeout(2)
        assert sock.recv(4096) == b""  # closed by the PC, never sent a command
    pc.close()


def test_no_robot_with_the_token_ends_the_wait_with_the_dropped_clients_named(table, monkeypatch):
    monkeypatch.setattr(p, "HELLO_TIMEOUT_S", 0.3)
    pc = link(table)
    connect(pc.port).sendall(p.encode(p.hello(table[1]), p.Encoding.XML))
    with pytest.raises(
        support.RunError,
        match=r"no robot connected .* within 1 s \(dropped: 127.0.0.1:\d+: HELLO without the pre-shared token",
    ):
        pc.accept(1)


def test_the_robot_with_the_token_but_another_library_is_an_error(table):
    pc = link(table)
    connect(pc.port).sendall(p.encode(p.hello(table[1] + 1, GROUPS), p.Encoding.XML))
    with pytest.raises(support.RunError, match="generated from another library"):
        pc.accept(5)


def test_the_environment_variable_overrides_the_cells_token(table, monkeypatch):
    monkeypatch.setenv(ROBOT_TOKEN_ENV, "111111-222222-333333-444444")
    pc = link(table, token=TOKEN)
    assert pc.token == (111111, 222222, 333333, 444444)
    monkeypatch.setenv(ROBOT_TOKEN_ENV, "nonsense")
    with pytest.raises(support.RunError, match=ROBOT_TOKEN_ENV):
        link(table)


def test_a_reply_trickled_byte_by_byte_fails_at_the_frame_deadline(table, monkeypatch):
    monkeypatch.setattr(p, "FRAME_TIMEOUT_S", 0.4)
    signatures, lib_hash = table
    pc = link(table, language="urscript")
    robot = connect(pc.port)
    robot.sendall(p.encode(p.hello(lib_hash, GROUPS), p.Encoding.ASCII))
    pc.accept(5)

    def trickle():
        robot.recv(4096)  # the ping
        for byte in p.encode(p.reply(1, p.Status.OK), p.Encoding.ASCII):
            try:
                robot.sendall(bytes([byte]))
            except OSError:
                return
            time.sleep(0.15)

    threading.Thread(target=trickle, daemon=True).start()
    started = time.monotonic()
    with pytest.raises(support.RunError, match="did not complete within the frame deadline"):
        pc.call(p.PING_SKILL_ID, (), timeout=30)
    assert time.monotonic() - started < 2.0  # not 30 s, and not 0.15 s per byte for ever


def test_the_virtual_controller_never_runs_a_command_trickled_byte_by_byte(table):
    signatures, lib_hash = table
    ran: list[str] = []
    controller = VirtualController(
        signatures,
        lib_hash,
        "krl",
        lambda name, params: ran.append(name) or {"ok": True},
        frame_timeout=0.3,
        token=GROUPS,
    )
    server = socket.create_server(("127.0.0.1", 0))
    thread = threading.Thread(
        target=controller.serve, args=("127.0.0.1", server.getsockname()[1]), kwargs={"max_connections": 1}, daemon=True
    )
    thread.start()
    server.settimeout(10)
    conn, _ = server.accept()
    conn.settimeout(10)
    decoder = p.Decoder(p.Encoding.XML)
    data = b""
    while not (messages := decoder.feed(conn.recv(4096))):
        pass
    assert p.hello_token(messages[0]) == tuple(float(g) for g in GROUPS)  # the HELLO carries the token
    move = next(s for s in signatures.values() if s.name == "move_ptp")
    wire = p.encode(p.command(1, move.id, [400, 0, 300, 180, 0, 0, 0.5]), p.Encoding.XML)
    started = time.monotonic()
    for byte in wire:
        try:
            conn.sendall(bytes([byte]))
        except OSError:
            break
        time.sleep(0.02)  # 0.02 s per byte: each byte well within the old per-byte timeout
        data_in = b""
        conn.setblocking(False)
        try:
            data_in = conn.recv(4096)
        except BlockingIOError:
            pass
        finally:
            conn.setblocking(True)
        data += data_in
        if data:
            break
    thread.join(10)
    assert ran == []  # never executed
    replies = p.Decoder(p.Encoding.XML).feed(data)
    assert replies and replies[0].code == p.Status.MALFORMED
    assert controller.connections[0].ended == "malformed" and "frame timeout" in controller.connections[0].errors[0]
    assert time.monotonic() - started < 3.0


@pytest.fixture(scope="module")
def library():
    from actgen.library import Library

    return Library.load([str(MODELS)])


@pytest.mark.parametrize(
    "language, pc_token",
    [("krl", TOKEN), ("urscript", TOKEN), ("rapid", TOKEN), ("krl", "999999-999999-999999-999999")],
)
def test_generated_programs_greet_with_the_cells_token(language, pc_token, tmp_path, monkeypatch, library):
    """End to end through the templates: the generated program, run in actgen's interpreter,
    greets with the token it was generated with; a PC expecting another token drops it."""
    from robotcode_like import NullCell

    from actgen.cell import IoSpec
    from actgen.languages import load_program
    from actgen.robotcode.device import RobotBridge
    from actgen.robotcode.program import ProgramRun
    from actgen.runtime.backends.robotprogram import write_program

    probe = support.RobotLink(support.RobotConfig("127.0.0.1", 0, language), {}, 0).listen()
    port = probe.port
    probe.close()
    monkeypatch.setenv(ROBOT_TOKEN_ENV, TOKEN)  # generation time: the program gets this token
    program = write_program(library, str(CELL), language, port, tmp_path)
    monkeypatch.delenv(ROBOT_TOKEN_ENV)
    table_json = json.loads((tmp_path / "skill_table.json").read_text())
    signatures = {s.id: s for s in load_table(table_json)}
    pc = support.RobotLink(
        support.RobotConfig("127.0.0.1", port, language, pc_token), signatures, table_json["library_hash"]
    ).listen()
    loaded, lang = load_program(program, language)
    run = ProgramRun(loaded, lang, RobotBridge(NullCell(), IoSpec())).start()
    try:
        if pc_token == TOKEN:
            pc.accept(10)
            assert pc.call(p.PING_SKILL_ID, ()) == ()
        else:
            with pytest.raises(support.RunError, match="HELLO without the pre-shared token"):
                pc.accept(3)
    finally:
        pc.close()
        run.stop(10.0)
