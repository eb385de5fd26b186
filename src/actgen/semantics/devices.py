"""The device-handler interface: how the executor reaches robots, cameras and simulators.

Every ``action`` node whose ``op`` is not built in (see ``builtins.py``) becomes one
``OpRequest``; the handler answers with an ``OpResult`` (simulated duration and output pins) or
raises ``DeviceError`` to fail the run. The pybullet cell and the TCP transport implement the same
interface, so the token game never knows which world it drives.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from actgen.errors import ActgenError
from actgen.model.elements import Node
from actgen.model.records import fast_builder


class DeviceError(ActgenError):
    """A device operation failed (unreachable pose, lost vacuum, dropped connection): the run fails."""

    exit_code = 1


@dataclass(frozen=True, slots=True)
class OpRequest:
    """One device operation to perform: ``args`` are resolved values, ``start`` is simulated time."""

    op: str
    args: Mapping[str, Any]
    lane: str | None
    path: str
    node: Node
    nominal_duration: float
    start: float


@dataclass(frozen=True, slots=True)
class OpResult:
    """What a device did: how long it took (simulated seconds) and the values of its output pins.

    Pins missing from ``outputs`` carry null tokens, so control successors still proceed (fUML)."""

    duration: float
    outputs: Mapping[str, Any] = field(default_factory=dict)


class DeviceHandler(ABC):
    """Base of every handler: one method, called once per device operation, in simulated-time order."""

    @abstractmethod
    def run(self, request: OpRequest) -> OpResult:
        """Perform ``request``; raise ``DeviceError`` to fail the run."""


# one request and one result per device operation: built without the frozen dataclass's
# per-field ``object.__setattr__`` (``actgen.model.records``)
new_request, new_result = fast_builder(OpRequest), fast_builder(OpResult)
_NO_OUTPUTS: Mapping[str, Any] = MappingProxyType({})


class DefaultDevices(DeviceHandler):
    """Takes each node's nominal duration and produces no outputs: a pure timing model."""

    def run(self, request: OpRequest) -> OpResult:
        return new_result(request.nominal_duration, _NO_OUTPUTS)


class NominalDevices(DefaultDevices):
    """The happy path: nominal durations, and every boolean output pin true (the vacuum switch
    confirms, the part is found). Other pins stay null. For timing the success path of a task."""

    def run(self, request: OpRequest) -> OpResult:
        outputs = {pin.name: True for pin in request.node.outputs if pin.type.strip().lower() in _BOOL_TYPES}
        return OpResult(request.nominal_duration, outputs)


_BOOL_TYPES = frozenset({"bool", "boolean"})

# Handlers the command line can choose by name.
DEVICES: dict[str, type[DeviceHandler]] = {"timing": DefaultDevices, "nominal": NominalDevices}
