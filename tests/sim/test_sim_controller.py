"""The virtual robot controller: the robot side of the skill-selector protocol, byte for byte.

The cell runs in its own process (``actgen.runtime.processes.virtual``, forked: tests/forked_cli.py);
this test process plays the PC with the reference encoder of ``actgen.wire.protocol`` and never
builds a pybullet world itself.
"""

from __future__ import annotations

import json
import os
import socket

import pytest
from sim_helpers import CELL, MODELS, ROOT

import forked_cli
from actgen.codegen.lowering import lower
from actgen.library import Library
from actgen.linktoken import CELL_TOKEN_ENV
from actgen.recipe import load_recipe
from actgen.runtime.backends.controller import run_via_controller
from actgen.sim.remote import CellClient
from actgen.wire import protocol as p
from actgen.wire.skilltable import table_json
from actgen.wire.units import pack

pytestmark = pytest.mark.sim
XML = p.Encoding.XML
SERVICE_TOKEN = "test-service-token"


@pytest.fixture(scope="module")
def library():
    lib = Library.load([str(MODELS)])
    lib.raise_for_errors()
    return lib


@pytest.fixture(scope="module")
def cell_process(tmp_path_factory, library):
    """One cell process for the module's protocol tests: the robot side serves two connections
    (one per test), then stands still; it ends when the service client hangs up."""
    program = lower(library)
    table = tmp_path_factory.mktemp("table") / "skill_table.json"
    table.write_text(json.dumps(table_json(program.signatures)))
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(30)
    cell = forked_cli.popen_module(  # python -m actgen.runtime.processes.virtual, forked (tests/forked_cli.py)
        "actgen.runtime.processes.virtual",
        [
            "--cell",
            str(CELL),
            "--library",
            str(MODELS),
            "--pc",
            f"127.0.0.1:{server.getsockname()[1]}",
            "--skill-table",
            str(table),
            "--language",
            "krl",
            "--connections",
            "2",
        ],
        cwd=ROOT,
        env={**os.environ, CELL_TOKEN_ENV: SERVICE_TOKEN},
    )
    ready = json.loads(cell.stdout.readline())
    service = CellClient("127.0.0.1", ready["service_port"], token=SERVICE_TOKEN)
    yield server, program, service
    service.close()
    server.close()
    cell.wait(timeout=30)
    cell.close()


@pytest.fixture
def robot(cell_process):
    """A PC-side connection from the cell process, connected to it as the robot (a new one per test)."""
    server, program, service = cell_process
    connection, _ = server.accept()
    connection.settimeout(30)
    yield _Pc(connection, {s.name: s for s in program.signatures}, program.library_hash), service
    connection.close()


class _Pc:
    def __init__(self, connection, signatures, library_hash):
        self.connection, self.signatures, self.library_hash = connection, signatures, library_hash
        self.decoder = p.Decoder(XML)
        self.raw = b""

    def receive(self) -> p.Message:
        while True:
            data = self.connection.recv(4096)
            if not data:
                raise ConnectionError("robot closed the connection")
            self.raw += data
            messages = self.decoder.feed(data)
            if messages:
                return messages[0]

    def send(self, seq, name_or_id, params=None, values=None) -> p.Message:
        skill = self.signatures[name_or_id].id if isinstance(name_or_id, str) else name_or_id
        if values is None:
            values = pack(self.signatures[name_or_id], params, "krl") if params is not None else []
        self.connection.sendall(p.encode(p.command(seq, skill, values), XML))
        return self.receive()


DOWN = [0.0, 1.0, 0.0, 0.0]


