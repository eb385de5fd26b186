"""Value ranges on the robot side: where they come from (``codegen.ranges``), the shared check
(``skilltable.check_command``), the PC's refusal before sending, and the virtual controller.

The generated KRL/URScript/RAPID selectors are driven through their interpreters in
``tests/robotcode/test_generated_selectors.py`` (an out-of-range speed gets BAD_VALUE, no motion).
"""

from __future__ import annotations

import json
import socket
import threading
from pathlib import Path

import pytest
import yaml
from codegen_paths import CELL, MODELS, pc_pack

from actgen.cell import LimitsSpec, load_cell
from actgen.codegen.backends.base import CodegenError, GenerateConfig
from actgen.codegen.generator import config_from_cell
from actgen.codegen.lowering import lower
from actgen.errors import ModelError
from actgen.languages import generate
from actgen.library import Library
from actgen.sim.controller import VirtualController
from actgen.wire import protocol as p
from actgen.wire.skilltable import Box, Interval, Signature, Slot, SlotKind, check_command, load_table, value_errors
from actgen.wire.support import Context, RobotConfig, RunError

LANGUAGES = ["krl", "urscript", "rapid"]
DOWN = [0.0, 1.0, 0.0, 0.0]
TARGET = {"position": [0.5, 0.0, 0.3], "quaternion": DOWN}


@pytest.fixture(scope="module")
def table(shipped_files) -> dict[str, Signature]:
    return {s.name: s for s in load_table(json.loads(shipped_files["skill_table.json"]))}


def _slot(signature: Signature, name: str) -> Slot:
    return next(s for s in signature.params if s.name == name)


def _library(tmp_path: Path, skill_yaml: str, extra: str = "") -> Library:
    """The shipped primitives (and ``extra`` ones) plus one skill written for the test."""
    folder = tmp_path / "models"
    (folder / "primitives").mkdir(parents=True)
    for name in ("motion.yaml", "io.yaml"):
        (folder / "primitives" / name).write_text((MODELS / "primitives" / name).read_text())
    if extra:
        (folder / "primitives" / "extra.yaml").write_text(extra)
    (folder / "skill.yaml").write_text(skill_yaml)
    library = Library.load([str(folder)])
    library.raise_for_errors()
    return library


def _skill(nodes: str, params: str = "  - {name: target, type: Pose, unit: m}\n") -> str:
    return (
        f"activity: probe\nlayer: skill\nparameters:\n{params}lanes: [robot]\nnodes:\n"
        f"  - {{id: start, kind: initial, lane: robot}}\n{nodes}  - {{id: done, kind: final, lane: robot}}\n"
    )


# --- where ranges come from ------------------------------------------------------------------------


def test_every_number_gets_a_range_and_every_pose_the_workspace(table):
    limits = LimitsSpec()
    assert _slot(table["move_ptp"], "speed").range == Interval(0.01, limits.ptp_speed)
    assert _slot(table["move_lin"], "speed").range == Interval(0.001, limits.tcp_speed)
    assert _slot(table["follow_path"], "speed").range == Interval(0.001, limits.tcp_speed)
    assert _slot(table["scan"], "speed").range == Interval(0.001, limits.tcp_speed)  # reaches follow_path's speed
    assert _slot(table["dwell"], "seconds").range == Interval(0.0, limits.dwell_s)
    for signature in table.values():
        for slot in signature.params:
            if slot.kind in (SlotKind.FLOAT, SlotKind.INT):
                assert slot.range is not None and slot.range.lo <= slot.range.hi, (signature.name, slot.name)
            if slot.kind in (SlotKind.POSE, SlotKind.POSE_LIST):
                assert slot.workspace == Box(limits.workspace_min, limits.workspace_max), (signature.name, slot.name)
        assert all(s.range is None and s.workspace is None for s in signature.outputs)
        assert Signature.from_json(json.loads(json.dumps(signature.to_json()))) == signature


