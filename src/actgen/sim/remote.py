"""The PC's side of the cell service: the virtual camera as a ``DeviceHandler``, plus reports.

Imports no pybullet (the PC process never loads the simulator). Vision ops go to the cell
process; the task controller's frame arithmetic is computed here, as on a real PC.
"""

from __future__ import annotations

import json
import socket
from typing import Any

from actgen.catalogue.operations import PC_OPS
from actgen.geometry import FRAME_OPS
from actgen.semantics.devices import DeviceError, DeviceHandler, OpRequest, OpResult

VISION_OPS = PC_OPS - set(FRAME_OPS)  # the PC-side operations only the cell can answer


class CellClient:
    """One JSON-lines connection to a cell process's service port."""

    def __init__(self, host: str, port: int, timeout: float = 60.0):
        try:
            self.socket = socket.create_connection((host, port), timeout=timeout)
        except OSError as exc:
            raise DeviceError(f"cannot reach the cell service at {host}:{port}: {exc}") from None
        self.reader = self.socket.makefile("rb")

    def call(self, request: dict[str, Any]) -> dict[str, Any]:
        try:
            self.socket.sendall((json.dumps(request) + "\n").encode("utf-8"))
            line = self.reader.readline()
        except OSError as exc:
            raise DeviceError(f"the cell process stopped answering: {exc}") from None
        if not line:
            raise DeviceError("the cell process closed its service connection (did it crash?)")
        reply = json.loads(line)
        if "error" in reply:
            raise DeviceError(reply["error"])
        return reply

    def report(self) -> dict[str, Any]:
        return self.call({"report": True})["report"]

    def record(self, folder: str) -> list[str]:
        return self.call({"record": folder})["written"]

    def close(self) -> None:
        try:
            self.call({"shutdown": True})
        except DeviceError:
            pass
        finally:
            self.reader.close()
            self.socket.close()


class RemoteVision(DeviceHandler):
    """Vision ops through the cell service; frame ops locally; anything else is refused."""

    def __init__(self, client: CellClient):
        self.client = client

    def run(self, request: OpRequest) -> OpResult:
        if request.op in FRAME_OPS:
            return OpResult(request.nominal_duration, FRAME_OPS[request.op](request.args))
        if request.op not in VISION_OPS:
            raise DeviceError(f"{request.path}: {request.op!r} is not a vision or task-controller operation")
        reply = self.client.call(
            {"op": request.op, "args": dict(request.args), "nominal": request.nominal_duration, "lane": request.lane, "path": request.path}
        )
        return OpResult(float(reply["duration"]), reply["outputs"])
