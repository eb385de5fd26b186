"""The OPC UA test server and client helpers (a uniquely named module: in rootdir mode every
folder's ``conftest`` is the same module name). The server is ``actgen serve opcua`` in its own
process on a free loopback port, so a pybullet crash fails the tests of one server only."""

from __future__ import annotations

import asyncio
import contextlib
import io
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from asyncua import Client, Node, ua

import forked_cli
from actgen.cell import load_cell

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"
NAMESPACE = "urn:actgen:skills"
DOWN = [0.0, 1.0, 0.0, 0.0]  # tool pointing down (w, x, y, z)
START_TIMEOUT_S = 120.0
BLOCK_X, BLOCK_Y, _ = load_cell(CELL).part("block_1").start.position  # the first block, as the cell lays it out


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class ServerProcess:
    """``actgen serve opcua ARGS`` until ``stop``; ``lines`` is what it printed, ``errors`` its
    standard error (complete once it has stopped).

    The server is a fork of the test process (tests/forked_cli.py: the interpreter, actgen and
    asyncua, ~1.3 s of CPU a server, are not paid again) when this process is single-threaded, else
    (another server's output pumps running), or with ``fresh``, ``python -m actgen`` as a user starts it."""

    def __init__(self, *args: str, port: int | None = None, fresh: bool = False):
        self.port = port or free_port()
        self.url = f"opc.tcp://127.0.0.1:{self.port}"
        argv = ["serve", "opcua", "--library", str(MODELS), "--endpoint", self.url, *args]
        self.lines: list[str] = []
        self.errors: list[str] = []
        self._ready = threading.Event()
        self.forked: forked_cli.Forked | None = None
        forking = not fresh and forked_cli.single_threaded()
        if forking:
            self.forked = forked_cli.popen(argv, cwd=ROOT, env=dict(os.environ))
            threading.Thread(target=self._pump, args=(self.forked.stdout, self.lines, True), daemon=True).start()
        else:
            if not fresh:  # slower (a fresh interpreter's imports): say so, naming what kept the fork away
                warnings.warn(
                    f"OPC UA server started as a new interpreter: threads running: {_threads()}", stacklevel=2
                )
            env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
            self.process = subprocess.Popen(
                [sys.executable, "-m", "actgen", *argv],
                cwd=ROOT,
                env=env,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
            )
            threading.Thread(target=self._pump, args=(self.process.stdout, self.lines, True), daemon=True).start()
            threading.Thread(target=self._pump, args=(self.process.stderr, self.errors, False), daemon=True).start()
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self._ready.wait(0.1):
            if self._poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise AssertionError(f"server did not start: {self.lines}\n{''.join(self.errors)[-3000:]}")

    def _pump(self, stream: Any, into: list[str], watch: bool) -> None:
        for line in stream:
            into.append(line)
            if watch and "listening on" in line:
                self._ready.set()

    def _poll(self) -> int | None:
        return self.forked.poll() if self.forked else self.process.poll()

    def stop(self) -> int:
        if self.forked is not None:
            return self._stop_forked(self.forked)
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        return self.process.returncode

    def _stop_forked(self, child: forked_cli.Forked) -> int:
        if child.poll() is None:
            os.kill(child.pid, signal.SIGTERM)
            try:
                child.wait(30)
            except subprocess.TimeoutExpired:
                child.kill()
        if not self.errors:
            self.errors.append(child.stderr_text())
        assert child.returncode is not None
        return child.returncode


def _threads() -> str:
    return ", ".join(t.name for t in threading.enumerate() if t is not threading.main_thread())


@dataclass
class Done:
    returncode: int
    stdout: str
    stderr: str


def actgen(*args: str, stdin: str = "") -> Done:
    """Run the actgen command line in this process (its ``main``), with ``stdin`` as input."""
    from actgen.cli import main

    out, err = io.StringIO(), io.StringIO()
    saved = sys.stdin
    sys.stdin = io.StringIO(stdin)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(list(args))
    finally:
        sys.stdin = saved
    return Done(code, out.getvalue(), err.getvalue())


def pose(x: float, y: float, z: float) -> ua.Variant:
    return ua.Variant([x, y, z, *DOWN], ua.VariantType.Double)


def run(coroutine: Any) -> Any:
    return asyncio.run(coroutine)


async def ns_of(client: Client) -> int:
    return await client.get_namespace_index(NAMESPACE)


async def program(client: Client, folder: str, name: str) -> Node:
    ns = await ns_of(client)
    return await client.nodes.objects.get_child([f"{ns}:{folder}", f"{ns}:{name}"])


async def robot_variable(client: Client, name: str) -> Node:
    ns = await ns_of(client)
    return await client.nodes.objects.get_child(
        [f"{ns}:MotionDeviceSystem", f"{ns}:MotionDevices", f"{ns}:Robot", "0:ParameterSet", f"{ns}:{name}"]
    )


async def state(node: Node) -> str:
    return (await (await node.get_child("0:CurrentState")).read_value()).Text


async def wait_state(node: Node, wanted: str | frozenset[str], timeout: float = 60.0) -> str:
    """The program's state once it is ``wanted`` (one state or any of a set), or at the timeout."""
    wanted = frozenset({wanted}) if isinstance(wanted, str) else wanted
    deadline = time.monotonic() + timeout
    current = await state(node)
    while current not in wanted and time.monotonic() < deadline:
        await asyncio.sleep(0.01)
        current = await state(node)
    return current


async def child_value(node: Node, *path: str) -> Any:
    return await (await node.get_child(list(path))).read_value()


class StateLog:
    """A subscription handler that records every CurrentState value it is told of."""

    def __init__(self) -> None:
        self.states: list[str] = []
        self.changed = asyncio.Event()

    def datachange_notification(self, node: Node, value: Any, data: Any) -> None:
        self.states.append(value.Text)
        self.changed.set()

    async def until(self, wanted: list[str], timeout: float = 60.0) -> list[str]:
        deadline = time.monotonic() + timeout
        while self.states[-len(wanted) :] != wanted and time.monotonic() < deadline:
            self.changed.clear()
            try:
                await asyncio.wait_for(self.changed.wait(), max(0.01, deadline - time.monotonic()))
            except asyncio.TimeoutError:
                break
        return self.states


async def subscribe(client: Client, handler: Any) -> Any:
    """A subscription that notifies at once (10 ms publishing interval) and whose keep-alive (10 s)
    outlasts a busy server. With interval 0, asyncua's stale-subscription watchdog gave up after
    1 s without a publish (a pybullet server on a loaded machine) and recreated it, and the new
    subscription sent the current state again: a duplicate in the recorded state sequence."""
    params = ua.CreateSubscriptionParameters()
    params.RequestedPublishingInterval = 10
    params.RequestedMaxKeepAliveCount = 1000
    params.RequestedLifetimeCount = 10000
    params.MaxNotificationsPerPublish = 10000
    params.PublishingEnabled = True
    params.Priority = 0
    return await client.create_subscription(params, handler)


async def watch_state(client: Client, node: Node) -> StateLog:
    handler = StateLog()
    subscription = await subscribe(client, handler)
    await subscription.subscribe_data_change(await node.get_child("0:CurrentState"), queuesize=50)
    return handler


async def call_raw(client: Client, obj: Node, method: str, *args: ua.Variant) -> ua.CallMethodResult:
    """A method call whose result (status, per-argument results) is returned, not raised."""
    request = ua.CallMethodRequest()
    request.ObjectId = obj.nodeid
    request.MethodId = (await obj.get_child(f"0:{method}")).nodeid
    request.InputArguments = list(args)
    return (await client.uaclient.call([request]))[0]
