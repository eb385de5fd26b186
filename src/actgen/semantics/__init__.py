"""Token-flow execution of activity models: fUML semantics, simulated time, device handlers.

The contract other packages build on (see docs/architecture.md and docs/semantics.md)::

    result = execute(library, "pick_localized", inputs={...}, devices=handler, seed=0)
    result.status, result.makespan, result.events, result.outputs, result.stuck, result.critical_path

The package's names are imported on first use (``actgen.lazy``): the catalogue reads only the
built-in operations' names (``semantics.builtins``), and ``validate`` and ``generate`` do not pay
for the executor.
"""

from __future__ import annotations

from actgen.lazy import lazy_exports

# name -> the module that defines it
_EXPORTS = {
    **dict.fromkeys(("BUILTINS", "BuiltinError"), "builtins"),
    **dict.fromkeys(
        ("DEVICES", "DefaultDevices", "DeviceError", "DeviceHandler", "NominalDevices", "OpRequest", "OpResult"),
        "devices",
    ),
    **dict.fromkeys(("DEFAULT_MAX_STEPS", "POLICIES", "execute"), "executor"),
    **dict.fromkeys(("bind_inputs", "parse_assignment", "read_inputs_file", "sample_inputs"), "inputs"),
    **dict.fromkeys(("Event", "EventKind", "ExecutionResult", "Status", "StuckToken"), "trace"),
}
__all__ = sorted(_EXPORTS)


__getattr__ = lazy_exports(__name__, _EXPORTS, globals())
