"""The OPC UA server on the pybullet cell: a real pick, a scan halted mid-path, Suspend/Resume."""

from __future__ import annotations

import asyncio
import json

import pytest
from asyncua import Client, ua
from opcua_helpers import (
    BLOCK_X,
    BLOCK_Y,
    call_raw,
    child_value,
    ns_of,
    pose,
    program,
    robot_variable,
    run,
    state,
    wait_state,
    watch_state,
)

pytestmark = [pytest.mark.opcua, pytest.mark.sim]

PATH_X = (0.4, 0.72)  # the scan runs along x at y = -0.25, z = 0.1: along the row of blocks, above them
Y = -0.25
SCAN_SPEED = 0.01  # m/s: 32 s of physics (a few seconds of wall time) for the 0.32 m path


def scan_arguments(speed: float = SCAN_SPEED) -> list[ua.Variant]:
    path = [[PATH_X[0], Y, 0.1, 0.0, 1.0, 0.0, 0.0], [PATH_X[1], Y, 0.1, 0.0, 1.0, 0.0, 0.0]]
    return [
        pose(PATH_X[0], Y, 0.15),
        ua.Variant(path, ua.VariantType.Double),
        pose(PATH_X[1], Y, 0.2),
        ua.Variant(speed, ua.VariantType.Double),
    ]


async def wait_on_path(client: Client, motions_before: int) -> list[float]:
    """Until the path motion (the second motion of the scan) has moved the TCP along x, on the path
    (z 0.1): a pose from before the scan (the pick's depart above block_1 at x 0.62) does not count."""
    motions, tcp = await robot_variable(client, "MotionCount"), await robot_variable(client, "TcpPose")
    for _ in range(3000):
        where = await tcp.read_value()
        on_path = where and abs(where[2] - 0.1) < 0.01 and where[0] > PATH_X[0] + 0.05
        if await motions.read_value() >= motions_before + 2 and on_path:
            return where
        await asyncio.sleep(0.01)
    raise AssertionError("the scan never got onto its path")


def test_pick_in_the_pybullet_cell_grips_the_part(sim_server):
    async def scenario():
        async with Client(sim_server.url) as caller, Client(sim_server.url) as watcher:
            ns = await ns_of(caller)
            seen = await watch_state(watcher, await program(watcher, "Skills", "pick"))
            await seen.until(["Ready"], 5)
            pick = await program(caller, "Skills", "pick")
            await pick.call_method(
                "0:Start", pose(BLOCK_X, BLOCK_Y, 0.15), pose(BLOCK_X, BLOCK_Y, 0.031), pose(BLOCK_X, BLOCK_Y, 0.2)
            )
            states = await seen.until(["Running", "Ready"], 120)
            result = json.loads(await child_value(pick, f"{ns}:LastResult"))
            ok = await child_value(pick, "0:FinalResultData", f"{ns}:ok")
            tcp = await (await robot_variable(caller, "TcpPose")).read_value()
            return states, result, ok, tcp

    states, result, ok, tcp = run(scenario())
    assert states[-3:] == ["Ready", "Running", "Ready"]
    assert result["status"] == "succeeded" and ok is True  # the vacuum switch confirmed the grip
    assert (
        abs(tcp[0] - BLOCK_X) < 0.005 and abs(tcp[1] - BLOCK_Y) < 0.005 and abs(tcp[2] - 0.2) < 0.005
    )  # measured at depart


def test_halt_stops_a_running_scan_mid_path(sim_server):
    async def scenario():
        async with Client(sim_server.url) as client:
            ns = await ns_of(client)
            scan = await program(client, "Skills", "scan")
            motions = await robot_variable(client, "MotionCount")
            before = await motions.read_value()
            await scan.call_method("0:Start", *scan_arguments())
            await wait_on_path(client, before)
            again = (await call_raw(client, scan, "Start", *scan_arguments())).StatusCode.value
            tcp = await robot_variable(client, "TcpPose")
            asked_at = await tcp.read_value()
            await scan.call_method("0:Halt")  # answers once the motion has stopped
            halted_state = await state(scan)
            stopped_at = await tcp.read_value()
            await asyncio.sleep(0.5)
            still_at = await tcp.read_value()
            result = json.loads(await child_value(scan, f"{ns}:LastResult"))
            transition = (await child_value(scan, "0:LastTransition")).Text
            sent = await motions.read_value() - before
            start_halted = (await call_raw(client, scan, "Start", *scan_arguments())).StatusCode.value
            await scan.call_method("0:Reset")
            return (
                again,
                halted_state,
                asked_at,
                stopped_at,
                still_at,
                result,
                transition,
                sent,
                start_halted,
                await state(scan),
            )

    again, halted_state, asked_at, stopped_at, still_at, result, transition, sent, start_halted, reset_state = run(
        scenario()
    )
    assert again == ua.StatusCodes.BadInvalidState  # Start while Running
    assert halted_state == "Halted" and transition == "RunningToHalted"
    assert result["status"] == "halted" and "halted" in result["message"]
    assert PATH_X[0] + 0.05 < stopped_at[0] < PATH_X[1] - 0.05, stopped_at  # mid-path
    assert abs(stopped_at[2] - 0.1) < 0.01  # on the path, not at the depart pose
    assert 0 <= stopped_at[0] - asked_at[0] < 0.05  # promptly: a few cm at most after Halt was asked
    assert sent == 2  # approach and path; the depart motion was never sent
    assert still_at == stopped_at  # the cell reports the robot standing still
    assert start_halted == ua.StatusCodes.BadInvalidState and reset_state == "Ready"


def test_suspend_holds_the_robot_and_resume_finishes_the_scan(sim_server):
    async def scenario():
        async with Client(sim_server.url) as client:
            scan = await program(client, "Skills", "scan")
            seen = await watch_state(client, scan)
            before = await (await robot_variable(client, "MotionCount")).read_value()
            await scan.call_method("0:Start", *scan_arguments(0.05))
            await wait_on_path(client, before)
            await scan.call_method("0:Suspend")
            tcp = await robot_variable(client, "TcpPose")
            await asyncio.sleep(0.3)
            held = await tcp.read_value()
            await asyncio.sleep(0.5)
            held_later = await tcp.read_value()
            suspended = await state(scan)
            await scan.call_method("0:Resume")
            final = await wait_state(scan, "Ready", 120)
            # The read sees Ready before the subscription's notification of it arrives.
            states = await seen.until(["Running", "Suspended", "Running", "Ready"], 10)
            return held, held_later, suspended, final, await tcp.read_value(), states

    held, held_later, suspended, final, end, states = run(scenario())
    assert suspended == "Suspended" and held == held_later and PATH_X[0] < held[0] < PATH_X[1]
    assert final == "Ready" and abs(end[0] - PATH_X[1]) < 0.005 and abs(end[2] - 0.2) < 0.005  # it went on to depart
    assert states[-4:] == ["Running", "Suspended", "Running", "Ready"]
