"""Robot configuration of Cartesian PTP targets (issue 14 item 9): the KUKA Status and ABB confdata
bits computed from a cell's URDF, the KRL program's E6POS PTP targets carrying the Status of the
cell's work posture, and the KRL interpreter choosing and checking the solution as KSS does."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pytest
from robotcode_helpers import PcServer, RecordingCell

from actgen.cell import IoSpec, load_cell
from actgen.codegen.generator import config_from_cell
from actgen.geometry import Pose
from actgen.geometry.kinematics import (
    Chain,
    abb_confdata,
    arm_of,
    kuka_status,
    kuka_turn,
    pose_matrix,
    solve,
    stretched_angle,
)
from actgen.languages import load_program
from actgen.languages.krl.backend import work_status
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.wire import protocol as p
from actgen.wire.skilltable import load_table
from actgen.wire.units import pack

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
KR6, IRB = (load_cell(MODELS / "cells" / name) for name in ("kr6_cell.yaml", "irb1200_cell.yaml"))


def arm(cell):
    return arm_of(cell.robot.urdf, cell.robot.flange_link, cell.robot.home_joints)


def test_status_and_confdata_of_known_postures():
    kr6, irb = arm(KR6), arm(IRB)
    home = list(KR6.robot.home_joints)  # A2 -90, A3 +90, A5 +90: KUKA's usual posture, Status 'B010'
    assert kuka_status(kr6.chain, home) == 2 and kuka_turn(home) == 0b000010
    flipped = [0.0, -math.pi / 2, math.pi / 2, 0.0, -math.pi / 2, 0.0]
    assert kuka_status(kr6.chain, flipped) == 6  # A5 negative: wrist flipped
    stretched = stretched_angle(kr6.chain)
    assert math.degrees(stretched) == pytest.approx(math.degrees(math.atan2(0.035, 0.42)), abs=1e-6)  # the A3-A4 offset
    elbow_down = [0.0, -0.3, stretched - 0.5, 0.0, math.pi / 2, 0.0]
    assert kuka_status(kr6.chain, elbow_down) & 2 == 0
    overhead = [0.0, -2.6, 1.2, 0.0, math.pi / 2, 0.0]  # lower arm leaning back past the A1 axis
    frames = kr6.chain.frames(overhead)
    assert frames[4][0, 3] < 0 and kuka_status(kr6.chain, overhead) & 1 == 1
    assert abb_confdata(irb.chain, list(IRB.robot.home_joints)) == (0, 0, 0, 0)  # ABB's calibration posture
    assert abb_confdata(irb.chain, [math.radians(100), 0, 0, math.radians(-10), -0.5, math.radians(200)]) == (
        1,
        -1,
        2,
        1,
    )


def test_every_solution_reaches_the_target_and_the_twins_differ_in_status():
    kr6 = arm(KR6)
    q = np.array(KR6.robot.home_joints) + [0.3, 0.1, -0.2, 0.2, 0.3, -0.4]
    target = kr6.chain.flange_pose(q)
    found = kr6.solutions(target)
    assert {kuka_status(kr6.chain, s) for s in found} == {2, 6}
    for solution in found:
        assert np.allclose(kr6.chain.flange_pose(solution), target, atol=1e-5)


def test_the_generated_krl_ptp_targets_carry_the_cells_status(tmp_path):
    library = Library.load([str(MODELS)])
    program = write_program(library, str(MODELS / "cells" / "kr6_cell.yaml"), "krl", 1, tmp_path / "krl")
    dat = program.with_suffix(".dat").read_text()
    assert "DECL E6POS ptp_tgt = {X 0.0, Y 0.0, Z 0.0, A 0.0, B 0.0, C 0.0, S 2}" in dat
    assert "PTP ptp_tgt" in program.read_text() and "PTP tgt\n" not in program.read_text()
    iiwa = write_program(library, str(MODELS / "cells" / "iiwa_cell.yaml"), "krl", 1, tmp_path / "iiwa")
    assert "ptp_tgt" not in iiwa.read_text()  # a 7-axis arm has no 6-axis Status: FRAME targets as before


def _program(folder: Path, target: str) -> Path:
    folder.mkdir()
    (folder / "Cfg.src").write_text(
        f"DEF Cfg( )\n  $TOOL = {{X 0.0, Y 0.0, Z 90.0, A 180.0, B 0.0, C 0.0}}\n  PTP {target}\nEND\n"
    )
    (folder / "Cfg.dat").write_text("DEFDAT Cfg\nENDDAT\n")
    return folder / "Cfg.src"


@pytest.mark.parametrize("status, turn, reached", [(2, None, 2), (6, None, 6), (3, None, None), (2, 0b100000, None)])
def test_the_krl_interpreter_takes_the_programmed_status_or_stops(tmp_path, status, turn, reached):
    turn_text = f", T {turn}" if turn is not None else ""
    target = f"{{X 550.0, Y -100.0, Z 200.0, A 180.0, B 0.0, C 180.0, S {status}{turn_text}}}"
    loaded, lang = load_program(_program(tmp_path / "p", target), "krl")
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec()), arm=arm(KR6))
    run.run()
    if reached is None:
        assert run.error is not None and run.error.code == "config" and f"Status {status}" in str(run.error), run.error
        assert cell.motions() == []  # refused before any motion
    else:
        assert run.error is None, run.error
        assert len(cell.motions()) == 1 and run.runtime.solutions[0][0] == reached
        axes = run.runtime.solutions[0][1]
        assert (axes[4] < 0) == (reached == 6)  # the wrist flipped exactly when Status asked for it


def test_a_pick_on_the_kr6_cell_keeps_the_work_status(tmp_path):
    """The generated program, the PC's pick over the link, the interpreter checking every PTP."""
    library = Library.load([str(MODELS)])
    pc = PcServer()
    program = write_program(library, str(MODELS / "cells" / "kr6_cell.yaml"), "krl", pc.port, tmp_path / "krl")
    table = {s.name: s for s in load_table(json.loads((program.parent.parent / "skill_table.json").read_text()))}
    loaded, lang = load_program(program, "krl")
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec()), arm=arm(KR6)).start()
    decoder = p.Decoder(p.ENCODING_OF["krl"])
    try:
        pc.accept(15.0)
        messages: list = []
        deadline = time.monotonic() + 15
        while not messages and time.monotonic() < deadline:
            messages = decoder.feed(pc.conn.recv(4096))
        assert messages[0].type is p.MessageType.HELLO
        pick = table["pick"]
        down = [0.0, 1.0, 0.0, 0.0]
        poses = {
            "approach": {"position": [0.55, -0.25, 0.12], "quaternion": down},
            "grip": {"position": [0.55, -0.25, 0.031], "quaternion": down},
            "depart": {"position": [0.55, -0.25, 0.12], "quaternion": down},
        }
        pc.send(p.encode(p.command(1, pick.id, pack(pick, poses, "krl")), p.ENCODING_OF["krl"]))
        reply = None
        while reply is None and time.monotonic() < deadline + 30:
            for message in decoder.feed(pc.conn.recv(4096)):
                if message.type is p.MessageType.REPLY:
                    reply = message
        assert reply is not None and reply.code == p.Status.OK, (reply, run.error)
        assert run.runtime.solutions and all(status == 2 for status, _ in run.runtime.solutions)
        assert all(axes[4] > 0 for _, axes in run.runtime.solutions)  # the wrist never flipped
    finally:
        run.stop(10.0)
        pc.listener.close()


