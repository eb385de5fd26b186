"""Tool and base as the controller's numbered frames (issue 14 item 11): a cell's deployment
``tool_number``/``base_number`` make the KRL program select ``TOOL_DATA[n]``/``BASE_DATA[n]``
instead of writing frame data, and check them against the cell file before it connects: a
controller whose tool n is not the cell's TCP never serves (MsgNotify, HALT, no motion)."""

from __future__ import annotations

from pathlib import Path

import pytest
from robotcode_helpers import PcServer, RecordingCell
from tests.report.conftest import cli

from actgen.cell import IoSpec, load_cell
from actgen.geometry import Pose
from actgen.languages import load_program
from actgen.languages.krl.runtime import taught_frames
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
KR6 = MODELS / "cells" / "kr6_cell.yaml"
LANE = "  robot: {controller: krl, host: 127.0.0.1, port: 54602}"


def cell_with(tmp_path: Path, settings: str, name: str = "cell.yaml") -> Path:
    text = KR6.read_text()
    assert LANE in text
    path = tmp_path / name
    path.write_text(text.replace(LANE, LANE[:-1] + ", " + settings + "}"))
    return path


@pytest.fixture(scope="module")
def library() -> Library:
    lib = Library.load([str(MODELS)])
    lib.raise_for_errors()
    return lib


def start(library: Library, cell: Path, folder: Path, pc: PcServer, **options) -> ProgramRun:
    program = write_program(library, str(cell), "krl", pc.port, folder)
    loaded, lang = load_program(program, "krl")
    return ProgramRun(loaded, lang, RobotBridge(RecordingCell(), IoSpec()), **options).start()


def test_the_program_selects_the_controllers_tool_and_base_and_connects_when_they_match(library, tmp_path):
    cell = cell_with(tmp_path, "tool_number: 3, base_number: 2")
    pc = PcServer()
    lane = load_cell(cell).deployment["robot"]
    tcp = load_cell(cell).tool.tcp
    run = start(
        library, cell, tmp_path / "krl", pc, **taught_frames(lane, Pose(tuple(tcp.position), tuple(tcp.quaternion)))
    )
    try:
        source = next((tmp_path / "krl").rglob("*.src")).read_text()
        assert "$TOOL = TOOL_DATA[3]" in source and "$BASE = BASE_DATA[2]" in source
        assert "$NULLFRAME" not in source and "$TOOL = {" not in source  # no frame written as data
        pc.accept(15.0)  # the frames matched: the program connects and says HELLO
        decoder = p.Decoder(p.ENCODING_OF["krl"])
        messages: list = []
        while not messages:
            messages = decoder.feed(pc.conn.recv(4096))
        assert messages[0].type is p.MessageType.HELLO
    finally:
        run.stop(10.0)
        pc.listener.close()


@pytest.mark.parametrize("taught", ["none", "other_tool", "moved_base"])
def test_a_controller_whose_frames_differ_from_the_cell_never_serves(library, tmp_path, taught):
    cell = cell_with(tmp_path, "tool_number: 3, base_number: 2")
    pc = PcServer()
    tcp = load_cell(cell).tool.tcp
    cell_tcp = Pose(tuple(tcp.position), tuple(tcp.quaternion))
    options = {
        "none": {},
        "other_tool": {"tool_data": {3: Pose((0.0, 0.0, 0.08), tuple(tcp.quaternion))}, "base_data": {}},
        "moved_base": {"tool_data": {3: cell_tcp}, "base_data": {2: Pose((0.0, 0.0, 0.5), (1.0, 0.0, 0.0, 0.0))}},
    }[taught]
    bridge_cell = RecordingCell()
    program = write_program(library, str(cell), "krl", pc.port, tmp_path / "krl")
    loaded, lang = load_program(program, "krl")
    run = ProgramRun(loaded, lang, RobotBridge(bridge_cell, IoSpec()), **options).start()
    try:
        assert run.finished.wait(15.0)  # HALT: the program stops before it connects
        assert any("differ from the cell file" in m for m in run.runtime.messages), run.runtime.messages
        assert bridge_cell.motions() == []
        pc.listener.setblocking(False)
        with pytest.raises(BlockingIOError):
            pc.listener.accept()  # it never connected
    finally:
        run.stop(10.0)
        pc.listener.close()


@pytest.mark.parametrize(
    "settings, message",
    [
        ("tool_number: 17", "tool_number 17: KRL has TOOL_DATA[1..16]"),
        ("base_number: 0", "base_number 0: KRL has BASE_DATA[1..32]"),
        ("tool_name: tSuction", "tool_name is not a krl setting"),
        ("eki_flags: [1, 2, 1025]", "three different $FLAG numbers in 1..1024"),
    ],
)
def test_validate_cell_checks_the_deployment_frames(tmp_path, capsys, settings, message):
    cell = cell_with(tmp_path, settings)
    assert cli("validate", MODELS, "--cell", cell) == 2
    err = capsys.readouterr().err
    assert message in err and "cell.yaml" in err and ":10" in err, err  # the file and the deployment line


