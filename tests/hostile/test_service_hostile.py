"""The cell service trusts nobody: a token first (constant-time compare), bounded lines and
nesting, whole-line deadlines, numbers checked, and ``record`` only into the run's folder. A stray
or hostile client is dropped and the service stays up for the real PC. No pybullet here: the
service runs over a stand-in device."""

from __future__ import annotations

import json
import socket
import threading
import time

import pytest

from actgen.semantics.devices import DeviceError, DeviceHandler, OpRequest, OpResult
from actgen.sim import jsonlines
from actgen.sim import service as service_module
from actgen.sim.remote import CellClient
from actgen.sim.service import CellService

TOKEN = "0123456789abcdef0123456789abcdef"


class StandInDevices(DeviceHandler):
    clock = 0.0

    def __init__(self):
        self.requests: list[OpRequest] = []

    def run(self, request: OpRequest) -> OpResult:
        self.requests.append(request)
        return OpResult(request.nominal_duration, {"pose": {"position": [0.1, 0.2, 0.3], "quaternion": [1, 0, 0, 0]}})


@pytest.fixture()
def cell(tmp_path, monkeypatch):
    monkeypatch.setattr(service_module, "HELLO_TIMEOUT_S", 0.5)
    devices = StandInDevices()
    run_folder = tmp_path / "run"
    written: list[str] = []

    def record(folder: str) -> list[str]:
        path = f"{folder}/summary.json"
        written.append(path)
        return [path]

    service = CellService(devices, threading.Lock(), lambda: {"parts": []}, record, TOKEN, run_folder)
    server = socket.create_server(("127.0.0.1", 0))
    thread = threading.Thread(target=service.serve, args=(server,), daemon=True)
    thread.start()
    yield service, server.getsockname()[1], devices, written, run_folder
    service.stopped.set()
    try:  # wakes a serve() blocked in accept (close alone does not, on Linux); a thread left behind
        server.shutdown(socket.SHUT_RDWR)  # would make later tests' forked commands fall back
    except OSError:
        pass
    server.close()
    thread.join(5)
    assert not thread.is_alive(), "the service thread did not end"


def raw_client(port: int) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", port), timeout=5)
    return sock


def exchange(sock: socket.socket, line: bytes) -> dict:
    sock.sendall(line)
    reader = jsonlines.LineReader(sock)
    return json.loads(reader.next(5))


def test_strays_are_dropped_and_the_real_pc_is_served_afterwards(cell):
    service, port, devices, _, _ = cell
    silent = raw_client(port)  # says nothing: dropped after the token deadline (0.5 s; recv waits up to 5)
    assert silent.recv(100) == b""
    wrong = raw_client(port)
    assert "token" in exchange(wrong, b'{"token": "guess"}\n')["error"]
    assert wrong.recv(100) == b""
    deep = raw_client(port)  # 100,000 nested [: refused by depth, not a RecursionError in the thread
    deep.sendall(b"[" * 100_000 + b"\n")
    assert deep.recv(100) == b""
    assert not service.stopped.is_set()
    client = CellClient("127.0.0.1", port, timeout=5, token=TOKEN)
    reply = client.call({"op": "pose_in_frame", "args": {}, "nominal": 0.5})
    assert reply["duration"] == 0.5 and len(devices.requests) == 1
    assert len(service.dropped) == 3
    client.close()
    service.stopped.wait(5)
    assert service.stopped.is_set()  # the PC's session ended: the process may exit


@pytest.mark.parametrize(
    "line, fragment",
    [
        (b"[" * 100_000 + b"\n", "nested deeper"),
        (b'{"op": "pose_in_frame", "nominal": NaN}\n', "nominal must be a number of seconds"),
        (b'{"op": "pose_in_frame", "nominal": 1e400}\n', "nominal must be a number of seconds"),
        (b'{"op": "pose_in_frame", "nominal": "1"}\n', "nominal must be a number of seconds"),
        (b'{"op": "pose_in_frame", "args": [1, 2]}\n', "args must be a JSON object"),
        (b'{"op": "rm -rf"}\n', "has no operation"),
        (b'{"op": "estimate_pose", "args": {"cloud": {"handle": [1]}}}\n', "not a handle"),
        (b'"just a string"\n', "a request is a JSON object"),
        (b"\xff\xfe\n", "not JSON"),
    ],
)
def test_hostile_requests_get_an_error_reply_and_the_session_goes_on(cell, line, fragment):
    _, port, devices, _, _ = cell
    sock = raw_client(port)
    assert exchange(sock, f'{{"token": "{TOKEN}"}}\n'.encode()) == {"ok": True}
    assert fragment in exchange(sock, line)["error"]
    assert exchange(sock, b'{"report": true}\n') == {"report": {"parts": []}}  # still serving
    assert devices.requests == []  # nothing ran


def test_record_writes_only_into_the_runs_folder(cell, tmp_path):
    _, port, _, written, run_folder = cell
    client = CellClient("127.0.0.1", port, timeout=5, token=TOKEN)
    for elsewhere in ("/etc", str(tmp_path), str(run_folder / ".." / "other"), str(run_folder / "sub")):
        with pytest.raises(DeviceError, match="writes only into the run's folder"):
            client.record(elsewhere)
    assert written == []
    assert client.record(str(run_folder)) == [f"{run_folder.resolve()}/summary.json"]
    client.close()


def test_a_line_trickled_byte_by_byte_is_cut_at_the_whole_line_deadline(cell, monkeypatch):
    _, port, devices, _, _ = cell
    sock = raw_client(port)
    sock.settimeout(10)
    started = time.monotonic()
    closed_after = None
    for byte in f'{{"token": "{TOKEN}"}}\n'.encode():
        try:
            sock.sendall(bytes([byte]))
        except OSError:
            closed_after = time.monotonic() - started
            break
        time.sleep(0.05)
        if time.monotonic() - started > 3:
            break
    # the token line (0.5 s allowed in this test) never completed in time: the connection is closed
    sock.settimeout(5)
    try:
        data = sock.recv(100)
    except OSError:
        data = b""
    assert data == b""  # closed, never {"ok": true}
    assert closed_after is None or closed_after < 3
    assert devices.requests == []


def test_a_service_without_a_record_folder_writes_nothing(tmp_path):
    service = CellService(StandInDevices(), threading.Lock(), dict, lambda folder: [folder], TOKEN, None)
    with pytest.raises(ValueError, match="without a record folder"):
        service._answer({"record": str(tmp_path)})