def test_a_target_beside_the_robot_is_solved_the_short_way():
    """The demo's wait pose stands at A1 = -90 degrees: the solver starts from the work posture
    turned towards the target (it once found no solution, and the program stopped)."""
    kr6 = arm(KR6)
    tcp = KR6.tool.tcp
    target = Pose.from_krl([0.0, 550.0, 500.0, 0.0, 0.0, 180.0])
    flange = pose_matrix(target.position, target.quaternion) @ np.linalg.inv(pose_matrix(tcp.position, tcp.quaternion))
    found = kr6.solutions(flange)
    assert {kuka_status(kr6.chain, q) for q in found} == {2, 6}
    assert all(abs(math.degrees(q[0]) + 90.0) < 0.5 for q in found)


def test_a_target_beyond_the_links_reach_is_refused_without_a_search(monkeypatch):
    """The solver refused a target 3 m away only after its seeds' 300 iterations each (seconds);
    the links' lengths bound where the flange can be, so such a target is refused at once."""
    arm = config_from_cell(KR6).arm.configurator().arm
    home = np.asarray(arm.home, dtype=float)
    at_home = arm.chain.flange_pose(home)
    assert np.allclose(solve(arm.chain, at_home, home + 0.05), home, atol=1e-3)  # a reachable one is solved
    far = at_home.copy()
    far[:3, 3] = [2.0, 0.0, 0.4]  # 2 m from axis 1; the KR 6's links add up to about 1 m
    frames = []
    real = Chain.frames
    monkeypatch.setattr(Chain, "frames", lambda chain, q: frames.append(1) or real(chain, q))
    assert solve(arm.chain, far, home, iterations=300) is None and frames == []  # not one iteration
    assert arm.solutions(far) == []


