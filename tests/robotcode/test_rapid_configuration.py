"""RAPID targets carry the arm configuration (issue 14 item 9): the PC solves every target on the
cell's arm and sends cf1/cf4/cf6/cfx with it, the generated program builds the robtarget with that
robconf and runs MoveJ under ConfJ \\On, the interpreter (as strict as the controller) goes to that
configuration or stops before moving, and a configuration that is not integers in range is
refused with BAD_VALUE."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from robotcode_helpers import PcServer, RecordingCell, pc_pack

from actgen.cell import IoSpec, load_cell
from actgen.codegen.generator import config_from_cell
from actgen.geometry import Pose
from actgen.geometry.configuration import Unreachable
from actgen.geometry.kinematics import abb_confdata
from actgen.languages import load_program
from actgen.languages.rapid.configuration import QUADRANT_TOL_DEG, matches
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p
from actgen.wire.skilltable import load_table
from actgen.wire.support import Context, RobotConfig, RunError

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
IRB_PATH = MODELS / "cells" / "irb1200_cell.yaml"
IRB = load_cell(IRB_PATH)
ARM = config_from_cell(IRB).arm
# tool down, tilted 12 degrees about x: axis 4 is clearly off 0, so every quadrant is unambiguous
TILTED = tuple(float(v) for v in (Pose.from_euler_deg([12.0, 0.0, 0.0]) * Pose((0, 0, 0), (0, 1, 0, 0))).quaternion)


def _pose(x: float, y: float, z: float) -> dict:
    return {"position": [x, y, z], "quaternion": list(TILTED)}


def _posture(pose: dict) -> np.ndarray:
    return ARM.configurator().posture(Pose.coerce(pose))


def test_the_generated_rapid_builds_each_robtarget_with_the_configuration_from_the_wire(tmp_path):
    library = Library.load([str(MODELS)])
    text = write_program(library, str(IRB_PATH), "rapid", 1, tmp_path / "irb").read_text()
    assert "    ConfJ \\On;\n" in text and "ConfJ \\Off" not in text
    for k, field in enumerate(("cf1", "cf4", "cf6", "cfx")):
        assert f"t.robconf.{field} := rx_v{{ix}};" in text
        assert f"ix := k + {7 + k};" in text  # PoseOk checks it
    assert "IF NOT (rx_v{ix} >= -2 AND rx_v{ix} <= 1) THEN" in text  # cf1: axis 1 within +-170 degrees
    iiwa = write_program(library, str(MODELS / "cells" / "iiwa_cell.yaml"), "rapid", 1, tmp_path / "iiwa")
    assert "ConfJ \\Off;" in iiwa.read_text()  # a 7-axis arm: confdata is not defined, none is checked


def test_the_pc_sends_the_quadrants_of_the_solution_nearest_the_work_posture():
    pick = {s.name: s for s in _table(Library.load([str(MODELS)]))}["pick"]
    right, left = _pose(0.45, -0.25, 0.1), _pose(0.55, 0.3, 0.1)
    values = pc_pack(pick, {"approach": right, "grip": left, "depart": right}, "rapid", IRB_PATH)
    chain = ARM.configurator().arm.chain
    assert values[7:11] == list(abb_confdata(chain, _posture(right)))
    assert values[18:22] == list(abb_confdata(chain, _posture(left)))
    assert values[7] == -1 and values[18] == 0  # axis 1 on either side of 0: the quadrant is per target


def test_a_pick_goes_to_the_configuration_the_pc_sent_and_a_wrong_one_stops_before_motion(tmp_path):
    library = Library.load([str(MODELS)])
    pc = PcServer()
    program = write_program(library, str(IRB_PATH), "rapid", pc.port, tmp_path / "rapid")
    pick = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}["pick"]
    loaded, lang = load_program(program, "rapid")
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec()), arm=ARM.configurator().arm).start()
    poses = {"approach": _pose(0.45, -0.25, 0.12), "grip": _pose(0.45, -0.25, 0.04), "depart": _pose(0.45, -0.25, 0.12)}
    try:
        pc.accept(15.0)
        reader = Reader(pc)
        assert reader.next().type is p.MessageType.HELLO
        values = pc_pack(pick, poses, "rapid", IRB_PATH)
        pc.send(p.encode(p.command(1, pick.id, values), p.ENCODING_OF["rapid"]))
        reply = reader.next(60.0)
        assert reply.code == p.Status.OK, (reply, run.error)
        [(robconf, axes)] = run.runtime.solutions  # the one MoveJ (approach), checked under ConfJ \On
        assert list(robconf) == values[7:11]
        assert np.radians(axes) == pytest.approx(_posture(poses["approach"]), abs=1e-3)  # the PC's solution
        moved = len(cell.motions())
        wrong = list(values)
        wrong[7] = 0  # cf1 0 for a target at axis 1 = -29 degrees: an integer in range, the wrong quadrant
        pc.send(p.encode(p.command(2, pick.id, wrong), p.ENCODING_OF["rapid"]))
        with pytest.raises(ConnectionError):
            reader.next(15.0)  # the controller stopped on the error: no reply, socket closed
        assert run.join(10.0)
        asked = str([0, *(int(v) for v in values[8:11])])
        assert run.error is not None and run.error.code == "config" and f"configuration {asked}" in run.error.message
        assert len(cell.motions()) == moved  # stopped before the MoveJ moved
    finally:
        run.stop(10.0)
        pc.close()


@pytest.mark.parametrize(
    "index, value",
    [(7, 0.5), (7, -3), (8, 4), (10, 8), (10, -1)],  # not an integer; beyond axis 1's, axis 4's stops; cfx 3 bits
)
def test_a_configuration_that_is_not_integers_in_range_gets_bad_value_and_no_motion(tmp_path, index, value):
    library = Library.load([str(MODELS)])
    pc = PcServer()
    program = write_program(library, str(IRB_PATH), "rapid", pc.port, tmp_path / "rapid")
    table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
    loaded, lang = load_program(program, "rapid")
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec()), arm=ARM.configurator().arm).start()
    try:
        pc.accept(15.0)
        reader = Reader(pc)
        reader.next()
        move = table["move_ptp"]
        values = pc_pack(move, {"target": _pose(0.5, 0.1, 0.2), "speed": 0.5}, "rapid", IRB_PATH)
        values[index] = value
        pc.send(p.encode(p.command(1, move.id, values), p.ENCODING_OF["rapid"]))
        reply = reader.next(30.0)
        assert (reply.seq, reply.code) == (1, p.Status.BAD_VALUE) and cell.motions() == []
        assert run.error is None  # refused, still serving
    finally:
        run.stop(10.0)
        pc.close()


def test_the_pc_refuses_a_target_the_arm_cannot_reach_before_sending():
    library = Library.load([str(MODELS)])
    move = {s.name: s for s in _table(library)}["move_ptp"]

    class Link:  # the PC's link: must never be asked to send
        table = {move.id: move}
        config = RobotConfig("127.0.0.1", 0, "rapid", arm=ARM)
        sent: list = []

        def call(self, skill_id, values, timeout=0.0):
            self.sent.append(values)
            return ()

    link = Link()
    far = _pose(0.85, 0.85, 0.1)  # inside the workspace box, 1.2 m from axis 1: beyond the 0.9 m reach
    with pytest.raises(
        RunError, match=r"move_ptp: not sent, target: the arm reaches TCP pose \[0.85, 0.85, 0.1\]"
    ) as refused:
        Context({}, link).robot(move.id, {"target": far, "speed": 0.5})
    # the arm's own configuration solve refused it (its search of an unreachable pose takes seconds: done once)
    assert isinstance(refused.value.__context__, Unreachable)
    assert link.sent == []


def test_an_axis_on_a_quadrant_boundary_is_in_both_quadrants_and_no_further():
    chain = ARM.configurator().arm.chain
    q = np.radians([-30.0, 40.0, 20.0, 0.003, 30.0, -20.0])  # axis 4 a rounding away from 0
    conf = abb_confdata(chain, q)
    assert conf[1] == 0 and matches(conf, q, (conf[0], -1, conf[2], conf[3]))
    assert not matches(conf, q, (conf[0], 1, conf[2], conf[3])) and not matches(conf, q, (0, 0, conf[2], conf[3]))
    q[3] = math.radians(-2 * QUADRANT_TOL_DEG)
    assert not matches(abb_confdata(chain, q), q, (conf[0], 0, conf[2], conf[3]))


@pytest.mark.sim
def test_the_demo_assembly_runs_on_the_irb1200_with_every_movej_under_confj_on(vendor_run):
    code, report, stderr = vendor_run(IRB_PATH.name)
    assert code == 0, (report.get("robot_connections"), stderr[-2000:])
    assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6
    assert all(part["position_error_mm"] < 1.0 for part in report["parts"]), report["parts"]
    [session] = report["robot_connections"]
    ptp = sum(1 for op in report["cell_operations"] if op["op"] == "move_ptp")
    assert ptp > 0 and session["configurations_checked"] == ptp  # every MoveJ checked against its robconf


def _table(library: Library) -> list:
    from actgen.languages import generate

    return load_table(json.loads(generate(library, ["rapid"], config_from_cell(IRB)).files["skill_table.json"]))


class Reader:
    """The PC's view of the robot's messages (HELLO, replies) on the accepted connection."""

    def __init__(self, pc: PcServer):
        self.pc, self.decoder, self.pending = pc, p.Decoder(p.ENCODING_OF["rapid"]), []

    def next(self, timeout: float = 15.0) -> p.Message:
        return self.pc.receive(self.decoder, self.pending, timeout)


def test_a_cell_whose_urdf_the_reader_cannot_take_gets_no_configuration_on_either_side():
    """The UR5e's URDF (drake namespace) is not one the kinematics reader takes: the generator warns,
    the program runs ConfJ \\Off, and the PC, deciding the same way, sends [0, 0, 0, 0]."""
    from actgen.languages import generate

    config = config_from_cell(load_cell(MODELS / "cells" / "ur5e_cell.yaml"))
    result = generate(Library.load([str(MODELS)]), ["rapid"], config)
    assert "ConfJ \\Off;" in result.files["rapid/actgen_selector.mod"]
    assert any("cannot be read for its kinematics" in w.message for w in result.warnings)
    assert config.arm.configurator().confdata(Pose.coerce(_pose(0.4, 0.2, 0.2))) == (0, 0, 0, 0)
