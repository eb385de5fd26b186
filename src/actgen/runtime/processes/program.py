"""The cell process with a robot program as the robot controller.

``python -m actgen.runtime.processes.program --cell CELL --program FILE --language krl|urscript|rapid``
builds the pybullet scene, offers the camera on the cell service (as ``actgen.runtime.processes.virtual`` does,
so the PC side is the same), prints ``{"ready": true, "service_port": N}`` and runs the program in
the interpreter: its motions and I/O drive the cell through ``SimDevices``, its sockets connect to
the PC. A program refused at load time prints ``{"ready": false, "error": ...}`` and exits 2.
The last line printed is ``{"robot_connections": [...]}`` (how the program ended, motions run).
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from actgen.geometry import Pose
from actgen.languages import load_program
from actgen.languages.controller import controller_options
from actgen.robotcode.device import RobotBridge, nominal_durations
from actgen.robotcode.program import ProgramRun
from actgen.runtime.processes.virtual import cell_process_main, load_cell_library, start_service
from actgen.semantics.devices import DeviceHandler, OpRequest, OpResult
from actgen.sim.devices import SimDevices
from actgen.sim.scene import build_scene

STOP_TIMEOUT_S = 10.0


class Locked(DeviceHandler):
    """The cell's devices behind the lock the camera service also takes."""

    def __init__(self, inner: DeviceHandler, lock: threading.Lock):
        self.inner, self.lock = inner, lock

    def run(self, request: OpRequest) -> OpResult:
        with self.lock:
            return self.inner.run(request)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m actgen.runtime.processes.program", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--program", required=True, help="the robot program (KRL .src with .dat and channel XML, .script, .mod)"
    )
    parser.add_argument("--language", required=True, choices=["krl", "urscript", "rapid"])
    return cell_process_main(parser, _serve, argv)


def _serve(args: argparse.Namespace) -> int:
    program, lang = load_program(args.program, args.language)  # a refused program never meets the cell
    cell, library = load_cell_library(args.cell, args.library)
    scene = build_scene(cell, seed=args.seed)
    devices = SimDevices(scene)
    lock = threading.Lock()
    service, server = start_service(devices, lock, args.record_dir)
    tcp = Pose(tuple(cell.tool.tcp.position), tuple(cell.tool.tcp.quaternion))
    bridge = RobotBridge(
        Locked(devices, lock),
        cell.io,
        nominal=nominal_durations(library),
        tcp=tcp,
        max_joint_speed=cell.robot.max_joint_speed,
    )
    run = ProgramRun(program, lang, bridge, **controller_options(cell, args.language))  # as the cell sets it up
    print(json.dumps({"ready": True, "service_port": server.getsockname()[1]}), flush=True)
    run.start()
    service.stopped.wait()
    run.stop(STOP_TIMEOUT_S)
    server.close()
    ended = "stopped by the PC" if run.error is None or run.error.code == "stopped" else f"error: {run.error.format()}"
    session = {
        "program": Path(args.program).name,
        "language": args.language,
        "ended": ended,
        "motions": len(bridge.motions),
        # PTP targets the controller checked against their programmed configuration (KRL Status, RAPID ConfJ \On)
        "configurations_checked": len(getattr(run.runtime, "solutions", [])),
        "messages": list(getattr(run.runtime, "messages", []))[-20:],
    }
    print(json.dumps({"robot_connections": [session]}), flush=True)
    scene.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
