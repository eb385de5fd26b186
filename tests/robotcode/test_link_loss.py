"""The PC drops the connection in the middle of a skill: every generated selector stops the
motion (KRL: interrupt on the EKI alive flag that BRAKEs and RESUMEs; URScript: a watchdog
thread that calls stopl; RAPID: ERR_SOCK_CLOSED handlers with StopMove/ClearPath), commands no
further motion of that case, tells the operator, and connects again with HELLO."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from robotcode_helpers import PcServer, RecordingCell, pc_pack

from actgen.cell import IoSpec
from actgen.languages import load_program
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p
from actgen.wire.skilltable import load_table

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"
MOTION_WALL_S = 0.4  # each motion takes this long in wall time, so the PC can leave during one


class SlowCell(RecordingCell):
    def run(self, request):
        result = super().run(request)
        if request.op in ("move_ptp", "move_lin"):
            time.sleep(MOTION_WALL_S)
        return result


@pytest.fixture(scope="module")
def library() -> Library:
    lib = Library.load([str(MODELS)])
    lib.raise_for_errors()
    return lib


def _wait_for(predicate, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise TimeoutError("condition not reached")
        time.sleep(0.02)


def _hello(pc: PcServer, language: str, timeout: float = 15.0) -> p.Message:
    decoder = p.Decoder(p.ENCODING_OF[language])
    pc.accept(timeout)
    deadline = time.monotonic() + timeout
    while True:
        pc.conn.settimeout(max(0.05, deadline - time.monotonic()))
        messages = decoder.feed(pc.conn.recv(4096))
        if messages:
            return messages[0]


@pytest.mark.parametrize("language", ["krl", "urscript", "rapid"])
def test_a_pc_drop_mid_skill_stops_the_motion_and_the_robot_reconnects(library, tmp_path, language):
    pc = PcServer()
    program = write_program(library, str(CELL), language, pc.port, tmp_path / language)
    table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
    cell = SlowCell()
    loaded, lang = load_program(program, language)
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec())).start()
    try:
        assert _hello(pc, language).type is p.MessageType.HELLO
        pick = table["pick"]
        pose = {"position": [0.5, 0.0, 0.1], "quaternion": [0.0, 1.0, 0.0, 0.0]}
        pc.send(
            p.encode(
                p.command(1, pick.id, pc_pack(pick, {"approach": pose, "grip": pose, "depart": pose}, language)),
                p.ENCODING_OF[language],
            )
        )
        _wait_for(lambda: len(cell.motions()) >= 1)  # the case is moving to its approach pose
        pc.conn.close()  # the PC disappears mid-skill; it keeps listening as a restarted PC would
        reconnect = _hello(pc, language)  # the robot stood still and connected again
        assert reconnect.type is p.MessageType.HELLO
        assert run.error is None and run.finished.is_set() is False
        moved = len(cell.motions())
        assert moved < 3, [m.op for m in cell.motions()]  # the pick's depart (its 3rd motion) never started
        assert run.bridge.brakes and run.bridge.brakes[0] <= 2  # stopped on its path
        assert any("link to the PC lost" in m for m in run.runtime.messages)  # the operator is told
        # it answers a command on the new link (an unknown skill: no motion); it works in order, so
        # whatever the lost pick could still have moved has moved by then (no fixed wait)
        encoding = p.ENCODING_OF[language]
        pc.send(p.encode(p.command(1, 4242, []), encoding))
        assert pc.receive(p.Decoder(encoding), [], 15.0).code == p.Status.UNKNOWN_SKILL
        assert len(cell.motions()) == moved  # and nothing moved since
    finally:
        run.stop(15.0)
        pc.close()