def test_cell_limits_reach_the_table_the_hash_and_every_language(tmp_path, shipped, shipped_files):
    cell = tmp_path / "cell.yaml"
    data = yaml.safe_load(CELL.read_text())
    data["limits"] = {
        "tcp_speed": 0.25,
        "dwell_s": 5,
        "workspace_min": [-0.8, -0.8, 0.0],
        "workspace_max": [0.8, 0.8, 1.0],
    }
    cell.write_text(yaml.safe_dump(data))
    files = generate(shipped, config=config_from_cell(load_cell(cell))).files
    signatures = {s.name: s for s in load_table(json.loads(files["skill_table.json"]))}
    assert _slot(signatures["move_lin"], "speed").range == Interval(0.001, 0.25)
    assert _slot(signatures["dwell"], "seconds").range == Interval(0.0, 5.0)
    assert (
        json.loads(files["skill_table.json"])["library_hash"]
        != json.loads(shipped_files["skill_table.json"])["library_hash"]
    )
    lin = signatures["move_lin"].id
    krl, ur, rapid = (
        files["krl/actgen_selector.src"],
        files["urscript/actgen_selector.script"],
        files["rapid/actgen_selector.mod"],
    )
    assert f"CASE {lin}\n" in krl and "PoseOk(1) AND NumOk(7, 0.001, 0.25))" in krl
    assert (
        "(rx_v[k] >= -800.0) AND (rx_v[k] <= 800.0)" in krl
        and "(rx_v[k + 2] >= 0.0) AND (rx_v[k + 2] <= 1000.0)" in krl
    )
    assert "pose_ok(0) and num_ok(6, 0.001, 0.25))" in ur and "(rx_v[k + 2] <= 1.0)" in ur
    assert "PoseOk(1) AND NumOk(12, 0.001, 0.25));" in rapid and "rx_v{ix} >= 0.0 AND rx_v{ix} <= 1000.0" in rapid


def test_a_parameter_feeding_two_operations_gets_the_intersection(tmp_path):
    nodes = (
        "  - {id: a, kind: call, lane: robot, behavior: move_ptp, args: {target: $target, speed: $speed}}\n"
        "  - {id: b, kind: call, lane: robot, behavior: move_lin, args: {target: $target, speed: $speed}}\n"
    )
    params = "  - {name: target, type: Pose, unit: m}\n  - {name: speed, type: float, default: 0.2}\n"
    library = _library(tmp_path, _skill(nodes, params) + "flow: [start, a, b, done]\n")
    probe = next(s for s in lower(library, limits=LimitsSpec(tcp_speed=0.3)).signatures if s.name == "probe")
    assert _slot(probe, "speed").range == Interval(0.01, 0.3)  # move_ptp's minimum, move_lin's maximum


@pytest.mark.parametrize(
    "nodes,params,message",
    [
        (
            "  - {id: a, kind: call, lane: robot, behavior: move_lin, args: {target: $target, speed: -0.05}}\n",
            None,
            r"skill.yaml:\d+: element \"a\": argument 'speed' = -0.05: move_lin.speed must lie in \[0.001, 0.5\] m/s",
        ),
        (
            "  - {id: a, kind: call, lane: robot, behavior: dwell, args: {seconds: 7200}}\n",
            None,
            r"element \"a\": argument 'seconds' = 7200: dwell.seconds must lie in \[0, 60\] s",
        ),
        (
            "  - {id: a, kind: call, lane: robot, behavior: move_lin, args: {target: $target, speed: $speed}}\n",
            "  - {name: target, type: Pose, unit: m}\n  - {name: speed, type: float, default: 2.0}\n",
            r"skill.yaml:\d+: element \"probe\": default of parameter 'speed' = 2.0: move_lin.speed must lie in "
            r"\[0.001, 0.5\]",
        ),
        (
            "  - {id: a, kind: call, lane: robot, behavior: move_ptp, args: {target: {position: [0.4, 0.0, -0.5], "
            "quaternion: [0, 1, 0, 0]}}}\n",
            None,
            r"element \"a\": argument 'target' = .*: move_ptp.target position \[0.4, 0.0, -0.5\] is outside the cell's "
            r"workspace",
        ),
    ],
)
def test_literals_and_defaults_the_robot_would_refuse_are_errors_naming_the_element(tmp_path, nodes, params, message):
    library = _library(
        tmp_path, _skill(nodes, params or "  - {name: target, type: Pose, unit: m}\n") + "flow: [start, a, done]\n"
    )
    with pytest.raises(ModelError, match=message):  # the catalogue's rules, at the call site
        generate(library, ["krl"])