UR5E = MODELS / "cells" / "ur5e_cell.yaml"
UR_LANE = "  robot: {controller: urscript, host: 127.0.0.1, port: 54601}"


@pytest.mark.parametrize("field", ["tool_name: tSuction", "tool_number: 2"])
def test_validate_refuses_a_named_tcp_for_urscript_with_the_fix(tmp_path, capsys, field):
    """A UR script cannot select an installation TCP by name: validate says so first, with the line."""
    text = UR5E.read_text()
    assert UR_LANE in text
    cell = tmp_path / "ur_cell.yaml"
    cell.write_text(text.replace(UR_LANE, UR_LANE[:-1] + ", " + field + "}"))
    line = text.split("\n").index(UR_LANE) + 1
    assert cli("validate", MODELS, "--cell", cell) == 2
    err = capsys.readouterr().err
    name = field.split(":")[0]
    assert f"ur_cell.yaml:{line}:" in err and f"{name} is not a urscript setting" in err, err
    assert f"URScript sets the TCP as data (set_tcp, from the cell's tool.tcp); remove {name}" in err, err
    assert "Traceback" not in err


IRB = MODELS / "cells" / "irb1200_cell.yaml"
RAPID_LANE = "  robot: {controller: rapid, host: 127.0.0.1, port: 54603}"


def rapid_cell(tmp_path: Path, settings: str) -> Path:
    text = IRB.read_text()
    assert RAPID_LANE in text
    path = tmp_path / "rapid_cell.yaml"
    path.write_text(text.replace(RAPID_LANE, RAPID_LANE[:-1] + ", " + settings + "}"))
    return path


def hello(pc: PcServer, language: str) -> None:
    pc.accept(15.0)
    decoder = p.Decoder(p.ENCODING_OF[language])
    messages: list = []
    while not messages:
        messages = decoder.feed(pc.conn.recv(4096))
    assert messages[0].type is p.MessageType.HELLO


@pytest.mark.parametrize("calibrated", ["as the cell", "other"])
def test_rapid_uses_the_controllers_tooldata_and_wobjdata_by_name(library, tmp_path, calibrated):
    """The tooldata is a PERS: the controller's own object of that name keeps its value, so the
    program checks it; a module whose persistent holds another tool (as a differently calibrated
    controller's would) refuses to connect."""
    cell = rapid_cell(tmp_path, "tool_name: tSuction, wobj_name: wobjTable")
    pc = PcServer()
    program = write_program(library, str(cell), "rapid", pc.port, tmp_path / "rapid")
    text = program.read_text()
    assert "PERS tooldata tSuction :=" in text and "PERS wobjdata wobjTable :=" in text
    assert "tActgen" not in text and "wobj0" not in text and "tSuction \\WObj:=wobjTable" in text
    if calibrated == "other":
        declaration = next(line for line in text.splitlines() if "PERS tooldata tSuction" in line)
        program.write_text(text.replace(declaration, declaration.replace("[[0.0, 0.0, 90.0]", "[[0.0, 0.0, 120.0]")))
    loaded, lang = load_program(program, "rapid")
    cell_ops = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell_ops, IoSpec())).start()
    try:
        if calibrated == "as the cell":
            hello(pc, "rapid")
        else:
            assert run.finished.wait(15.0)  # Stop before connecting
            assert any("differ from the cell file" in m for m in run.runtime.messages), run.runtime.messages
            assert cell_ops.motions() == []
            pc.listener.setblocking(False)
            with pytest.raises(BlockingIOError):
                pc.listener.accept()
    finally:
        run.stop(10.0)
        pc.listener.close()


@pytest.mark.parametrize(
    "settings, message",
    [
        ("tool_name: 1tool", "tool_name '1tool': a letter"),
        ("tool_number: 1", "tool_number is not a rapid setting"),
    ],
)
def test_validate_cell_checks_rapid_frame_names(tmp_path, capsys, settings, message):
    assert cli("validate", MODELS, "--cell", rapid_cell(tmp_path, settings)) == 2
    assert message in capsys.readouterr().err


def test_a_reserved_word_as_tooldata_name_is_refused_at_generation(tmp_path, capsys):
    cell = rapid_cell(tmp_path, "tool_name: tool0")
    assert cli("generate", MODELS, "--target", "rapid", "--cell", cell, "--out", tmp_path / "out") == 2
    assert "tool0" in capsys.readouterr().err and not (tmp_path / "out").exists()
