"""Run-time support of the generated Python task controller (imported by generated code).

The generated module holds the model's logic (one function per activity); this module holds what
every controller needs once: the TCP server side of the protocol (``RobotLink``), the context the
functions call (``Context``: activities, robot commands, PC-side devices, parallel branches,
signals) and the recipe runner behind ``main``. PC-side device operations go to an injectable
device object with ``run(op, args, lane) -> dict`` (the cell supplies its camera this way).
"""

from __future__ import annotations

import argparse
import importlib
import json
import socket
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from actgen import errors
from actgen.geometry.armspec import ArmSpec
from actgen.geometry.frames import FRAME_OPS
from actgen.linktoken import ROBOT_TOKEN_ENV, TokenError, robot_token, token_groups
from actgen.loaders.limited import read_limited_text
from actgen.semantics.devices import DeviceError
from actgen.wire import protocol as p
from actgen.wire.encodings import ENCODINGS
from actgen.wire.framing import LinkClosed, LinkTimeout, MessageReader
from actgen.wire.handshake import HandshakeError, accept_robot
from actgen.wire.outputs import OutputReferenceError, resolve_parameters
from actgen.wire.skilltable import Signature, value_errors
from actgen.wire.taskwalk import TreeWalk
from actgen.wire.units import krl_precision_warnings, pack, unpack
from actgen.wire.worldstate import World

SEND_TIMEOUT_S = 10.0


class RunError(errors.RunError, DeviceError):
    """The run cannot go on: the robot refused or vanished, a device failed, bad recipe (a
    ``DeviceError``: the runtime's skill loop fails the skill without naming this class)."""


class NotDeployable(RunError):
    def __init__(self, name: str):
        super().__init__(f"{name!r} runs on the robot but has no selector case (its parameters cannot cross the wire)")


@dataclass(frozen=True)
class RobotConfig:
    host: str
    port: int
    language: str
    token: str | None = None  # the cell's pre-shared token; ACTGEN_ROBOT_TOKEN overrides it
    arm: ArmSpec | None = None  # the cell's arm: the configuration sent with each RAPID pose


@dataclass(frozen=True)
class ActivityInfo:
    function: Callable[[Context, dict], dict]
    layer: str
    parameters: Sequence[Sequence[Any]]  # (name, default, has_default)
    roles: Sequence[str] = ()  # what the skill does to the world state (actgen.wire.worldstate)


def skill_table(entries: Sequence[Mapping[str, Any]]) -> dict[int, Signature]:
    """The generated table literal (``skill_table.json``'s entries) as signatures keyed by id."""
    signatures = [Signature.from_json(entry) for entry in entries]
    return {s.id: s for s in signatures}


class Devices(Protocol):
    def run(self, op: str, args: Mapping[str, Any], lane: str) -> Mapping[str, Any]: ...


@dataclass
class StandardDevices:
    """Frame arithmetic built in (the same functions as the runtime); other ops from ``ops``."""

    ops: dict[str, Callable[[Mapping[str, Any]], Mapping[str, Any]]] = field(default_factory=dict)

    def run(self, op: str, args: Mapping[str, Any], lane: str) -> Mapping[str, Any]:
        handler = self.ops.get(op) or FRAME_OPS.get(op)
        if handler is None:
            known = ", ".join(sorted(set(self.ops) | set(FRAME_OPS)))
            raise RunError(f"no device for operation {op!r} on lane {lane!r} (this controller has: {known})")
        return handler(args)


