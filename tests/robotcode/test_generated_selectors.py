"""The generated skill selectors, run in their interpreters against a scripted PC over loopback TCP.

Per language: HELLO carries the library hash; a move command moves the robot in SI units; an
unknown skill id gets UNKNOWN_SKILL and no motion; the PC disconnecting never causes a motion (the
program connects again and answers, without having moved);
a hand-broken program (a deleted ENDSWITCH/ENDTEST/end, a misspelt instruction) is refused with
its line before anything runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from robotcode_helpers import PcServer, RecordingCell, pc_pack

from actgen.cell import IoSpec, load_cell
from actgen.geometry import Pose
from actgen.languages import load_program
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.errors import ProgramRefused
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p
from actgen.wire.skilltable import load_table

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"
LANGUAGES = ["krl", "urscript", "rapid"]


@pytest.fixture(scope="module")
def library() -> Library:
    lib = Library.load([str(MODELS)])
    lib.raise_for_errors()
    return lib


class Robot:
    """A generated program running against a scripted PC."""

    def __init__(self, program: Path, language: str, pc: PcServer, cell: RecordingCell):
        self.language, self.pc, self.cell = language, pc, cell
        loaded, lang = load_program(program, language)
        speed = load_cell(CELL).robot.max_joint_speed  # the cell's: what move_ptp speed 1.0 means
        self.run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec(), max_joint_speed=speed)).start()
        self.decoder = p.Decoder(p.ENCODING_OF[language])
        self.encoding = p.ENCODING_OF[language]
        self.messages: list[p.Message] = []
        table = json.loads((program.parent.parent / "skill_table.json").read_text())
        self.table = {s.name: s for s in load_table(table)}
        self.hash = table["library_hash"]

    def receive(self, timeout: float = 10.0) -> p.Message:
        return self.pc.receive(self.decoder, self.messages, timeout)

    def command(self, seq: int, skill_id: int, values) -> p.Message:
        self.pc.send(p.encode(p.command(seq, skill_id, values), self.encoding))
        return self.receive()


@pytest.fixture(params=LANGUAGES)
def robot(request, library, tmp_path, pc):
    program = write_program(library, str(CELL), request.param, pc.port, tmp_path / request.param)
    cell = RecordingCell()
    robot = Robot(program, request.param, pc, cell)
    pc.accept()
    yield robot
    robot.run.stop(15.0)


def test_hello_then_a_move_in_si_units_then_unknown_skill_without_motion(robot):
    hello = robot.receive()
    assert hello.type is p.MessageType.HELLO and hello.code == p.PROTOCOL_VERSION
    assert int(hello.values[0]) == robot.hash
    move = robot.table["move_ptp"]
    target = {"position": [0.5, -0.1, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    reply = robot.command(1, move.id, pc_pack(move, {"target": target, "speed": 0.5}, robot.language))
    assert (reply.type, reply.seq, reply.code) == (p.MessageType.REPLY, 1, p.Status.OK)
    [motion] = robot.cell.motions()
    assert motion.op == "move_ptp"
    assert motion.args["target"]["position"] == pytest.approx([0.5, -0.1, 0.3], abs=1e-6)
    assert abs(motion.args["target"]["quaternion"][2]) == pytest.approx(0.0, abs=1e-6)
    assert abs(motion.args["target"]["quaternion"][1]) == pytest.approx(1.0, abs=1e-6)
    assert motion.args["speed"] == pytest.approx(0.5)
    reply = robot.command(2, 4242, [])
    assert (reply.seq, reply.code) == (2, p.Status.UNKNOWN_SKILL)
    reply = robot.command(3, move.id, [1.0, 2.0])
    assert (reply.seq, reply.code) == (3, p.Status.BAD_COUNT)
    assert len(robot.cell.motions()) == 1


def test_out_of_range_numbers_and_poses_get_bad_value_and_no_motion(robot):
    """The selector's own checks (not the PC's): speeds, dwell seconds and positions out of the
    table's declared ranges are refused before the case starts; the connection stays usable."""
    robot.receive()
    move, dwell, scan = robot.table["move_lin"], robot.table["dwell"], robot.table["scan"]
    speed = next(s.range for s in move.params if s.name == "speed")
    down = [0.0, 1.0, 0.0, 0.0]
    target = {"position": [0.5, 0.0, 0.3], "quaternion": down}
    below_table = {"position": [0.5, 0.0, -0.3], "quaternion": down}
    refused = [
        (move, {"target": target, "speed": -0.1}),
        (move, {"target": target, "speed": 0.0}),
        (move, {"target": target, "speed": speed.hi * 1.5}),
        (dwell, {"seconds": -1.0}),
        (dwell, {"seconds": 86400.0}),
        (move, {"target": below_table, "speed": 0.1}),
        (scan, {"approach": target, "depart": target, "speed": 0.05, "path": [target, below_table]}),
    ]
    for seq, (signature, params) in enumerate(refused, start=1):
        reply = robot.command(seq, signature.id, pc_pack(signature, params, robot.language))
        assert (reply.seq, reply.code, reply.values) == (seq, p.Status.BAD_VALUE, ()), (signature.name, params)
    assert robot.cell.ops == []
    seq = len(refused) + 1
    assert (
        robot.command(seq, move.id, pc_pack(move, {"target": target, "speed": speed.hi}, robot.language)).code
        == p.Status.OK
    )
    assert robot.command(seq + 1, dwell.id, pc_pack(dwell, {"seconds": 0.0}, robot.language)).code == p.Status.OK
    assert [(r.op, r.args["speed"]) for r in robot.cell.motions()] == [("move_lin", pytest.approx(speed.hi))]


