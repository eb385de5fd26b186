"""Halt over ``--cell tcp://`` (issue 20 item 2): the robot is a generated robot program running in
actgen's interpreter, connected to the OPC UA server as a real controller would be. Halt drops the
robot link; the program stops its motion as on any link loss (KRL: BRAKE in the alive-flag
interrupt; URScript: the watchdog's stopl; RAPID: StopMove/ClearPath in the socket error handler),
the scan is abandoned mid-path, the Program is Halted, and after Reset the robot, reconnected by
itself, runs the next Start."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import pytest
from asyncua import Client, ua
from opcua_helpers import MODELS, ServerProcess, child_value, free_port, ns_of, pose, program, run, state

from actgen.cell import load_cell
from actgen.languages import load_program
from actgen.library import Library
from actgen.robotcode.device import RobotBridge
from actgen.robotcode.program import ProgramRun
from actgen.runtime.backends.robotprogram import write_program
from actgen.semantics.devices import DeviceHandler, OpRequest, OpResult

pytestmark = [pytest.mark.opcua]

CELLS = {"krl": "kr6_cell.yaml", "urscript": "ur5e_cell.yaml", "rapid": "irb1200_cell.yaml"}
MOTION_WALL_S = 0.3  # a motion after the halt takes this long: the program meets the lost link on the path
PATH_POSES = 8
Y, Z = -0.25, 0.1


class SlowCell(DeviceHandler):
    """A cell without physics whose motions take wall time while ``slow``; it records every operation."""

    def __init__(self) -> None:
        self.ops: list[OpRequest] = []
        # motions after the third wait here until the test has halted: however loaded the machine,
        # the halt lands while the scan is on its path (the robot cannot finish the path first)
        self.release = threading.Event()
        # set with the release, until the program braked: the motions it makes with the link gone
        # take wall time, as a real arm's do (the others need none: the gate above times the halt)
        self.slow = False

    def run(self, request: OpRequest) -> OpResult:
        self.ops.append(request)
        if request.op in ("move_ptp", "move_lin"):
            if self.motions() > 3:
                self.release.wait(30.0)
            if self.slow:
                time.sleep(MOTION_WALL_S)
            return OpResult(0.5)
        return OpResult(0.1, {"ok": True} if request.op == "wait_input" else {})

    def motions(self) -> int:
        return sum(r.op in ("move_ptp", "move_lin", "follow_path") for r in self.ops)


def scan_arguments(poses: int) -> list[ua.Variant]:
    xs = [0.4 + 0.3 * i / (poses - 1) for i in range(poses)]
    path = [[x, Y, Z, 0.0, 1.0, 0.0, 0.0] for x in xs]
    return [
        pose(xs[0], Y, 0.15),
        ua.Variant(path, ua.VariantType.Double),
        pose(xs[-1], Y, 0.2),
        ua.Variant(0.05, ua.VariantType.Double),
    ]


async def wait_for(predicate, what: str, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(0.02)


async def moving(node, cell: SlowCell, timeout: float = 60.0) -> bool:
    """True once the robot moves for this Start, False when the run ended first (not connected)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cell.motions() >= 1:
            return True
        if await state(node) == "Halted":
            return cell.motions() >= 1
        await asyncio.sleep(0.02)
    raise AssertionError("the scan neither moved nor ended")


async def settled(node, timeout: float = 60.0) -> str:
    """The state once the run has ended (Ready or Halted)."""
    deadline = time.monotonic() + timeout
    current = await state(node)
    while current == "Running" and time.monotonic() < deadline:
        await asyncio.sleep(0.02)
        current = await state(node)
    return current


@pytest.mark.parametrize("language", sorted(CELLS))
def test_halt_over_tcp_stops_the_robot_program_mid_scan(tmp_path, language):
    cell_file = MODELS / "cells" / CELLS[language]
    library = Library.load([str(MODELS)])
    port = free_port()
    server = ServerProcess("--cell", f"tcp://127.0.0.1:{port}", "--robot-cell", str(cell_file))
    cell = SlowCell()
    loaded, lang = load_program(write_program(library, str(cell_file), language, port, tmp_path / language), language)
    robot = ProgramRun(loaded, lang, RobotBridge(cell, load_cell(str(cell_file)).io)).start()
    try:

        async def scenario():
            async with Client(server.url) as client:
                ns = await ns_of(client)
                scan = await program(client, "Skills", "scan")
                for _ in range(200):  # until the robot program has connected (it retries by itself)
                    await scan.call_method("0:Start", *scan_arguments(PATH_POSES))
                    if await moving(scan, cell):
                        break
                    await scan.call_method("0:Reset")  # it ended: not connected yet (Halted)
                    await asyncio.sleep(0.1)
                await wait_for(lambda: cell.motions() >= 3, "the scan to be on its path")  # approach + two path poses
                await scan.call_method("0:Halt")  # answers once the run has stopped
                cell.slow = True
                cell.release.set()
                halted = await state(scan)
                result = json.loads(await child_value(scan, f"{ns}:LastResult"))
                transition = (await child_value(scan, "0:LastTransition")).Text
                await wait_for(lambda: robot.bridge.brakes, "the robot program to brake")
                braked_after = robot.bridge.brakes[0]
                cell.slow = False
                await scan.call_method("0:Reset")
                reset = await state(scan)
                # the program reconnected by itself; a short scan now runs to the end
                for _ in range(200):
                    await scan.call_method("0:Start", *scan_arguments(2))
                    final = await settled(scan)
                    second = json.loads(await child_value(scan, f"{ns}:LastResult"))
                    if second["status"] == "succeeded" or "connected" not in second["message"]:
                        break
                    await scan.call_method("0:Reset")  # not reconnected yet: the run failed, Halted
                    await asyncio.sleep(0.1)  # the robot retries its connection; poll again
                return halted, result, transition, braked_after, reset, final, second, robot.error

        halted, result, transition, braked_after, reset, final, second, fault = run(scenario())
    finally:
        robot.stop(15.0)
        assert server.stop() == 0, "".join(server.errors)[-2000:]
    assert halted == "Halted" and transition == "RunningToHalted"
    assert result["status"] == "halted" and "dropped" in result["message"], result
    assert 3 <= braked_after < 1 + PATH_POSES, braked_after  # stopped on the path, before its last pose
    assert any("link" in m.lower() for m in robot.runtime.messages), robot.runtime.messages  # the operator is told
    assert reset == "Ready"
    assert final == "Ready" and second["status"] == "succeeded", second
    assert fault is None  # the program never faulted: it stopped, reconnected and served again
