"""``--cell tcp://``: skills started over OPC UA run on a robot controller over actgen's robot
protocol (here the virtual robot controller process, started on its own as a real robot is)."""

from __future__ import annotations

import asyncio
import json

import pytest
from asyncua import Client
from opcua_helpers import (
    BLOCK_X,
    BLOCK_Y,
    CELL,
    MODELS,
    ROOT,
    ServerProcess,
    actgen,
    child_value,
    free_port,
    ns_of,
    pose,
    program,
    robot_variable,
    run,
    wait_state,
)

import forked_cli
from actgen.linktoken import CELL_TOKEN_ENV

pytestmark = [pytest.mark.opcua, pytest.mark.sim]


def test_pick_runs_on_a_robot_controller_connected_over_tcp(tmp_path, monkeypatch):
    monkeypatch.setenv(CELL_TOKEN_ENV, "opcua-tcp-test-token")  # the camera service's token, for both processes
    generated = tmp_path / "generated"
    done = actgen("generate", str(MODELS), "--target", "python", "--cell", str(CELL), "--out", str(generated))
    assert done.returncode == 0, done.stderr
    robot_port = free_port()
    robot = forked_cli.popen_module(  # python -m actgen.runtime.processes.virtual, forked (tests/forked_cli.py)
        "actgen.runtime.processes.virtual",
        [
            "--cell",
            str(CELL),
            "--library",
            str(MODELS),
            "--seed",
            "0",
            "--pc",
            f"127.0.0.1:{robot_port}",
            "--skill-table",
            str(generated / "skill_table.json"),
        ],
        cwd=ROOT,
    )
    server = None
    try:
        service = json.loads(robot.stdout.readline())["service_port"]
        server = ServerProcess(
            "--cell",
            f"tcp://127.0.0.1:{robot_port}",
            "--robot-cell",
            str(CELL),
            "--generated",
            str(generated),
            "--camera",
            f"127.0.0.1:{service}",
        )

        async def scenario():
            async with Client(server.url) as client:
                ns = await ns_of(client)
                pick = await program(client, "Skills", "pick")
                model = await child_value(
                    await client.nodes.objects.get_child(
                        [f"{ns}:MotionDeviceSystem", f"{ns}:Controllers", f"{ns}:Controller"]
                    ),
                    f"{ns}:Model",
                )
                for _ in range(50):  # the robot connects within a few retries
                    await pick.call_method(
                        "0:Start",
                        pose(BLOCK_X, BLOCK_Y, 0.15),
                        pose(BLOCK_X, BLOCK_Y, 0.031),
                        pose(BLOCK_X, BLOCK_Y, 0.2),
                    )
                    # a run ends Ready, or Halted when the robot had not connected yet: then retried
                    final = await wait_state(pick, frozenset({"Ready", "Halted"}), 60)
                    result = json.loads(await child_value(pick, f"{ns}:LastResult"))
                    if final == "Ready" or "connected" not in result["message"]:
                        break
                    await pick.call_method("0:Reset")
                    await asyncio.sleep(0.2)
                ok = await child_value(pick, "0:FinalResultData", f"{ns}:ok")
                return model, final, result, ok, await (await robot_variable(client, "MotionCount")).read_value()

        model, final, result, ok, motions = run(scenario())
    finally:
        if server is not None:
            assert server.stop() == 0
        robot.kill()
        robot.close()
    assert model == "tcp backend"
    assert final == "Ready" and result["status"] == "succeeded" and ok is True, result
    assert motions >= 1  # robot commands went over TCP