@pytest.mark.sim
def test_the_demo_assembly_runs_on_the_kr6_with_every_ptp_checked(vendor_run):
    """The whole assembly with the KRL program in its interpreter as the KR 6's controller (the
    cell process passes the arm, so every PTP goes through the Status check), at seed 8: in the
    old layout (block_1 at x 0.40) that start jitter put the first pick's descent through A5 = 0
    and the program stopped ("move_lin refused before any motion")."""
    code, report, stderr = vendor_run("kr6_cell.yaml")
    assert code == 0, (report.get("failure"), report.get("robot_connections"), stderr[-2000:])
    assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6
    assert report["robot_connections"][0]["motions"] > 0


def _rapid_program(folder: Path, robtarget: str, conf: str) -> Path:
    folder.mkdir()
    path = folder / "Cfg.mod"
    path.write_text(
        f"MODULE Cfg\n  CONST robtarget p10 := {robtarget};\n  PROC main()\n    ConfJ \\{conf};\n"
        "    MoveJ p10, v100, fine, tool0;\n  ENDPROC\nENDMODULE\n"
    )
    return path


@pytest.mark.parametrize(
    "conf, shift, moves",
    [
        ("On", (0, 0, 0, 0), True),
        ("On", (-1, 0, 0, 0), False),
        ("On", (0, 0, 0, 1), False),
        ("Off", (-1, 0, 0, 0), True),
    ],
)
def test_rapid_confj_on_refuses_a_configuration_the_arm_cannot_take(tmp_path, conf, shift, moves):
    irb = arm(IRB)
    q = np.array(IRB.robot.home_joints) + [0.3, 0.2, -0.1, 0.25, 0.2, 0.35]  # every quadrant 0, cfx 0
    pose = irb.chain.flange_pose(q)
    robconf = [a + b for a, b in zip(abb_confdata(irb.chain, q), shift)]
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(pose[:3, :3]).as_quat()
    trans = ", ".join(f"{v * 1000:.4f}" for v in pose[:3, 3])
    conf_text = ", ".join(map(str, robconf))
    robtarget = f"[[{trans}], [{w:.9f}, {x:.9f}, {y:.9f}, {z:.9f}], [{conf_text}], [9E9, 9E9, 9E9, 9E9, 9E9, 9E9]]"
    loaded, lang = load_program(_rapid_program(tmp_path / "p", robtarget, conf), "rapid")
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec()), arm=irb)
    run.run()
    if moves:
        assert run.error is None, run.error
        assert len(cell.motions()) == 1
        if conf == "On":
            assert run.runtime.solutions[0][0] == tuple(robconf)
            assert run.runtime.solutions[0][1] == pytest.approx([math.degrees(a) for a in q], abs=0.01)
    else:
        assert run.error is not None and run.error.code == "config" and str(robconf) in str(run.error), run.error
        assert cell.motions() == []