def test_hello_and_replies_follow_the_protocol_byte_for_byte(robot):
    pc, service = robot
    pc.receive()
    before = len(service.report()["operations"])  # the cell process serves both tests of the module
    assert (
        pc.raw
        == p.encode(p.hello(pc.library_hash), XML)
        == (
            f'<Frame><H T="3" S="0" C="2" N="5"></H></Frame>'
            f'<Frame><D V1="{pc.library_hash}" V2="0" V3="0" V4="0" V5="0"></D></Frame>'
        ).encode()
    )
    pc.raw = b""
    assert pc.send(1, 0).code == p.Status.OK  # ping
    assert pc.raw == b'<Frame><H T="2" S="1" C="0" N="0"></H></Frame>'
    assert pc.send(1, 0).code == p.Status.BAD_SEQUENCE  # a resent command never runs twice
    assert pc.send(2, 999).code == p.Status.UNKNOWN_SKILL
    assert pc.send(3, "move_ptp", values=[400.0, 0.0, 300.0]).code == p.Status.BAD_COUNT
    assert (
        pc.send(4, "move_ptp", values=[400.0, 0.0, 300.0, 0.0, 120.0, 0.0, 0.5]).code == p.Status.BAD_VALUE
    )  # |B| > 90
    outside = pc.send(5, "move_ptp", {"target": {"position": [1.7, 0.0, 0.3], "quaternion": DOWN}, "speed": 0.5})
    assert outside.code == p.Status.BAD_VALUE  # outside the cell's workspace box
    backwards = pc.send(6, "move_ptp", {"target": {"position": [0.5, 0.0, 0.3], "quaternion": DOWN}, "speed": -0.5})
    assert (backwards.seq, backwards.code) == (6, p.Status.BAD_VALUE)  # a negative speed never reaches the cell
    assert len(service.report()["operations"]) == before
    far = pc.send(7, "move_ptp", {"target": {"position": [1.08, 0.0, 0.3], "quaternion": DOWN}, "speed": 0.5})
    assert far.code == p.Status.DEVICE_ERROR  # inside the box, beyond the arm's reach
    assert service.report()["operations"][-1]["moved"] is False  # refused before any motion
    near = pc.send(8, "move_ptp", {"target": {"position": [0.5, 0.0, 0.3], "quaternion": DOWN}, "speed": 0.5})
    assert (near.type, near.seq, near.code, near.values) == (p.MessageType.REPLY, 8, p.Status.OK, ())
    ops = service.report()["operations"][before:]
    assert [o["op"] for o in ops] == ["move_ptp", "move_ptp"] and ops[-1]["moved"] is True
    pc.connection.sendall(
        b'<Frame><H T="1" S="9" C="4"/></Frame>'
    )  # malformed header: MALFORMED with seq 0, then closed
    bad = pc.receive()
    assert (bad.seq, bad.code) == (0, p.Status.MALFORMED)
    with pytest.raises(ConnectionError):
        pc.receive()
    assert len(service.report()["operations"]) == before + 2  # nothing ran after the malformed frame


def test_pick_case_reports_the_vacuum_switch_as_its_ok_output(robot):
    pc, service = robot
    pc.receive()
    empty = {"position": [0.45, -0.15, 0.0], "quaternion": DOWN}  # bare table, clear of the blocks: nothing to grip
    above = {"position": [0.45, -0.15, 0.1], "quaternion": DOWN}
    reply = pc.send(
        1, "pick", {"approach": above, "grip": {"position": [0.45, -0.15, 0.002], "quaternion": DOWN}, "depart": above}
    )
    assert reply.code == p.Status.OK and reply.values == (0.0,)  # ok = false: the switch tells the truth
    assert [o["op"] for o in service.report()["operations"]][-2:] == ["wait_input", "vacuum_off"]
    assert empty  # the grip point lies 2 mm above the bare table


def test_generated_controller_runs_the_demo_over_tcp(streamed):
    run = streamed("controller")  # --via-controller --seed 7 --record (the skill-line test reads it too)
    assert run.returncode == 0, run.stderr
    report = run.summary
    assert {"gantt.svg", "cell_trace.json", "capture_3_rgb.png", "end_scene_side.png"} <= set(report["recorded"])
    assert all((run.record / name).is_file() for name in report["recorded"])
    assert report["status"] == "succeeded", report
    for part in report["parts"]:
        assert part["position_error_mm"] <= 2.0 and part["orientation_error_deg"] <= 2.0
    assert report["table_contacts"] == 0
    assert report["robot_connections"] == [{"commands": 9, "ended": "closed", "errors": []}]


