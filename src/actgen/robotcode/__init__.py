"""Robot code in the loop: the interpreter core the robot languages share.

Each language (``actgen.languages.<name>``: parser, controller runtime) runs on this core: the
syntax tree (``ast``), the interpreter loop (``core``, ``expressions``), values and types
(``values``), the load-time checks (``checks``), the device bridge to the cell (``device``) and
errors with file:line (``errors``).

    from actgen.languages import load_program
    from actgen.robotcode import ProgramRun, RobotBridge
    program, language = load_program("generated/krl/actgen_selector.src")   # parse + check
    run = ProgramRun(program, language, RobotBridge(handler, cell.io)).start() # robot side, own thread

``actgen.runtime.backends.robotprogram.run_with_program`` runs a control recipe with the generated program as
the robot controller in the pybullet cell (``actgen run RECIPE --cell CELL --controller krl``).
"""

from __future__ import annotations

from actgen.lazy import lazy_exports

# name -> the module that defines it, imported on first use: the parse check of generated code
# reads only the syntax tree and the checks, and never pays for the device bridge (numpy, geometry)
_EXPORTS = {
    "ProgramError": "errors",
    "ProgramRefused": "errors",
    "ProgramStopped": "errors",
    "RobotBridge": "device",
    "ProgramRun": "program",
    "load_program": "program",
}
__all__ = sorted(_EXPORTS)


__getattr__ = lazy_exports(__name__, _EXPORTS, globals())