class RobotLink:
    """The PC side of one robot connection: listen, accept with HELLO, stop-and-wait commands."""

    def __init__(self, config: RobotConfig, table: Mapping[int, Signature], library_hash: int):
        if config.language not in p.ENCODING_OF:
            raise RunError(f"unknown robot language {config.language!r}; known: {', '.join(sorted(p.ENCODING_OF))}")
        try:
            self.token = token_groups(robot_token(config.token))
        except TokenError as exc:
            raise RunError(f"robot-link token ({ROBOT_TOKEN_ENV} or the cell's deployment token): {exc}") from None
        self.config, self.table, self.library_hash = config, dict(table), library_hash
        self.encoding = p.ENCODING_OF[config.language]
        self.server: socket.socket | None = None
        self.conn: socket.socket | None = None
        self.reader: MessageReader | None = None
        self.seq = 0
        self.lock = threading.Lock()
        self.last_io = time.monotonic()
        self.closed = threading.Event()
        self.rejected: list[str] = []  # clients dropped before the robot's HELLO (peer: why)

    @property
    def port(self) -> int:
        return self.server.getsockname()[1] if self.server else self.config.port

    def listen(self) -> RobotLink:
        server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:  # resolved here, in Python, so that the address bound is the one looked up
            address = socket.getaddrinfo(self.config.host, self.config.port, socket.AF_INET, socket.SOCK_STREAM)[0][4]
            server.bind(address)
        except (OSError, OverflowError) as exc:
            server.close()
            detail = getattr(exc, "strerror", None) or exc
            raise RunError(f"cannot listen for the robot on {self.config.host}:{self.config.port}: {detail}") from None
        server.listen(8)
        self.server = server
        return self

    def accept(self, timeout: float | None = None) -> None:
        """Wait for the robot: the first client whose HELLO carries the token (docs/security.md);
        silent, malformed or token-less clients are dropped and the listener stays open."""
        assert self.server is not None, "listen() first"
        try:
            accepted = accept_robot(self.server, self.encoding, self.token, self.library_hash, timeout, self.rejected)
        except HandshakeError as exc:
            self.close()
            raise RunError(str(exc)) from None
        if accepted is None:
            dropped = f" (dropped: {'; '.join(self.rejected)})" if self.rejected else ""
            raise RunError(f"no robot connected to {self.config.host}:{self.port} within {timeout} s{dropped}")
        self.conn, self.seq = accepted.sock, 0
        self.reader = MessageReader(accepted.sock, accepted.decoder)
        self.reader.pending.extend(accepted.pending)
        self.last_io = time.monotonic()
        threading.Thread(target=self._keepalive, daemon=True).start()

    def call(self, skill_id: int, values: Sequence[float], timeout: float = p.REPLY_TIMEOUT_S) -> tuple[float, ...]:
        """Send one command and wait for its reply; a refusal or a lost link raises RunError."""
        name = self.table[skill_id].name if skill_id in self.table else "ping"
        with self.lock:
            if self.conn is None:
                raise RunError(f"no robot connection for {name}")
            self.seq = p.next_seq(self.seq)
            seq = self.seq
            try:
                self.conn.settimeout(SEND_TIMEOUT_S)  # a robot that stops reading cannot block the PC
                self.conn.sendall(p.encode(p.command(seq, skill_id, values), self.encoding))
            except OSError as exc:
                self.close()
                raise RunError(f"robot connection lost sending {name} (seq {seq}): {exc}") from None
            reply = self._receive(timeout, f"reply to {name} (seq {seq})")
            self.last_io = time.monotonic()
        if reply.type is not p.MessageType.REPLY or reply.seq != seq:
            self.close()
            raise RunError(f"robot answered {name} (seq {seq}) with {reply}")
        if reply.code != p.Status.OK:
            status = p.Status(reply.code).name if reply.code in p.Status._value2member_map_ else str(reply.code)
            raise RunError(f"robot refused {name} (seq {seq}): {status}")
        return reply.values

    def _receive(self, timeout: float, what: str) -> p.Message:
        assert self.reader is not None
        try:
            return self.reader.next(timeout, p.FRAME_TIMEOUT_S)
        except LinkTimeout as exc:
            self.close()
            if exc.started:
                raise RunError(f"the robot's {what} did not complete within the frame deadline ({exc})") from None
            raise RunError(f"no {what} from the robot within {timeout:g} s") from None
        except LinkClosed as exc:
            self.close()
            if exc.reset:
                raise RunError(f"robot connection lost waiting for {what}: {exc}") from None
            raise RunError(f"robot closed the connection while the PC waited for {what}") from None
        except p.ProtocolError as exc:
            self.close()
            raise RunError(f"malformed data from the robot while waiting for {what}: {exc}") from None

    def _keepalive(self) -> None:
        while not self.closed.wait(0.5):
            if time.monotonic() - self.last_io >= p.KEEPALIVE_S and self.lock.acquire(blocking=False):
                self.lock.release()
                try:
                    self.call(p.PING_SKILL_ID, ())
                except RunError:
                    return

    def close(self) -> None:
        self.closed.set()
        for sock in (self.conn, self.server):
            if sock is not None:
                try:
                    sock.close()
                except OSError:
                    pass
        self.conn = None


