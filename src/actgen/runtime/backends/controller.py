"""The ``controller`` route: the generated Python task controller against the virtual robot controller.

This is the deployment path rehearsed end to end: the PC side is the generated task controller
(``generated/python/task_controller.py``, its functions, ``RobotLink`` as the TCP server), the
robot side is a cell process (``actgen.runtime.processes.virtual``: physics, the virtual skill
selector as TCP client, the camera service). Nothing here imports pybullet. ``PcSide`` is what
every controller route shares (the ``robotprogram`` and ``tcp`` backends build on it): the
generated code, the link, one skill through the generated functions, the cell's report.

Stale code is never run: the generated controller's library hash must match the library the
recipe was checked against, else the run stops before connecting.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import secrets
import select
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from actgen.cell import Cell, as_cell, load_cell
from actgen.codegen.generator import config_from_cell, deployment_facts
from actgen.codegen.lowering import lower
from actgen.errors import InputError
from actgen.languages import generate
from actgen.library import Library
from actgen.linktoken import CELL_TOKEN_ENV
from actgen.recipe.model import Recipe, RecipeSkill
from actgen.recipe.source import write_json_atomic
from actgen.runtime.backends import Backend, BackendRequest, SkillOutcome
from actgen.runtime.interrupts import deferred_interrupts
from actgen.runtime.outcome import judge_parts
from actgen.semantics import DEFAULT_MAX_STEPS
from actgen.semantics.devices import DeviceError
from actgen.sim.localisation import check_localised_parts
from actgen.sim.remote import VISION_OPS, CellClient
from actgen.wire import support
from actgen.wire.skilltable import previous_ids

READY_TIMEOUT_S = 60.0
CONNECT_TIMEOUT_S = 30.0


def load_controller(folder: Path) -> ModuleType:
    """Import a generated ``python/task_controller.py`` as a module (it is plain Python)."""
    path = folder / "python" / "task_controller.py"
    spec = importlib.util.spec_from_file_location(f"actgen_generated_{abs(hash(str(path)))}", path)
    if spec is None or spec.loader is None:
        raise InputError(f"{path}: cannot load the generated task controller")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def prepare_code(library: Library, cell: Cell | str | Path, generated: str | None, scratch: Path) -> tuple[Path, str]:
    """The generated code to run: ``generated`` if given (must match the library), else fresh."""
    cell = as_cell(cell)
    if generated:
        folder = Path(generated)
        if not (folder / "python" / "task_controller.py").is_file() or not (folder / "skill_table.json").is_file():
            raise InputError(
                f"{folder}: no generated python/task_controller.py and skill_table.json (run actgen generate)"
            )
        note = f"generated code from {folder}"
    else:
        result = generate(library, ["python"], config_from_cell(cell))
        for name, text in result.files.items():
            (scratch / name).parent.mkdir(parents=True, exist_ok=True)
            (scratch / name).write_text(text, encoding="utf-8")
        folder, note = scratch, "task controller generated for this run"
    table = json.loads((folder / "skill_table.json").read_text(encoding="utf-8"))
    # the ids that table assigned and the cell's limits, which are part of the hash
    expected = lower(
        library, previous=previous_ids(table), limits=cell.limits, deployment=deployment_facts(config_from_cell(cell))
    ).library_hash
    if table.get("library_hash") != expected:
        raise InputError(
            f"{folder}: the generated code is from another library (hash {table.get('library_hash')}, "
            f"library {expected}): regenerate it with actgen generate"
        )
    return folder, note


class CellCamera:
    """The generated controller's PC-side devices: vision ops go to the cell service."""

    def __init__(self, client: CellClient):
        self.client = client

    def ops(self) -> dict[str, Any]:
        return {op: (lambda args, op=op: self._run(op, args)) for op in VISION_OPS}

    def _run(self, op: str, args: Mapping[str, Any]) -> Mapping[str, Any]:
        return self.client.call({"op": op, "args": dict(args), "lane": "vision", "path": op})["outputs"]