def test_a_dropped_connection_ends_the_run_with_a_clear_error_and_the_robot_stops(library):
    recipe = load_recipe(str(MODELS / "recipes" / "assembly.json"), library).raise_for_errors()
    report = run_via_controller(recipe, library, str(CELL), [str(MODELS)], seed=1, faults={"drop_after": 4})
    assert report["status"] == "failed"
    statuses = [s["status"] for s in report["skills"]]
    assert statuses == ["succeeded", "succeeded", "failed", "skipped", "skipped", "skipped"]
    message = report["skills"][2]["message"]
    assert "robot closed the connection" in message and "pick" in message and "seq 5" in message
    session = report["robot_connections"][0]
    assert session["commands"] == 4 and session["ended"] == "dropped"
    motions = [o["path"] for o in report["cell_operations"] if o["moved"]]
    assert motions[-1] == "move_ptp/move"  # the wait-pose move of command 4 was the last motion
    assert not any(path.startswith("pick/") for path in motions[motions.index("move_ptp/move", 3) :])


def test_tcp_cell_runs_the_recipe_against_a_separately_started_controller(tmp_path, library):
    """``--cell tcp://HOST:PORT``: the PC listens, a robot controller process (here the virtual
    one, started on its own as a real robot would be) connects; the camera comes from its service."""
    from actgen.cell import load_cell
    from actgen.codegen.generator import config_from_cell
    from actgen.languages import generate

    table = tmp_path / "skill_table.json"  # the robot's program as generated for this cell (its hash covers the cell)
    table.write_text(generate(library, ["python"], config_from_cell(load_cell(CELL))).files["skill_table.json"])
    probe = socket.create_server(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    cell = forked_cli.popen_module(  # started on its own, as a real robot controller is (forked: no fresh imports)
        "actgen.runtime.processes.virtual",
        ["--cell", str(CELL), "--library", str(MODELS), "--seed", "2", "--pc", f"127.0.0.1:{port}"]
        + ["--skill-table", str(table)],
        cwd=ROOT,
        env={**os.environ, CELL_TOKEN_ENV: SERVICE_TOKEN},
    )
    try:
        service = json.loads(cell.stdout.readline())["service_port"]
        done = forked_cli.run(
            [
                "run",
                str(MODELS / "recipes" / "assembly.json"),
                "--cell",
                f"tcp://127.0.0.1:{port}",
                "--camera",
                f"127.0.0.1:{service}",
                "--json",
            ],
            cwd=ROOT,
            timeout=120,
            env={**os.environ, CELL_TOKEN_ENV: SERVICE_TOKEN},
        )
        report = json.loads(done.stdout)
        assert done.returncode == 0, (report, done.stderr)
        assert [s["status"] for s in report["skills"]] == ["succeeded"] * 6
        assert all(p["position_error_mm"] <= 2.0 and p["orientation_error_deg"] <= 2.0 for p in report["parts"])
        cell.wait(30)  # it ends once the run has hung up; its last line is its summary
        assert "robot_connections" in json.loads(cell.stdout.read().splitlines()[-1])
    finally:
        cell.kill()
        cell.close()


def test_a_crash_of_the_cell_process_fails_that_run_only(library):
    recipe = load_recipe(str(MODELS / "recipes" / "assembly.json"), library).raise_for_errors()
    report = run_via_controller(recipe, library, str(CELL), [str(MODELS)], seed=0, faults={"crash_after": 2})
    assert report["status"] == "failed"
    assert [s["status"] for s in report["skills"]][:3] == ["succeeded", "failed", "skipped"]
    assert "robot" in report["skills"][1]["message"] and "place" in report["skills"][1]["message"]
    assert report["parts"] is None and report["cell_error"]  # the cell is gone: no report from it
    assert "without a report" in report["robot_connections"][0]["ended"]
    # ... and this process is fine: the next run in the same interpreter (a new cell process) succeeds;
    # the one-skill scan recipe proves it as well as the whole assembly would
    scan = load_recipe(str(MODELS / "recipes" / "scan_tracked.json"), library).raise_for_errors()
    after = run_via_controller(scan, library, str(CELL), [str(MODELS)], seed=0)
    assert after["status"] == "succeeded" and after["robot_connections"][0]["ended"] == "closed", after