class Context:
    """What generated functions call: other activities, the robot, devices, branches, signals."""

    def __init__(self, activities: Mapping[str, ActivityInfo], robot: RobotLink | None, devices: Devices | None = None):
        self.activities, self.robot_link = activities, robot
        self.devices = devices or StandardDevices()
        self.signals: dict[str, threading.Semaphore] = {}
        self.signal_lock = threading.Lock()
        self.log: list[str] = []
        self.warnings: list[str] = []

    def call(self, name: str, args: Mapping[str, Any], lane: str = "") -> dict:
        info = self.activities.get(name)
        if info is None:
            raise RunError(f"unknown activity {name!r}; known: {', '.join(sorted(self.activities))}")
        params: dict[str, Any] = {}
        names = [row[0] for row in info.parameters]
        for pname, default, has_default in info.parameters:
            if pname in args:
                params[pname] = args[pname]
            elif has_default:
                params[pname] = default
            else:
                raise RunError(f"{name}: parameter {pname!r} has no value")
        extra = sorted(set(args) - set(names))
        if extra:
            raise RunError(
                f"{name}: unknown parameter(s) {', '.join(extra)}; its parameters: {', '.join(names) or 'none'}"
            )
        self.log.append(name)
        return info.function(self, params)

    def robot(self, skill_id: int, params: Mapping[str, Any]) -> dict:
        if self.robot_link is None:
            raise RunError("this run has no robot connection")
        signature = self.robot_link.table[skill_id]
        language = self.robot_link.config.language
        path = signature.path_slot
        if path is not None and not 1 <= len(params[path.name]) <= p.MAX_PATH_POSES:
            raise RunError(
                f"{signature.name}: path {path.name!r} has {len(params[path.name])} poses; "
                f"1 to {p.MAX_PATH_POSES} can be sent"
            )
        arm = getattr(self.robot_link.config, "arm", None)  # links built by hand may have no arm
        try:
            values = pack(signature, params, language, arm.configurator().confdata if arm else None)
        except errors.InputError as exc:  # a target the arm cannot reach (or no arm model): never sent
            raise RunError(f"{signature.name}: not sent, {exc}") from None
        except (ValueError, TypeError, KeyError) as exc:
            raise RunError(f"{signature.name}: cannot encode parameters for {language}: {exc}") from None
        if language == "krl":
            self.warnings.extend(krl_precision_warnings(signature, values))
        if len(values) > p.MAX_VALUES:
            raise RunError(f"{signature.name}: {len(values)} values exceed the protocol's {p.MAX_VALUES}")
        refused = value_errors(signature, values, language)
        if refused:  # the robot would answer BAD_VALUE; say why, and send nothing
            raise RunError(f"{signature.name}: not sent, the robot refuses {'; '.join(refused)}")
        reply = self.robot_link.call(skill_id, values)
        if len(reply) != sum(s.size(language) for s in signature.outputs):
            raise RunError(
                f"{signature.name}: robot replied {len(reply)} values for outputs {[s.name for s in signature.outputs]}"
            )
        try:
            return unpack(signature.outputs, reply, language)
        except (ValueError, ArithmeticError) as exc:  # a reply the robot should never send: fail, never guess
            raise RunError(f"{signature.name}: the robot's reply is not valid: {exc}") from None

    def device(self, op: str, args: Mapping[str, Any], lane: str, path: str = "", outputs: Sequence[str] = ()) -> dict:
        """Run a PC-side device operation; pins the device did not produce carry None (fUML)."""
        try:
            produced = dict(self.devices.run(op, args, lane) or {})
            return {pin: produced.get(pin) for pin in outputs} | produced
        except RunError:
            raise
        except Exception as exc:  # noqa: BLE001 - a device failure ends the run with its message
            raise RunError(f"{path or op}: device operation {op!r} failed: {exc}") from exc

    def parallel(self, *branches: Callable[[], None]) -> None:
        """Fork/join: every branch runs; the join waits for all; the first failure is raised."""
        with ThreadPoolExecutor(max_workers=len(branches)) as pool:
            futures = [pool.submit(b) for b in branches]
            errors = [f.exception() for f in futures]
        for error in errors:
            if error is not None:
                raise error

    def begin_skill(self, order: Any) -> None:
        """Called before each recipe skill (each attempt in a task tree): a hook for cells and tests."""

    def _signal(self, name: str) -> threading.Semaphore:
        with self.signal_lock:
            return self.signals.setdefault(name, threading.Semaphore(0))

    def send(self, name: str) -> None:
        self._signal(name).release()

    def accept(self, name: str, timeout: float = p.REPLY_TIMEOUT_S) -> None:
        if not self._signal(name).acquire(timeout=timeout):
            raise RunError(f"signal {name!r} never arrived within {timeout:g} s")