class PcSide(Backend):
    """A route whose skills run through the generated task controller over its robot link.

    Subclasses ``_open`` the robot side (``self.link`` accepted, ``self.client`` the cell service
    or None); a skill is one call of its generated function, its ``seconds`` the cell's physics
    clock between start and end (``None`` when the cell cannot say), or wall time without a cell."""

    name = "controller"

    def __init__(self, request: BackendRequest, cell: Cell | None):
        self.started = time.perf_counter()
        self.recipe, self.library, self.cell = request.recipe, request.library, cell
        self.record: str | None = request.options.get("record")
        self.generated: str | None = request.options.get("generated")
        self.client: CellClient | None = None
        self.link: support.RobotLink | None = None
        self.statuses: dict[int, str] = {}
        self.note = ""
        self._stack = contextlib.ExitStack()
        try:
            self.scratch = Path(
                self._stack.enter_context(tempfile.TemporaryDirectory(prefix=f"actgen-{self._robot_name()}-"))
            )
            self._open(request)
        except BaseException:
            self.close()
            raise
        self.ctx = support.Context(
            self.module.ACTIVITIES,
            self.link,
            support.StandardDevices(ops=CellCamera(self.client).ops() if self.client is not None else {}),
        )

    def _robot_name(self) -> str:
        """What the robot side is, for the run's scratch folder (``actgen-virtual-*``, ``actgen-krl-*``)."""
        return "virtual"

    def _open(self, request: BackendRequest) -> None:  # pragma: no cover - every route defines it
        raise NotImplementedError

    def _code(self, cell: Cell) -> None:
        """The generated PC side (``generated`` or fresh for this run), loaded as ``self.module``."""
        folder, self.note = prepare_code(self.library, cell, self.generated, self.scratch / "pc")
        self.folder, self.module = folder, load_controller(folder)

    def _listen(self, host: str, port: int, language: str, token: str | None) -> support.RobotLink:
        self.link = support.RobotLink(
            support.RobotConfig(host, port, language, token, arm=self.module.ROBOT.arm),
            self.module.SKILL_TABLE,
            self.module.LIBRARY_HASH,
        ).listen()
        self._stack.callback(self.link.close)
        return self.link

    def _accept(self, timeout: float) -> None:
        try:
            self.link.accept(timeout)
        except DeviceError as exc:
            raise DeviceError(f"the robot controller did not connect: {exc}") from None

    def run_skill(
        self,
        library: Library,
        skill: RecipeSkill,
        inputs: dict[str, Any],
        seed: int = 0,
        max_steps: int = DEFAULT_MAX_STEPS,
    ) -> SkillOutcome:
        """One skill through its generated function (the robot runs its selector cases)."""
        begun = self._clock()
        try:
            outputs = self.ctx.call(skill.type, inputs)
        except (DeviceError, InputError) as exc:
            return SkillOutcome(False, message=str(exc), seconds=self._since(begun))
        return SkillOutcome(True, dict(outputs), self._since(begun))

    def _clock(self) -> float | None:
        """The cell's physics clock, or None without a cell or when it cannot answer (the skill
        then has no simulated seconds rather than a made-up figure)."""
        if self.client is None or self.clock == "wall":
            return None
        try:
            return self.client.clock()
        except DeviceError:
            return None

    def _since(self, begun: float | None) -> float | None:
        ended = self._clock()
        return None if begun is None or ended is None else ended - begun

    def end_skill(self, skill: RecipeSkill, report: Any) -> None:
        self.statuses[skill.order] = report.status.value

    def summary(self) -> dict[str, Any]:
        """The cell service's report (parts judged against the cell's tolerances, operations),
        the record, then the robot side stopped: its ``robot_connections``."""
        result: dict[str, Any] = {}
        if self.client is not None:
            try:
                data = self.client.report()
                parts_cell = self.cell or Cell(cell=self.recipe.cell)
                result.update(
                    parts=judge_parts(self.recipe, self.library, parts_cell, data["parts"], self.statuses),
                    sim_seconds=data["sim_seconds"],
                    table_contacts=data["table_contacts"],
                    final_part_poses=data.get("final_part_poses"),
                    cell_operations=[{k: op[k] for k in ("op", "path", "moved")} for op in data["operations"]],
                )
                if self.record:
                    result["recorded"] = self.client.record(str(Path(self.record).resolve()))
            except DeviceError as exc:
                result.update(parts=None, sim_seconds=None, cell_error=str(exc))
        result.update(self._stop())
        return {**result, "code": self.note, "wall_seconds": round(time.perf_counter() - self.started, 4)}

    def _stop(self) -> dict[str, Any]:
        """Stop the robot side; the fields it leaves in the report."""
        self.close()
        return {}

    def complete(self, result: dict[str, Any]) -> dict[str, Any]:
        return write_summary(result, self.record)

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        self._stack.close()


