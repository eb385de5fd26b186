"""The cell service: the simulated camera (and the run report) for the PC, as JSON lines over TCP.

In a real cell the vision system is its own networked device. In the virtual cell the camera
lives in the same process as the physics, so the cell process offers it on a loopback port: one
JSON object per line in each direction. Requests: ``{"op": NAME, "args": {...}, "nominal": s}``
for a device operation (point clouds stay in the cell and travel as handles), ``{"report": true}``,
``{"record": DIR}``, ``{"shutdown": true}``. Replies: ``{"outputs": ..., "duration": s}``,
``{"report": ...}``, ``{"written": [...]}`` or ``{"error": message}``.
"""

from __future__ import annotations

import json
import socket
import threading
from typing import Any, Callable

from actgen.catalogue.operations import PC_OPS
from actgen.model.elements import Node, NodeKind
from actgen.semantics.devices import DeviceError, OpRequest
from actgen.sim.devices import SimDevices
from actgen.sim.vision import PointCloud

MAX_LINE = 1 << 20
SERVICE_OPS = PC_OPS  # the PC lanes' operations (vision, frame arithmetic)


class CellService:
    """Serves one PC connection at a time; every world access holds ``lock``."""

    def __init__(self, devices: SimDevices, lock: threading.Lock, report: Callable[[], dict], record: Callable[[str], list[str]]):
        self.devices = devices
        self.lock = lock
        self.report = report
        self.record = record
        self.clouds: dict[int, PointCloud] = {}
        self.stopped = threading.Event()

    def serve(self, server: socket.socket) -> None:
        """Accept PC connections until a shutdown request (or until the PC hangs up)."""
        while not self.stopped.is_set():
            try:
                connection, _ = server.accept()
            except OSError:
                return
            with connection:
                self._session(connection)
            self.stopped.set()

    def _session(self, connection: socket.socket) -> None:
        reader = connection.makefile("rb")
        for raw in reader:
            if len(raw) > MAX_LINE:
                connection.sendall(_line({"error": "request line too long"}))
                return
            request: Any = None
            try:
                request = json.loads(raw)
                if not isinstance(request, dict):
                    raise ValueError("a request is a JSON object")
                reply = self._answer(request)
            except (ValueError, TypeError, DeviceError) as exc:
                reply = {"error": str(exc)}
            connection.sendall(_line(reply))
            if isinstance(request, dict) and request.get("shutdown"):
                return

    def _answer(self, request: dict[str, Any]) -> dict[str, Any]:
        if request.get("shutdown"):
            return {"bye": True}
        if request.get("report"):
            with self.lock:
                return {"report": self.report()}
        if "record" in request:
            with self.lock:
                return {"written": self.record(str(request["record"]))}
        op = request.get("op")
        if op not in SERVICE_OPS:
            raise ValueError(f"the cell service has no operation {op!r} (known: {', '.join(sorted(SERVICE_OPS))})")
        args = dict(request.get("args") or {})
        if op == "estimate_pose":
            args["cloud"] = self._cloud(args.get("cloud"))
        nominal = float(request.get("nominal", 0.0))
        node = Node(id=op, kind=NodeKind.ACTION, op=op)
        with self.lock:
            result = self.devices.run(OpRequest(op, args, request.get("lane"), str(request.get("path", op)), node, nominal, self.devices.clock))
        outputs = dict(result.outputs)
        if isinstance(outputs.get("cloud"), PointCloud):
            handle = len(self.clouds) + 1
            self.clouds[handle] = outputs["cloud"]
            outputs["cloud"] = {"handle": handle, **outputs["cloud"].to_json()}
        return {"outputs": outputs, "duration": result.duration}

    def _cloud(self, value: Any) -> PointCloud:
        handle = value.get("handle") if isinstance(value, dict) else None
        if handle not in self.clouds:
            raise ValueError(f"cloud {value!r:.80} is not a handle this cell handed out")
        return self.clouds[handle]


def _line(payload: dict) -> bytes:
    return (json.dumps(payload, default=str) + "\n").encode("utf-8")