# --- recipes -------------------------------------------------------------------------------------


def load_recipe(path: str | Path) -> dict:
    try:
        recipe = json.loads(read_limited_text(path))
    except (OSError, ValueError) as exc:
        raise RunError(f"{path}: cannot read the control recipe: {exc}") from None
    if not isinstance(recipe, dict) or not isinstance(recipe.get("skills"), list):
        raise RunError(f"{path}: a control recipe is a JSON object with a 'skills' list")
    return recipe


def run_recipe(recipe: Mapping[str, Any], ctx: Context) -> dict:
    """Run the recipe's skills in order; stop at the first whose ``ok`` output is false. A recipe
    with a task tree (``actgen-recipe/2``) follows its tree instead (``run_tree``)."""
    steps = sorted(recipe["skills"], key=lambda s: s.get("order", 0) if isinstance(s, dict) else 0)
    for step in steps:
        if not isinstance(step, dict) or step.get("type") not in ctx.activities:
            raise RunError(
                f"recipe step {str(step)[:80]} names no known skill; known: {', '.join(sorted(ctx.activities))}"
            )
    if isinstance(recipe.get("tree"), dict):
        return run_tree(recipe, ctx)
    results: list[dict] = []
    produced: dict[Any, Mapping[str, Any]] = {}
    for step in steps:
        ctx.begin_skill(step.get("order"))
        try:
            params = resolve_parameters(step.get("parameters") or {}, produced)
        except OutputReferenceError as exc:
            raise RunError(f"recipe step {step.get('order')}: {exc}") from None
        outputs = produced[step.get("order")] = ctx.call(step["type"], params)
        ok = outputs.get("ok", True) is not False
        results.append({"order": step.get("order"), "type": step["type"], "ok": ok})
        if not ok:
            return {"status": "failed", "failed_at": step.get("order"), "skills": results}
    return {"status": "completed", "skills": results}