class CellProcessRoute(PcSide):
    """A controller route whose robot side is a cell process started for the run."""

    process_module = "actgen.runtime.processes.virtual"

    def _open(self, request: BackendRequest) -> None:
        cell = self.cell
        self._code(cell)
        language, options = self._robot_side(request)
        token = config_from_cell(cell).token  # what the robot side sends for this cell
        self._listen("127.0.0.1", self._port(cell), language, token)
        command = cell_process_command(
            self.process_module,
            request.spec,
            list(request.options.get("library_paths", ())),
            request.options.get("seed"),
            *options(self.link.port),
        )
        check_localised_parts(cell, self.recipe.skills)  # refused before the cell process starts
        self._start(command)
        self._accept(CONNECT_TIMEOUT_S)

    def _port(self, cell: Cell) -> int:
        return 0

    def _robot_side(self, request: BackendRequest) -> tuple[str, Callable[[int], list[str]]]:
        """The wire language and the cell process's own options (given the PC's port)."""
        language, faults = self.module.ROBOT.language, dict(request.options.get("faults") or {})

        def options(port: int) -> list[str]:
            command = [
                "--pc",
                f"127.0.0.1:{port}",
                "--skill-table",
                str(self.folder / "skill_table.json"),
                "--language",
                language,
            ]
            command += [arg for part in faults.get("take_away", ()) for arg in ("--take-away", part)]
            command += [arg for part in faults.get("omit", ()) for arg in ("--omit", part)]
            for fault in ("drop_after", "crash_after"):
                command += (
                    [] if faults.get(fault) is None else [f"--{fault.replace('_', '-')}", str(int(faults[fault]))]
                )
            return command

        return language, options

    def _start(self, command: list[str]) -> None:
        """Start the cell process in its own session (a Ctrl-C at the terminal reaches this
        process only, which then stops the child through its service) and wait for its ready line."""
        token = secrets.token_hex(16)  # the cell service's token, known to this process and the child only
        if self.record:
            command = [*command, "--record-dir", str(Path(self.record).resolve())]
        with deferred_interrupts():  # a Ctrl-C inside Popen would leave the child running, unreaped
            self.process = subprocess.Popen(
                command,
                stdout=subprocess.PIPE,
                text=True,
                env={**os.environ, CELL_TOKEN_ENV: token},
                start_new_session=True,
            )
            self.sessions: list[dict[str, Any]] | None = None
            self._stack.callback(self._reap)
        ready = _ready_line(self.process)
        if not ready.get("ready"):
            raise InputError(f"cell process: {ready.get('error', 'not ready')}")
        self.client = CellClient("127.0.0.1", ready["service_port"], token=token)

    def _stop(self) -> dict[str, Any]:
        if self.client is not None:
            self.client.close()  # the service's shutdown: the cell process says goodbye
            self.client = None
        if self.link is not None:
            self.link.close()
        self.sessions = _finish(self.process)
        self.close()
        return {"robot_connections": self.sessions}

    def _reap(self) -> None:
        """Interrupted or failed before the service said goodbye: stop the cell process now."""
        if self.sessions is None:
            self.process.terminate()
            self.sessions = _finish(self.process)


def open_controller_backend(request: BackendRequest) -> CellProcessRoute:
    return CellProcessRoute(request, request.cell or load_cell(request.spec))


def run_via_controller(
    recipe: Recipe,
    library: Library,
    cell_path: str,
    library_paths: list[str],
    seed: int | None = None,
    record: str | None = None,
    generated: str | None = None,
    faults: Mapping[str, Any] | None = None,
    on_skill: Callable[[Mapping[str, Any]], None] | None = None,
    cell: Cell | None = None,
) -> dict[str, Any]:
    """Run ``recipe`` on the ``controller`` route; the run report (``actgen.runtime.report``).
    ``cell``: ``cell_path`` already parsed."""
    from actgen.runtime.route import run_route

    options = {
        "via_controller": True,
        "library_paths": library_paths,
        "seed": seed,
        "record": record,
        "generated": generated,
        "faults": faults,
    }
    return run_route(cell_path, recipe, library, options, on_skill=on_skill, cell=cell)


def cell_process_command(
    process: str, cell_path: str, library_paths: Sequence[str], seed: int | None, *options: str
) -> list[str]:
    """The command line of a cell process module (``python -m process``): ``--cell``, the
    process's own ``options``, then the ``--library`` and ``--seed`` every cell process takes."""
    command = [sys.executable, "-m", process, "--cell", str(cell_path), *options]
    command += [arg for path in library_paths for arg in ("--library", str(path))]
    return command + ([] if seed is None else ["--seed", str(seed)])


def _ready_line(cell: subprocess.Popen) -> dict[str, Any]:
    """The cell process's first line, waited for at most READY_TIMEOUT_S (a hung child fails the run)."""
    readable, _, _ = select.select([cell.stdout], [], [], READY_TIMEOUT_S)
    if not readable:
        raise DeviceError(f"the cell process printed no ready line within {READY_TIMEOUT_S:g} s")
    try:
        ready = json.loads(
            cell.stdout.readline() or '{"ready": false, "error": "the cell process ended before it was ready"}'
        )
    except ValueError:
        ready = {"ready": False, "error": "the cell process's first line is not its ready line"}
    return ready if isinstance(ready, dict) else {"ready": False, "error": "bad ready line"}


def write_summary(report: dict[str, Any], record: str | None) -> dict[str, Any]:
    """``--record DIR`` of a controller run: ``summary.json`` beside the cell's pictures and trace
    (the cell process writes those; the run report with its judged parts is the PC's)."""
    if record:
        folder = Path(record)
        folder.mkdir(parents=True, exist_ok=True)
        files = sorted(report.get("recorded") or [])
        write_json_atomic(folder / "summary.json", {**report, "files": files})
        report["recorded"] = [*files, "summary.json"]
    return report


def _finish(cell: subprocess.Popen) -> list[dict[str, Any]]:
    """Wait for the cell process; its last stdout line tells what each robot session saw."""
    try:
        rest, _ = cell.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        cell.kill()
        rest, _ = cell.communicate()
        return [{"ended": "killed: the cell process did not stop"}]
    for line in reversed((rest or "").splitlines()):
        try:
            data = json.loads(line)
        except ValueError:
            continue
        if "robot_connections" in data:
            return data["robot_connections"]
    return [{"ended": f"cell process exited with code {cell.returncode} without a report"}]