def test_limits_without_a_valid_value_and_an_inverted_workspace_are_errors(shipped):
    with pytest.raises(
        CodegenError, match=r"move_ptp.speed at move: the cell's limits leave no valid value \(range \[0.01, 0.005\]\)"
    ):
        lower(shipped, limits=LimitsSpec(ptp_speed=0.005))
    with pytest.raises(CodegenError, match="workspace_min .* must lie below workspace_max"):
        # the cell file refuses an inverted box itself; the generator checks again (model_construct skips validation)
        generate(
            shipped,
            ["rapid"],
            GenerateConfig(limits=LimitsSpec.model_construct(workspace_min=(0, 0, 0), workspace_max=(1, 1, 0))),
        )
    with pytest.raises(ValueError, match="workspace_min must be below workspace_max on every axis"):
        LimitsSpec(workspace_min=(0, 0, 0), workspace_max=(1, 1, 0))


def test_a_number_computed_on_the_robot_cannot_feed_a_ranged_argument(tmp_path):
    primitive = (
        "activities:\n  - activity: read_delay\n    layer: primitive\n    outputs: [{name: delay, type: float}]\n"
        "    lanes: [robot]\n"
        "    nodes:\n      - {id: start, kind: initial, lane: robot}\n"
        "      - {id: read, kind: action, lane: robot, op: read_delay, outputs: [{name: delay, type: float}], "
        "duration: 0.1}\n"
        "      - {id: done, kind: final, lane: robot}\n    flow: [start, read, done]\n"
        "    edges: [{from: read.delay, to: $delay}]\n"
    )
    nodes = (
        "  - {id: r, kind: call, lane: robot, behavior: read_delay}\n"
        "  - {id: w, kind: call, lane: robot, behavior: dwell}\n"
    )
    skill = _skill(nodes) + "flow: [start, r, w, done]\nedges: [{from: r.delay, to: w.seconds}]\n"
    library = _library(tmp_path, skill, primitive)
    with pytest.raises(
        CodegenError, match="dwell.seconds at w_wait is computed on the robot and cannot be range-checked"
    ):
        lower(library)


# --- the shared robot-side check -------------------------------------------------------------------


@pytest.mark.parametrize("language", LANGUAGES)
def test_check_command_refuses_numbers_outside_their_range(table, language):
    lin, dwell = table["move_lin"], table["dwell"]
    hi = _slot(lin, "speed").range.hi

    def status(signature, params):
        return check_command(
            p.command(1, signature.id, pc_pack(signature, params, language)),
            {s.id: s for s in table.values()},
            language,
            0,
        )

    for speed in (-0.1, 0.0, 0.0009, hi + 1e-6, 1e5):
        assert status(lin, {"target": TARGET, "speed": speed}) is p.Status.BAD_VALUE, speed
    for speed in (0.001, 0.1, hi):
        assert status(lin, {"target": TARGET, "speed": speed}) is p.Status.OK, speed
    assert status(dwell, {"seconds": -0.5}) is p.Status.BAD_VALUE
    assert status(dwell, {"seconds": 0.0}) is p.Status.OK
    assert status(dwell, {"seconds": 61.0}) is p.Status.BAD_VALUE
    errors = value_errors(lin, pc_pack(lin, {"target": TARGET, "speed": -0.1}, language), language)
    assert errors == ["speed = -0.1 is outside [0.001, 0.5]"]


