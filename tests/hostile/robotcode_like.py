"""A cell without physics for running generated programs in the hostile tests: nothing moves."""

from __future__ import annotations

from actgen.semantics.devices import DeviceHandler, OpRequest, OpResult


class NullCell(DeviceHandler):
    def __init__(self):
        self.ops: list[OpRequest] = []

    def run(self, request: OpRequest) -> OpResult:
        self.ops.append(request)
        return OpResult(0.1, {"ok": True})
