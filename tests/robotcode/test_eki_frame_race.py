"""The KRL selector reads a command whatever moment its data frames arrive (EthernetKRL runs beside
the program: a frame may land while the program is reading the one before).

The flake behind it: in a whole-suite run the KR 6 of the two-robot assembly answered a correct
``move_ptp`` (7 values, two data frames) with MALFORMED (seq 0), so the PC reported "robot answered
move_ptp (seq n) with Message(type=REPLY, seq=0, code=13)". The selector read the first data frame
while the second was still on its way: the second landed between the ``EKI_GetReal`` calls, the
per-frame count check (every attribute's buffer must leave the same count behind) saw 0 then 1,
and took the frame for one with a missing attribute; and when it landed after the last Get, the
program's ``$FLAG[data] = FALSE`` erased its flag and the wait timed out. Here the PC sends the
second frame exactly then (the test holds the program inside its first look at the data buffer
until EKI has stored the frame), so the old program fails every time.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from robotcode_helpers import RecordingCell

from actgen.cell import IoSpec, load_cell
from actgen.languages import load_program
from actgen.languages.krl.eki_channel import Channel
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p
from actgen.wire.skilltable import load_table

ROOT = Path(__file__).resolve().parents[2]
CELL = ROOT / "activity_models" / "cells" / "iiwa_cell.yaml"
DATA_TAG = f"{p.XML_ROOT}/D/@{p.XML_FIELDS['D'][0]}".upper()


def _frames(message: p.Message) -> list[bytes]:
    data = p.encode(message, p.Encoding.XML)
    end = b"</" + p.XML_ROOT.encode() + b">"
    return [part + end for part in data.split(end) if part]


def _hold_first_look(monkeypatch, send_late) -> list[str]:
    """Patch the channel so that the program's first look at the data buffer (a Get or a
    CheckBuffer) sends the late frame and returns only once EKI has stored it and set its flag."""
    seen: list[str] = []
    original = {"get": Channel.get, "check": Channel.check}

    def looked(channel: Channel, name: str, result):
        if seen or name.upper() != DATA_TAG:
            return result
        seen.append(name)
        before = len(channel.buffers[DATA_TAG])
        send_late()
        flag = next(e.flag for e in channel.config.receive if e.tag.upper() == DATA_TAG.rsplit("/@", 1)[0])
        deadline = time.monotonic() + 10.0
        while not (len(channel.buffers[DATA_TAG]) > before and channel.signals.get(flag)):
            assert time.monotonic() < deadline, "EKI never stored the late data frame"
            with channel.signals.changed:
                channel.signals.changed.wait(0.05)
        return result

    monkeypatch.setattr(Channel, "get", lambda self, tag, kind: looked(self, tag, original["get"](self, tag, kind)))
    monkeypatch.setattr(Channel, "check", lambda self, tag: looked(self, tag, original["check"](self, tag)))
    return seen


def test_a_data_frame_arriving_while_the_krl_selector_reads_the_one_before_is_read(monkeypatch, tmp_path, pc):
    library = Library.load([str(ROOT / "activity_models")])
    program = write_program(library, str(CELL), "krl", pc.port, tmp_path / "krl")
    table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
    loaded, lang = load_program(program, "krl")
    cell = RecordingCell()
    speed = load_cell(CELL).robot.max_joint_speed
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec(), max_joint_speed=speed)).start()
    try:
        pc.accept()
        decoder, pending = p.Decoder(p.Encoding.XML), []
        assert pc.receive(decoder, pending).type is p.MessageType.HELLO
        header, first, second = _frames(p.command(1, table["move_lin"].id, [500, 100, 300, 180, 0, 0, 0.1]))
        seen = _hold_first_look(monkeypatch, lambda: pc.send(second))
        pc.send(header + first)
        reply = pc.receive(decoder, pending, timeout=p.FRAME_TIMEOUT_S * 2 + 10)
        assert seen, "the program never looked at the data buffer"
        assert (reply.type, reply.seq, reply.code) == (p.MessageType.REPLY, 1, p.Status.OK), reply
        [motion] = cell.motions()
        assert motion.args["target"]["position"] == pytest.approx([0.5, 0.1, 0.3], abs=1e-6)
        assert motion.args["speed"] == pytest.approx(0.1)
    finally:
        run.stop(15.0)