def _poses(value):
    """(pose, in the part's frame?) of a recipe parameter: literal poses, ``local`` ones of ``output_of``."""
    if isinstance(value, list):
        for inner in value:
            yield from _poses(inner)
    elif isinstance(value, dict) and "output_of" in value:
        yield from ((pose, True) for pose, _ in _poses(value["local"]))
    elif isinstance(value, dict):
        yield Pose.coerce(value), False


RECIPES = ("assembly.json", "assembly_tasks.json", "scan_tracked.json")


def test_the_work_status_is_the_status_of_every_shipped_target_on_the_kr6(monkeypatch):
    """KRL programs one Status, the work posture's, for every PTP (RAPID gets its configuration per
    target). That is right when the posture the arm takes for each target (the solution nearest the
    work posture, which the PC would send per target) has that Status: checked for every robot pose
    of the shipped recipes, those in a localised part's frame at every part's start jittered to the
    extremes. Turn does change across them (A1 and A6 change sign), so it stays unprogrammed."""
    configurator = config_from_cell(KR6).arm.configurator()
    chain = configurator.arm.chain
    solve, solved = type(configurator.arm).solutions, {}

    def solutions(arm, flange):  # each pose solved once: posture() below asks for the same flange target again
        key = (id(arm), flange.tobytes())
        return solved[key] if key in solved else solved.setdefault(key, solve(arm, flange))

    monkeypatch.setattr(type(configurator.arm), "solutions", solutions)
    world, local = [], []
    for name in RECIPES:
        for skill in json.loads((MODELS / "recipes" / name).read_text())["skills"]:
            for key, value in skill["parameters"].items():
                in_part = skill["type"].endswith("_localized") and key != "wait_pose"
                for pose, relative in _poses(value) if key != "features" else ():
                    (local if relative or in_part else world).append(pose)
    jitter, turn_deg = KR6.sim.start_jitter_m, KR6.sim.start_jitter_deg
    poses = list(world)
    for part in (movable for movable in KR6.parts if not movable.fixed):
        x, y, z = part.start.position
        for dx, dy, angle in ((-jitter, -jitter, -turn_deg), (jitter, jitter, turn_deg), (jitter, -jitter, 0.0)):
            frame = Pose((x + dx, y + dy, z), Pose.from_euler_deg([0.0, 0.0, angle]).quaternion)
            poses.extend(frame * pose for pose in local)
    assert len(world) > 10 and len(local) > 10
    flange_of_tcp = np.linalg.inv(pose_matrix(KR6.tool.tcp.position, KR6.tool.tcp.quaternion))
    status = work_status(config_from_cell(KR6))
    for pose in poses:  # the programmed Status is reachable: the interpreter (and KSS) take that posture
        found = configurator.arm.solutions(pose_matrix(pose.position, pose.quaternion) @ flange_of_tcp)
        assert status in {kuka_status(chain, q) for q in found}, pose
    nearest = [configurator.posture(pose) for pose in poses]
    # and it is the posture nearest the work posture: the layout keeps every target's wrist at least
    # 10 degrees from its singularity (A5 = 0, where both wrist sides would be as near)
    assert min(abs(math.degrees(q[4])) for q in nearest) >= 10.0
    assert all(kuka_status(chain, q) == 2 for q in nearest)
    assert len({kuka_turn(q) for q in nearest}) > 1