def test_pick_through_the_program_reports_the_vacuum_switch(robot):
    robot.receive()
    pick = robot.table["pick"]
    pose = {"position": [0.5, 0.0, 0.1], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    values = pc_pack(pick, {"approach": pose, "grip": pose, "depart": pose}, robot.language)
    reply = robot.command(1, pick.id, values)
    assert reply.code == p.Status.OK and reply.values == (1.0,)
    assert [r.op for r in robot.cell.ops if r.op != "wait_input"][:4] == [
        "move_ptp",
        "move_lin",
        "vacuum_on",
        "move_lin",
    ]
    robot.cell.grips = False
    reply = robot.command(2, pick.id, values)
    assert reply.code == p.Status.OK and reply.values == (0.0,)  # ok = false: the switch never confirmed


def _hang_up_and_reconnect(robot: Robot) -> None:
    """The PC hangs up; wait until the program has handled the loss, connected again (its HELLO on
    the still open listener) and answered a command on the new link (an unknown skill id: no
    motion): it works in order, so whatever the loss could have made it do (a motion) is done by
    then, with no fixed wait."""
    assert robot.pc.conn is not None
    robot.pc.conn.close()
    robot.pc.buffer, robot.messages[:] = b"", []
    robot.pc.accept()
    assert robot.receive().type is p.MessageType.HELLO
    assert robot.command(1, 4242, []).code == p.Status.UNKNOWN_SKILL


def _dropped_and_reconnected(robot: Robot) -> None:
    """After a malformed command the program drops the link (nothing more comes on it) and connects
    again: ``_hang_up_and_reconnect`` once it has closed."""
    with pytest.raises(ConnectionError):
        robot.receive()
    _hang_up_and_reconnect(robot)


def test_the_pc_disconnecting_never_moves_the_robot(robot):
    robot.receive()
    _hang_up_and_reconnect(robot)
    robot.run.stop(15.0)
    assert robot.run.finished.is_set()
    assert robot.cell.motions() == []
    assert robot.run.error is None or robot.run.error.code == "stopped"


BROKEN = {  # (anchor, lines after the anchor's line to delete) or (old, new) for a misspelling
    "krl": [("ENDSWITCH", 0, "syntax"), ("    LIN tgt", "    LINN tgt", "syntax")],
    "urscript": [("  # The link watchdog", -2, "syntax"), ("movel(", "movl(", "unknown-instruction")],
    "rapid": [("ENDTEST", 0, "syntax"), ("MoveL tgt", "MovL tgt", "unknown-instruction")],
}


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.parametrize("which", [0, 1])
def test_a_hand_broken_generated_program_is_refused_at_parse_time_with_its_line(language, which, library, tmp_path):
    program = write_program(library, str(CELL), language, 54600, tmp_path)
    text = program.read_text()
    anchor, change, code = BROKEN[language][which]
    line = text[: text.index(anchor)].count("\n") + 1
    lines = text.split("\n")
    if isinstance(change, int):  # delete a block's closing line: the block is never closed
        line += change
        assert lines[line - 1].strip().lower() in ("endswitch", "endtest", "end")
        del lines[line - 1]
    else:
        lines[line - 1] = lines[line - 1].replace(anchor, change, 1)
    program.write_text("\n".join(lines))
    with pytest.raises(ProgramRefused) as caught:
        load_program(program, language)
    problem = caught.value.problems[0]
    assert problem.code == code
    assert problem.file == str(program)
    if not isinstance(change, int):
        assert problem.line == line  # the misspelt instruction's own line
    elif language == "urscript":  # every block ends with "end": a missing one shows at the end of the file
        assert problem.line >= line and "ends early" in problem.message
    else:
        assert line - 1 <= problem.line <= line + 3  # where the parser finds the block still open


def test_a_command_cut_off_by_the_pc_disconnecting_never_runs(robot):
    robot.receive()
    move = robot.table["move_ptp"]
    target = {"position": [0.5, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    whole = p.encode(
        p.command(1, move.id, pc_pack(move, {"target": target, "speed": 0.5}, robot.language)), robot.encoding
    )
    header = p.encode(p.Message(p.MessageType.COMMAND, 1, move.id, ()), robot.encoding)
    first = whole[: len(header) + 10]  # the header announcing 7 values and a piece of the first data frame
    robot.pc.send(first)  # TCP delivers it before the hang-up: the program reads the piece, then the loss
    _hang_up_and_reconnect(robot)
    robot.run.stop(15.0)
    assert robot.run.finished.is_set() and robot.cell.motions() == []


def test_an_unreachable_target_stops_the_program_and_closes_the_connection(robot):
    robot.receive()
    robot.cell.reach = 0.2
    move = robot.table["move_lin"]
    target = {"position": [0.5, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    robot.pc.send(
        p.encode(p.command(1, move.id, pc_pack(move, {"target": target, "speed": 0.1}, robot.language)), robot.encoding)
    )
    with pytest.raises(ConnectionError):
        robot.receive(timeout=15.0)  # no reply: the controller stopped with an error and its socket closed
    assert robot.run.join(10.0)
    error = robot.run.error
    assert error is not None and error.code == "device" and "out of reach" in error.message
    line = Path(error.file).read_text().split("\n")[error.line - 1].strip()
    assert line.split()[0].split("(")[0] in ("LIN", "movel", "MoveL")  # the motion instruction's own line
    assert robot.cell.motions()[-1].op == "move_lin"


@pytest.fixture
def start(library, tmp_path, pc):
    """Start the generated program of one language against ``pc``; stopped after the test."""
    robots: list[Robot] = []

    def started(language: str) -> Robot:
        program = write_program(library, str(CELL), language, pc.port, tmp_path / language)
        robots.append(Robot(program, language, pc, RecordingCell()))
        pc.accept()
        robots[-1].receive()  # HELLO
        return robots[-1]

    yield started
    for robot in robots:
        robot.run.stop(15.0)


KRL_GOOD = (
    '<Frame><H T="1" S="1" C="{c}" N="7"/></Frame><Frame><D V1="500" V2="100" V3="300" V4="180" '
    'V5="0"/></Frame><Frame><D V1="0" V2="0.1" V3="0" V4="0" V5="0"/></Frame>'
)
KRL_BROKEN = {  # EKI keeps one buffer per tag: a missing attribute must not take a stale or a later value
    "data frame without V3": '<Frame><H T="1" S="2" C="{c}" N="7"/></Frame><Frame><D V1="450" V2="-100" V4="180" '
    'V5="0"/></Frame><Frame><D V1="0" V2="0.1" V3="0" V4="0" V5="0"/></Frame>',
    "header without C and N": '<Frame><H T="1" S="2"/></Frame><Frame><D V1="400" V2="0" V3="250" V4="180" '
    'V5="0"/></Frame><Frame><D V1="0" V2="0.1" V3="0" V4="0" V5="0"/></Frame>',
    "last data frame without V5": '<Frame><H T="1" S="2" C="{c}" N="7"/></Frame><Frame><D V1="450" V2="-100" V3="300" '
    'V4="180" V5="0"/></Frame><Frame><D V1="0" V2="0.1" V3="0" V4="0"/></Frame>',
}


@pytest.mark.parametrize("case", sorted(KRL_BROKEN))
def test_krl_a_frame_with_a_missing_attribute_is_malformed_and_never_moves(start, case):
    robot = start("krl")
    move = robot.table["move_lin"].id
    robot.pc.send(KRL_GOOD.format(c=move))
    assert robot.receive().code == p.Status.OK
    robot.pc.send(KRL_BROKEN[case].format(c=move))
    reply = robot.receive()
    assert (reply.type, reply.code) == (p.MessageType.REPLY, p.Status.MALFORMED)
    _dropped_and_reconnected(robot)
    assert [m.args["target"]["position"] for m in robot.cell.motions()] == [pytest.approx([0.5, 0.1, 0.3])]


def _rapid_frame(text: str, size: int = p.RAPID_FRAME_BYTES) -> bytes:
    return (text.ljust(size - 1) + "\n").encode()


def _rapid_broken(c: int) -> dict[str, bytes]:
    """move_lin (skill ``c``): 7 pose values and a speed in two data frames, sent slipped or padded."""
    header = _rapid_frame(f"1;1;{c};8")
    return {
        "79-byte header": _rapid_frame(f"1;1;{c};8", 79)
        + _rapid_frame("412.5;0;300;0;1")
        + _rapid_frame("00;0;0.1;0;0")
        + b"\n",
        "81-byte header": _rapid_frame(f"1;1;{c};8", 81)
        + _rapid_frame("412.5;0;300;0;1")
        + _rapid_frame("0;0;0.1;0;0")[:-1],
        "no newline at byte 80": header[:-1] + b" " + _rapid_frame("500;0;300;0;1") + _rapid_frame("0;0;0.1;0;0"),
        "text in the padding": header[:40]
        + b"9"
        + header[41:]
        + _rapid_frame("500;0;300;0;1")
        + _rapid_frame("0;0;0.1;0;0"),
    }


@pytest.mark.parametrize("case", sorted(_rapid_broken(3)))
def test_rapid_a_slipped_or_padded_frame_is_malformed_and_never_moves(start, case):
    robot = start("rapid")
    move = robot.table["move_lin"].id
    frames = _rapid_broken(move)[case]
    assert len(frames) % p.RAPID_FRAME_BYTES == 0
    robot.pc.send(frames)
    reply = robot.receive()
    assert (reply.type, reply.code) == (p.MessageType.REPLY, p.Status.MALFORMED)
    _dropped_and_reconnected(robot)
    assert robot.cell.motions() == []


def _with_nan(data: bytes, number: bytes, encoding: p.Encoding) -> bytes:
    """``data`` with the first ``number`` replaced by ``nan`` (RAPID frames padded back to 80 bytes)."""
    if encoding is not p.Encoding.DELIMITED:
        return data.replace(number, b"nan", 1)
    size = p.RAPID_FRAME_BYTES
    frames = [data[i : i + size].rstrip().decode() for i in range(0, len(data), size)]
    return b"".join(_rapid_frame(f.replace(number.decode(), "nan", 1)) for f in frames)


def test_a_nan_coordinate_is_refused_and_never_moves(robot):
    """NaN compares false with everything: every check is written so that NaN fails it."""
    robot.receive()
    move = robot.table["move_lin"]
    values = pc_pack(
        move,
        {"target": {"position": [0.4321, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}, "speed": 0.1},
        robot.language,
    )
    data = p.encode(p.command(1, move.id, values), robot.encoding)
    number = b"0.4321" if robot.language == "urscript" else b"432.1"
    robot.pc.send(_with_nan(data, number, robot.encoding))
    reply = robot.receive()
    assert reply.code in (p.Status.MALFORMED, p.Status.BAD_VALUE)
    if reply.code == p.Status.MALFORMED:
        _dropped_and_reconnected(robot)
    else:  # refused by a check: the link stays up; an answered next command shows it is done with this one
        assert robot.command(2, 4242, []).code == p.Status.UNKNOWN_SKILL
    assert robot.cell.motions() == []


TOOL_LINES = {  # the generated tool data, and the same with the TCP's 90 mm offset lost
    "krl": ("$TOOL = {X 0.0, Y 0.0, Z 90.0, A 180.0,", "$TOOL = {X 0.0, Y 0.0, Z 0.0, A 180.0,"),
    "urscript": ("set_tcp(p[0.0, 0.0, 0.09,", "set_tcp(p[0.0, 0.0, 0.0,"),
    "rapid": ("PERS tooldata tActgen := [TRUE, [[0.0, 0.0, 90.0]", "PERS tooldata tActgen := [TRUE, [[0.0, 0.0, 0.0]"),
}


@pytest.mark.parametrize("language", LANGUAGES)
@pytest.mark.parametrize("tool", ["cell's", "wrong"])
def test_the_program_moves_only_under_the_cells_tool(language, tool, library, tmp_path, pc):
    """The cell's TCP (90 mm out, turned 180 degrees about z) is the generated tool data; the
    interpreter checks every motion's active tool against it, so a program with other tool data
    stops at its first motion instead of missing every target."""
    program = write_program(library, str(CELL), language, pc.port, tmp_path / language)
    generated, broken = TOOL_LINES[language]
    text = program.read_text()
    assert text.count(generated) == 1
    if tool == "wrong":
        program.write_text(text.replace(generated, broken))
    cell = RecordingCell()
    loaded, lang = load_program(program, language)
    tcp = load_cell(CELL).tool.tcp
    bridge = RobotBridge(cell, IoSpec(), tcp=Pose(tuple(tcp.position), tuple(tcp.quaternion)))
    run = ProgramRun(loaded, lang, bridge).start()
    try:
        pc.accept()
        robot = Robot.__new__(Robot)
        robot.pc, robot.decoder, robot.messages = pc, p.Decoder(p.ENCODING_OF[language]), []
        assert robot.receive().type is p.MessageType.HELLO
        table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
        move = table["move_lin"]
        target = {"position": [0.5, 0.0, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
        pc.send(
            p.encode(
                p.command(1, move.id, pc_pack(move, {"target": target, "speed": 0.1}, language)),
                p.ENCODING_OF[language],
            )
        )
        if tool == "cell's":
            assert robot.receive().code == p.Status.OK
            assert cell.motions()[0].args["target"]["position"] == pytest.approx([0.5, 0.0, 0.3], abs=1e-6)
        else:
            with pytest.raises(ConnectionError):
                robot.receive(timeout=15.0)
            assert run.join(10.0) and run.error is not None and run.error.code == "tool"
            assert cell.motions() == []
    finally:
        run.stop(15.0)


def test_the_payload_is_the_tool_until_a_pick_and_tool_plus_part_until_the_release(robot):
    """KRL $LOAD, URScript set_target_payload, RAPID tooldata + GripLoad: from the cell's tool
    mass and its heaviest movable part, declared on vacuum_on and taken back on vacuum_off."""
    cell_file = load_cell(CELL)
    tool = cell_file.tool.mass
    part = max(p.mass for p in cell_file.parts if not p.fixed)
    assert tool > 0 and part > 0
    robot.receive()
    pick, place = robot.table["pick"], robot.table["place"]
    pose = {"position": [0.5, 0.0, 0.1], "quaternion": [0.0, 1.0, 0.0, 0.0]}
    assert (
        robot.command(1, pick.id, pc_pack(pick, {"approach": pose, "grip": pose, "depart": pose}, robot.language)).code
        == p.Status.OK
    )
    picked = len(robot.run.bridge.motions)
    values = {s.name: (pose if s.kind.value == "pose" else 0.1) for s in place.params}
    assert robot.command(2, place.id, pc_pack(place, values, robot.language)).code == p.Status.OK
    log = robot.run.bridge.payload_log
    masses = [mass for _, mass in log]
    assert masses[0] == pytest.approx(tool, abs=1e-3)  # before the first motion: the tool alone
    assert pytest.approx(tool + part, abs=1e-3) in masses  # the part is declared after the grip ...
    held_at = next(at for at, mass in log if mass == pytest.approx(tool + part, abs=1e-3))
    assert 0 < held_at < picked  # ... within the pick, before its depart motion
    assert masses[-1] == pytest.approx(tool, abs=1e-3) and log[-1][0] > picked  # and taken back in place


@pytest.mark.parametrize("language", LANGUAGES)
def test_a_header_whose_data_frames_never_come_gets_malformed_after_the_frame_timeout(start, language):
    """docs/protocol.md step 2: a failure reading the data frames replies MALFORMED (seq 0) in every
    language; RAPID used to close silently when the first data frame timed out."""
    robot = start(language)
    move = robot.table["move_lin"]
    header = p.encode(p.command(1, move.id, [0.0] * 8 if language == "rapid" else [0.0] * 7), robot.encoding)
    first = {"rapid": header[: p.RAPID_FRAME_BYTES], "urscript": header.split(b"\n")[0] + b"\n"}.get(language)
    if first is None:  # KRL: the header element only
        first = header[: header.index(b"</Frame>") + len(b"</Frame>")]
    robot.pc.send(first)
    reply = robot.receive(timeout=p.FRAME_TIMEOUT_S + 5)
    assert (reply.type, reply.seq, reply.code) == (p.MessageType.REPLY, 0, p.Status.MALFORMED)
    assert robot.cell.motions() == []


def test_follow_path_blends_every_pose_but_the_last_which_is_a_stop_point(robot):
    """KRL LIN ... C_DIS with $APO.CDIS, URScript movel(..., r=), RAPID zone z5; the last pose
    fine, so the case's reply leaves with the robot standing at the path's end."""
    robot.receive()
    follow = robot.table["follow_path"]
    down = [0.0, 1.0, 0.0, 0.0]
    path = [{"position": [0.5, y, 0.2], "quaternion": down} for y in (-0.1, 0.0, 0.1, 0.2)]
    reply = robot.command(1, follow.id, pc_pack(follow, {"path": path, "speed": 0.1}, robot.language))
    assert reply.code == p.Status.OK
    motions = robot.run.bridge.motions
    assert [round(m.target.position[1], 6) for m in motions] == [-0.1, 0.0, 0.1, 0.2]
    assert [m.blend for m in motions] == [pytest.approx(0.005)] * 3 + [0.0]


def test_a_refused_command_tells_the_operator(robot):
    """MsgNotify (KRL), textmsg (URScript), TPWrite (RAPID) on every refusal, besides the reply."""
    robot.receive()
    assert robot.run.runtime.messages == []
    reply = robot.command(1, 4242, [])
    assert reply.code == p.Status.UNKNOWN_SKILL
    assert any("refused without motion" in m for m in robot.run.runtime.messages), robot.run.runtime.messages


@pytest.mark.parametrize("language", LANGUAGES)
def test_move_ptp_speed_is_a_fraction_of_the_cells_maximum_joint_speed(language, library, tmp_path, pc):
    """One meaning in all three: KRL BAS(#VEL_PTP, s*100); URScript movej v = s * the cell's
    robot.max_joint_speed (rad/s), not s * 1.05 (movej's default); RAPID vmax under VelSet s*100,
    not v_tcp = s*1000 mm/s (a TCP speed)."""
    cell_file = tmp_path / "fast.yaml"
    cell_file.write_text(CELL.read_text().replace("max_joint_speed: 1.5 ", "max_joint_speed: 3.14 "))
    assert "3.14" in cell_file.read_text()
    program = write_program(library, str(cell_file), language, pc.port, tmp_path / language)
    loaded, lang = load_program(program, language)
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec(), max_joint_speed=3.14)).start()
    try:
        pc.accept()
        robot = Robot.__new__(Robot)
        robot.language, robot.pc, robot.cell, robot.run = language, pc, cell, run
        robot.decoder, robot.encoding, robot.messages = p.Decoder(p.ENCODING_OF[language]), p.ENCODING_OF[language], []
        robot.receive()
        table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
        move = table["move_ptp"]
        target = {"position": [0.5, -0.1, 0.3], "quaternion": [0.0, 1.0, 0.0, 0.0]}
        assert robot.command(1, move.id, pc_pack(move, {"target": target, "speed": 0.4}, language)).code == p.Status.OK
        [motion] = cell.motions()
        assert motion.args["speed"] == pytest.approx(0.4, abs=1e-6)
    finally:
        run.stop(15.0)
