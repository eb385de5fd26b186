"""Helpers of the robot-code tests (a unique module name: every test folder has its own conftest)."""

from __future__ import annotations

import re
import shutil
import socket
import time
from pathlib import Path

from actgen.cell import IoSpec, load_cell
from actgen.codegen.generator import config_from_cell
from actgen.languages import load_program
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.semantics.devices import DeviceError, DeviceHandler, OpRequest, OpResult
from actgen.wire.units import pack

CORPUS = Path(__file__).resolve().parents[1] / "data" / "robotcode"
MODELS = Path(__file__).resolve().parents[2] / "activity_models"
IIWA_CELL = MODELS / "cells" / "iiwa_cell.yaml"


class RecordingCell(DeviceHandler):
    """A cell without physics: the vacuum switch follows the valve; targets beyond ``reach`` fail."""

    def __init__(self, reach: float = 1.2, grips: bool = True):
        self.ops: list[OpRequest] = []
        self.vacuum = False
        self.reach = reach
        self.grips = grips

    def run(self, request: OpRequest) -> OpResult:
        self.ops.append(request)
        if request.op in ("move_ptp", "move_lin"):
            x, y, z = request.args["target"]["position"]
            if (x * x + y * y + z * z) ** 0.5 > self.reach:
                raise DeviceError(f"target {x:.3f}, {y:.3f}, {z:.3f} m is out of reach")
            return OpResult(0.5)
        if request.op == "vacuum_on":
            self.vacuum = True
        if request.op == "vacuum_off":
            self.vacuum = False
        if request.op == "wait_input":
            state = self.vacuum and self.grips
            ok = state == request.args["value"]
            return OpResult(0.0 if ok else float(request.args["timeout"]), {"ok": ok})
        if request.op == "dwell":
            return OpResult(float(request.args["seconds"]))
        return OpResult(0.1)

    def motions(self) -> list[OpRequest]:
        return [r for r in self.ops if r.op in ("move_ptp", "move_lin", "follow_path", "move_joints")]


class PcServer:
    """The PC side on loopback: accepts one robot connection; tests send and read through it."""

    def __init__(self):
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.listener.settimeout(10.0)
        self.port = self.listener.getsockname()[1]
        self.conn: socket.socket | None = None
        self.buffer = b""

    def accept(self, timeout: float = 10.0) -> None:
        self.listener.settimeout(timeout)
        self.conn, _ = self.listener.accept()
        self.conn.settimeout(timeout)

    def send(self, text: str | bytes) -> None:
        assert self.conn is not None
        self.conn.sendall(text.encode() if isinstance(text, str) else text)

    def read_until(self, pattern: bytes, timeout: float = 10.0) -> bytes:
        assert self.conn is not None
        deadline = time.monotonic() + timeout
        while pattern not in self.buffer:
            if time.monotonic() > deadline:
                raise TimeoutError(f"no {pattern!r} in {self.buffer!r}")
            data = self.conn.recv(65536)
            if not data:
                raise ConnectionError(f"robot closed; buffer {self.buffer!r}")
            self.buffer += data
        end = self.buffer.index(pattern) + len(pattern)
        head, self.buffer = self.buffer[:end], self.buffer[end:]
        return head

    def read_bytes(self, count: int, timeout: float = 10.0) -> bytes:
        assert self.conn is not None
        self.conn.settimeout(timeout)
        while len(self.buffer) < count:
            data = self.conn.recv(65536)
            if not data:
                raise ConnectionError("robot closed")
            self.buffer += data
        head, self.buffer = self.buffer[:count], self.buffer[count:]
        return head

    def receive(self, decoder, pending: list, timeout: float = 10.0):
        """The next message ``decoder`` makes of what the robot sends; ``pending`` keeps the ones a
        read decoded beyond it."""
        assert self.conn is not None
        deadline = time.monotonic() + timeout
        while not pending:
            if time.monotonic() > deadline:
                raise TimeoutError("no message from the robot")
            self.conn.settimeout(max(0.05, deadline - time.monotonic()))
            data = self.conn.recv(65536)
            if not data:
                raise ConnectionError("the robot closed the connection")
            pending.extend(decoder.feed(data))
        return pending.pop(0)

    def drop(self) -> None:
        """The PC disappears: close the connection and stop listening."""
        if self.conn is not None:
            self.conn.close()
        self.listener.close()

    def close(self) -> None:
        for s in (self.conn, self.listener):
            if s is not None:
                try:
                    s.close()
                except OSError:
                    pass


def copy_with_port(source: Path, target: Path, port: int) -> Path:
    """Copy a corpus folder, pointing every 54600 (the corpus's PC port) at ``port``."""
    shutil.copytree(source, target)
    for path in target.iterdir():
        text = path.read_text(encoding="utf-8")
        path.write_text(re.sub(r"\b54600\b", str(port), text), encoding="utf-8")
    return target


def start_with_pc(source: Path, program: str, target: Path, pc: PcServer) -> tuple[ProgramRun, RecordingCell]:
    """Run ``program`` of a corpus folder (copied to ``target`` with the PC's port) against a
    recording cell, and accept its connection to ``pc``."""
    folder = copy_with_port(source, target, pc.port)
    loaded, lang = load_program(folder / program)
    cell = RecordingCell()
    run = ProgramRun(loaded, lang, RobotBridge(cell, IoSpec())).start()
    pc.accept()
    return run, cell


def pc_pack(signature, params, language: str, cell: Path = IIWA_CELL) -> list[float]:
    """Command values as the generated PC side packs them: with the cell's arm choosing each
    RAPID pose's configuration (the iiwa, not a 6-axis arm, sends [0, 0, 0, 0])."""
    arm = config_from_cell(load_cell(cell)).arm
    return pack(signature, params, language, arm.configurator().confdata)