@pytest.mark.parametrize("language", LANGUAGES)
def test_positions_outside_the_workspace_are_refused_in_each_languages_units(table, language):
    scan, lin = table["scan"], table["move_lin"]
    signatures = {s.id: s for s in table.values()}
    edge = {"position": [1.1, -1.1, -0.02], "quaternion": DOWN}  # on the box's corner: inside
    beyond = {"position": [0.5, 0.0, -0.03], "quaternion": DOWN}
    for target, expected in ((TARGET, p.Status.OK), (edge, p.Status.OK), (beyond, p.Status.BAD_VALUE)):
        message = p.command(1, lin.id, pc_pack(lin, {"target": target, "speed": 0.1}, language))
        assert check_command(message, signatures, language, 0) is expected, target
    path = pc_pack(
        scan, {"approach": TARGET, "depart": TARGET, "speed": 0.05, "path": [TARGET, TARGET, beyond]}, language
    )
    assert check_command(p.command(1, scan.id, path), signatures, language, 0) is p.Status.BAD_VALUE
    assert value_errors(scan, path, language) == [
        f"path[2]: position {[round(v, 4) for v in pc_pack(lin, {'target': beyond, 'speed': 0.1}, language)[:3]]} is "
        "outside the workspace"
    ]


# --- the PC refuses before sending ------------------------------------------------------------------


class _Link:
    def __init__(self, table):
        self.table, self.config, self.sent = table, RobotConfig("127.0.0.1", 0, "krl"), []

    def call(self, skill_id, values, timeout=0.0):
        self.sent.append((skill_id, values))
        return ()


def test_the_pc_never_sends_a_command_the_robot_would_refuse(table):
    link = _Link({s.id: s for s in table.values()})
    context = Context({}, link)  # type: ignore[arg-type]
    lin = table["move_lin"]
    with pytest.raises(RunError, match=r"move_lin: not sent, the robot refuses speed = -0.2 is outside \[0.001, 0.5\]"):
        context.robot(lin.id, {"target": TARGET, "speed": -0.2})
    assert link.sent == []
    context.robot(lin.id, {"target": TARGET, "speed": 0.2})
    assert [sid for sid, _ in link.sent] == [lin.id]


# --- the virtual controller --------------------------------------------------------------------------


@pytest.mark.parametrize("language", LANGUAGES)
def test_the_virtual_controller_replies_bad_value_and_never_runs_the_case(table, language):
    ran: list[tuple[str, dict]] = []
    controller = VirtualController(
        {s.id: s for s in table.values()}, 4711, language, lambda name, params: ran.append((name, dict(params))) or {}
    )
    server = socket.create_server(("127.0.0.1", 0))
    thread = threading.Thread(target=controller.serve, args=("127.0.0.1", server.getsockname()[1], 1), daemon=True)
    thread.start()
    server.settimeout(10)
    connection, _ = server.accept()
    connection.settimeout(10)
    encoding, decoder, pending = p.ENCODING_OF[language], p.Decoder(p.ENCODING_OF[language]), []

    def receive() -> p.Message:
        while not pending:
            pending.extend(decoder.feed(connection.recv(65536)))
        return pending.pop(0)

    def send(seq: int, signature: Signature, params: dict) -> p.Message:
        connection.sendall(p.encode(p.command(seq, signature.id, pc_pack(signature, params, language)), encoding))
        return receive()

    assert receive().type is p.MessageType.HELLO
    lin, dwell = table["move_lin"], table["dwell"]
    assert (
        send(1, lin, {"target": TARGET, "speed": -0.1}).code,
        send(2, lin, {"target": TARGET, "speed": 3.0}).code,
    ) == (p.Status.BAD_VALUE,) * 2
    assert send(3, dwell, {"seconds": -1.0}).code == p.Status.BAD_VALUE
    assert ran == []
    assert send(4, lin, {"target": TARGET, "speed": 0.1}).code == p.Status.OK
    assert [name for name, _ in ran] == ["move_lin"] and ran[0][1]["speed"] == pytest.approx(0.1)
    connection.close()
    thread.join(10)
    server.close()
    assert controller.connections[0].commands == 1