def run_tree(recipe: Mapping[str, Any], ctx: Context) -> dict:
    """Follow the recipe's task tree (``actgen.wire.taskwalk``, the interpreter's walk) with the
    interpreter's world state (``actgen.wire.worldstate.World``, each skill's roles from the
    generated table): a precondition that does not hold fails the skill before anything is sent;
    a skill fails when its ``ok`` or ``found`` output is false or when it raises ``RunError`` (a
    fallback or retry may catch it); output references are filled from earlier skills' outputs;
    ``if`` conditions read the outputs and the world state."""
    produced: dict[int, dict] = {}
    results: list[dict] = []
    world = World(lambda skill_type: ctx.activities[skill_type].roles if skill_type in ctx.activities else ())

    def run_skill(step: Mapping[str, Any]) -> bool:
        message = world.check(step) or ""
        outputs: dict = {}
        if not message:
            ctx.begin_skill(step["order"])
            try:
                params = resolve_parameters(step.get("parameters") or {}, produced)
                outputs = ctx.call(step["type"], params)
            except (RunError, OutputReferenceError) as exc:
                message = str(exc)
        produced[step["order"]] = outputs
        ok = not message and all(outputs.get(flag, True) is not False for flag in ("ok", "found"))
        world.ended(step, ok)
        results.append(
            {"order": step["order"], "type": step["type"], "ok": ok} | ({"message": message} if message else {})
        )
        return ok

    skills = {s["order"]: s for s in recipe["skills"]}
    ok = TreeWalk(skills, run_skill, lambda cond: world.holds(cond, produced)).run(recipe["tree"])
    failed = [r["order"] for r in results if not r["ok"]]
    return {"status": "completed" if ok else "failed", "skills": results} | (
        {} if ok or not failed else {"failed_at": failed[-1]}
    )


def load_devices(spec: str) -> Devices:
    """``package.module:factory`` -> ``factory()``: how a cell plugs its camera into the controller."""
    module_name, _, attr = spec.partition(":")
    try:
        factory = getattr(importlib.import_module(module_name), attr or "devices")
    except (ImportError, AttributeError) as exc:
        raise RunError(f"--devices {spec!r}: {exc}") from None
    devices = factory()
    if not callable(getattr(devices, "run", None)):
        raise RunError(f"--devices {spec!r} did not return an object with run(op, args, lane)")
    return devices


def main(
    argv: Sequence[str] | None,
    activities: Mapping[str, ActivityInfo],
    table: Mapping[int, Signature],
    library_hash: int,
    robot: RobotConfig,
    devices: Devices | None = None,
) -> int:
    parser = argparse.ArgumentParser(description="actgen generated task controller")
    parser.add_argument("recipe", help="control recipe (JSON)")
    parser.add_argument("--host", default=robot.host)
    parser.add_argument("--port", type=int, default=robot.port)
    parser.add_argument("--language", default=robot.language, choices=sorted(ENCODINGS))
    parser.add_argument("--accept-timeout", type=float, default=60.0, help="seconds to wait for the robot to connect")
    parser.add_argument(
        "--devices",
        metavar="MODULE:FACTORY",
        help="PC-side devices: a callable returning an object with run(op, args, lane)",
    )
    args = parser.parse_args(argv)
    try:
        recipe = load_recipe(args.recipe)
        if args.devices:
            devices = load_devices(args.devices)
        link = RobotLink(RobotConfig(args.host, args.port, args.language, arm=robot.arm), table, library_hash).listen()
        print(json.dumps({"listening": [args.host, link.port]}), flush=True)
        try:
            link.accept(args.accept_timeout)
            ctx = Context(activities, link, devices)
            result = run_recipe(recipe, ctx)
            if ctx.warnings:
                result["warnings"] = ctx.warnings
        finally:
            link.close()
    except RunError as exc:
        print(json.dumps({"status": "error", "message": str(exc)}))
        return 1
    except Exception as exc:  # noqa: BLE001 - report, as JSON, what the run could not survive
        print(json.dumps({"status": "error", "message": f"internal error: {type(exc).__name__}: {exc}"}))
        return 3
    print(json.dumps(result))
    return 0 if result["status"] == "completed" else 1
