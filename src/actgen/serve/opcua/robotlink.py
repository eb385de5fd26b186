"""``--cell tcp://HOST:PORT``: skills run on a robot controller over actgen's robot protocol.

This is ``actgen run --cell tcp://`` kept open: the generated Python task controller (fresh for
the library and ``--robot-cell``, or ``--generated DIR``, whose library hash must match) listens
at HOST:PORT, the robot controller connects once and stays connected, and every Start runs the
skill's generated function (robot cases over TCP, vision ops at ``--camera HOST:PORT``).

Halt: the protocol has no stop message, and needs none: every generated robot program already
stops on link loss (KRL: the interrupt on the EKI alive flag BRAKEs; URScript: the watchdog thread
calls stopl; RAPID: the socket error handler does StopMove and ClearPath) and then reconnects with
HELLO. So Halt drops the robot connection: the case running on the robot stops on its path and is
abandoned, the run ends ``halted``, and the PC listens again at once, so the robot's own reconnect
is accepted while the Program is Halted; Reset then Start run on the new connection.
"""

from __future__ import annotations

import socket
import tempfile
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from actgen.cell import load_cell
from actgen.errors import InputError, RunError
from actgen.library import Library
from actgen.recipe.model import Recipe
from actgen.runtime.interpreter import SUCCESS_OUTPUTS, resolve_parameters
from actgen.semantics.devices import DeviceError
from actgen.serve.opcua.cellside import CellBase, Outcome
from actgen.serve.opcua.control import RunControl
from actgen.wire import support


class GuardedContext(support.Context):
    """The generated controller's context, asking the run's control before each robot command."""

    def __init__(
        self,
        activities: Any,
        link: support.RobotLink,
        devices: support.StandardDevices,
        control: RunControl,
        cell: RobotCell,
    ):
        super().__init__(activities, link, devices)
        self.control, self.cell = control, cell

    def robot(self, skill_id: int, params: Mapping[str, Any]) -> dict:
        try:
            self.control.check()
        except DeviceError as exc:
            raise support.RunError(str(exc)) from None
        self.cell.count_motion()
        return super().robot(skill_id, params)


class RobotCell(CellBase):
    kind = "tcp"

    def __init__(
        self,
        spec: str,
        library: Library,
        robot_cell: str | None,
        camera: str | None = None,
        generated: str | None = None,
    ):
        if not robot_cell:
            raise InputError(
                f"--cell {spec}: give --robot-cell CELL.yaml, the cell the robot program was generated for"
            )
        from actgen.runtime.backends.controller import CellCamera, load_controller, prepare_code
        from actgen.sim.remote import CellClient

        super().__init__(spec, library)
        self.cell_file = load_cell(robot_cell)
        self.limits, self.name = self.cell_file.limits, self.cell_file.cell
        self._scratch = tempfile.TemporaryDirectory(prefix="actgen-opcua-")
        folder, self.code_note = prepare_code(library, self.cell_file, generated, Path(self._scratch.name))
        self.module = load_controller(folder)
        self.address = _address(spec.removeprefix("tcp://"), "--cell tcp://HOST:PORT")
        self.camera = CellClient(*_address(camera, "--camera HOST:PORT")) if camera else None
        self.devices = support.StandardDevices(ops=CellCamera(self.camera).ops() if self.camera else {})
        self.halts = 0  # links dropped by Halt
        self._listen()

    def _listen(self) -> None:
        """A fresh robot link on the same address, accepting in the background."""
        host, port = self.address
        link = support.RobotLink(
            support.RobotConfig(host, port, self.module.ROBOT.language, arm=self.module.ROBOT.arm),
            self.module.SKILL_TABLE,
            self.module.LIBRARY_HASH,
        )
        self.link, self.connect_error = link.listen(), ""
        threading.Thread(target=self._accept, args=(link,), name="actgen-robot-accept", daemon=True).start()

    def _accept(self, link: support.RobotLink) -> None:
        try:
            link.accept(None)  # a robot controller connects when it is ready
        except (RunError, OSError) as exc:
            if link is self.link:
                self.connect_error = str(exc)

    def _drop(self, link: support.RobotLink) -> None:
        """Halt: cut the robot connection; the robot program stops its motion as on any link loss,
        and a run waiting for the robot's reply wakes up with the link lost."""
        conn = link.conn
        if conn is not None:
            try:
                conn.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def _after_halt(self, link: support.RobotLink) -> None:
        link.close()  # dropped by Halt; listen again for the robot's own reconnect
        self.halts += 1
        self._listen()

    def robot_model(self) -> str:
        return f"{self.module.ROBOT.language} robot controller at {self.spec}"

    def count_motion(self) -> None:
        self.motions += 1
        self.on_pose()

    def run_skill(self, skill: str, inputs: dict[str, Any], control: RunControl) -> Outcome:
        if self.link.conn is None:
            reason = self.connect_error or f"no robot controller has connected to {self.spec} yet"
            return Outcome("failed", reason)
        link = self.link
        control.on_halt(lambda: self._drop(link))
        context = GuardedContext(self.module.ACTIVITIES, link, self.devices, control, self)
        try:
            outputs = context.call(skill, inputs)
        except (RunError, InputError) as exc:
            if not control.halted:
                return Outcome("failed", str(exc))
            self._after_halt(link)
            return Outcome("halted", f"{exc}; the robot connection was dropped, so the robot program stopped")
        if control.halted:  # halted as the last reply arrived: the link is dropped all the same
            self._after_halt(link)
        bad = next(
            (f for f in SUCCESS_OUTPUTS if f in self.library.get(skill).output_map and outputs.get(f) is not True), None
        )
        status = "failed" if bad else "succeeded"
        message = f"skill reported {bad} = {outputs.get(bad)!r}" if bad else ""
        return Outcome(
            status, message, 0.0, outputs, [{"order": 1, "type": skill, "status": status, "message": message}]
        )

    def run_recipe(self, recipe: Recipe, control: RunControl) -> Outcome:
        produced: dict[int, dict[str, Any]] = {}
        rows: list[dict[str, Any]] = []
        last = Outcome("succeeded")
        for step in recipe.ordered():
            if not last.succeeded:
                rows.append(
                    {
                        "order": step.order,
                        "type": step.type,
                        "status": "skipped",
                        "message": "not run: an earlier skill failed",
                    }
                )
                continue
            try:
                inputs = resolve_parameters(step, produced)
            except InputError as exc:
                last = Outcome("failed", str(exc))
            else:
                last = self.run_skill(step.type, inputs, control)
            produced[step.order] = last.outputs
            rows.append({"order": step.order, "type": step.type, "status": last.status, "message": last.message})
        failed = next((r for r in rows if r["status"] in ("failed", "halted")), None)
        status = "succeeded" if failed is None else ("halted" if control.halted else "failed")
        return Outcome(status, failed["message"] if failed else "", 0.0, last.outputs if failed is None else {}, rows)

    def close(self) -> None:
        try:
            self.link.close()
            if self.camera is not None:
                self.camera.close()
        finally:
            self._scratch.cleanup()
            super().close()


def _address(text: str, what: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"{what}: expected HOST:PORT, got {text!r}")
    return host, int(port)
