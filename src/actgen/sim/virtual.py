"""Run a recipe through the generated Python task controller and the virtual robot controller.

This is the deployment path rehearsed end to end: the PC side is the generated task controller
(``generated/python/task_controller.py``, its functions, ``actgen.codegen.support.RobotLink`` as
the TCP server), the robot side is ``actgen.sim.process`` (a separate process: physics, the
virtual skill selector as TCP client, the camera service). Nothing here imports pybullet.

Stale code is never run: the generated controller's library hash must match the library the
recipe was checked against, else the run stops before connecting.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType
from typing import Any, Mapping

from actgen.cell import load_cell
from actgen.codegen import support
from actgen.codegen.generator import config_from_cell, deployment_facts, generate
from actgen.codegen.lowering import lower
from actgen.codegen.skilltable import previous_ids
from actgen.errors import InputError
from actgen.library import Library
from actgen.recipe.model import Recipe
from actgen.runtime.interpreter import SUCCESS_OUTPUTS, resolve_parameters
from actgen.semantics.devices import DeviceError
from actgen.sim.remote import VISION_OPS, CellClient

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


def prepare_code(library: Library, cell_path: str, generated: str | None, scratch: Path) -> tuple[Path, str]:
    """The generated code to run: ``generated`` if given (must match the library), else fresh."""
    cell = load_cell(cell_path)
    if generated:
        folder = Path(generated)
        if not (folder / "python" / "task_controller.py").is_file() or not (folder / "skill_table.json").is_file():
            raise InputError(f"{folder}: no generated python/task_controller.py and skill_table.json (run actgen generate)")
        note = f"generated code from {folder}"
    else:
        result = generate(library, ["python"], config_from_cell(cell))
        for name, text in result.files.items():
            (scratch / name).parent.mkdir(parents=True, exist_ok=True)
            (scratch / name).write_text(text, encoding="utf-8")
        folder, note = scratch, "task controller generated for this run"
    table = json.loads((folder / "skill_table.json").read_text(encoding="utf-8"))
    # the ids that table assigned and the cell's limits, which are part of the hash
    expected = lower(library, previous=previous_ids(table), limits=cell.limits, deployment=deployment_facts(config_from_cell(cell))).library_hash
    if table.get("library_hash") != expected:
        raise InputError(f"{folder}: the generated code is from another library (hash {table.get('library_hash')}, "
                         f"library {expected}): regenerate it with actgen generate")
    return folder, note


class CellCamera:
    """The generated controller's PC-side devices: vision ops go to the cell service."""

    def __init__(self, client: CellClient):
        self.client = client

    def ops(self) -> dict[str, Any]:
        return {op: (lambda args, op=op: self._run(op, args)) for op in VISION_OPS}

    def _run(self, op: str, args: Mapping[str, Any]) -> Mapping[str, Any]:
        return self.client.call({"op": op, "args": dict(args), "lane": "vision", "path": op})["outputs"]


def run_via_controller(
    recipe: Recipe,
    library: Library,
    cell_path: str,
    library_paths: list[str],
    seed: int | None = None,
    record: str | None = None,
    generated: str | None = None,
    faults: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Run ``recipe``; return the run report (skills, parts, wall/sim seconds, robot sessions)."""
    started = time.perf_counter()
    faults = dict(faults or {})
    with tempfile.TemporaryDirectory(prefix="actgen-virtual-") as scratch:
        folder, note = prepare_code(library, cell_path, generated, Path(scratch))
        module = load_controller(folder)
        link = support.RobotLink(support.RobotConfig("127.0.0.1", 0, module.ROBOT.language), module.SKILL_TABLE, module.LIBRARY_HASH).listen()
        command = cell_process_command("actgen.sim.process", cell_path, library_paths, seed, "--pc", f"127.0.0.1:{link.port}",
                                       "--skill-table", str(folder / "skill_table.json"), "--language", module.ROBOT.language)
        command += [arg for part in faults.get("take_away", ()) for arg in ("--take-away", part)]
        command += [arg for part in faults.get("omit", ()) for arg in ("--omit", part)]
        for fault in ("drop_after", "crash_after"):
            command += [] if faults.get(fault) is None else [f"--{fault.replace('_', '-')}", str(int(faults[fault]))]
        report = drive_cell_process(recipe, library, module, link, command, record)
    report.update(code=note, wall_seconds=round(time.perf_counter() - started, 4))
    return report


def cell_process_command(process: str, cell_path: str, library_paths: list[str], seed: int | None, *options: str) -> list[str]:
    """The command line of a cell process module (``python -m process``): ``--cell``, the
    process's own ``options``, then the ``--library`` and ``--seed`` every cell process takes."""
    command = [sys.executable, "-m", process, "--cell", cell_path, *options]
    command += [arg for path in library_paths for arg in ("--library", path)]
    return command + ([] if seed is None else ["--seed", str(seed)])


def drive_cell_process(recipe: Recipe, library: Library, module: ModuleType, link: support.RobotLink, command: list[str],
                       record: str | None) -> dict[str, Any]:
    """Start a cell process (``command``), run the recipe against it, stop it; the report
    includes the process's ``robot_sessions``. Any cell process that prints the ready line and
    serves the cell service fits (the virtual controller, the robot-code interpreters)."""
    cell = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    try:
        report = _drive(recipe, library, module, link, cell, record)
    finally:
        link.close()
        sessions = _finish(cell)
    report["robot_sessions"] = sessions
    return report


def run_on_robot(recipe: Recipe, library: Library, address: str, generated: str | None, cell_path: str,
                 camera: str | None = None, accept_timeout: float = 60.0) -> dict[str, Any]:
    """``--cell tcp://HOST:PORT``: listen there for a real robot controller and run the recipe
    through the generated task controller; vision ops go to a cell service at ``camera``."""
    started = time.perf_counter()
    host, port = _address(address.removeprefix("tcp://"), "--cell tcp://HOST:PORT")
    with tempfile.TemporaryDirectory(prefix="actgen-robot-") as scratch:
        folder, note = prepare_code(library, cell_path, generated, Path(scratch))
        module = load_controller(folder)
        link = support.RobotLink(support.RobotConfig(host, port, module.ROBOT.language), module.SKILL_TABLE, module.LIBRARY_HASH).listen()
        client = CellClient(*_address(camera, "--camera HOST:PORT")) if camera else None
        try:
            report = _drive_with(recipe, library, module, link, client, None, accept_timeout)
        finally:
            link.close()
            if client is not None:
                client.close()
    report.update(code=note, wall_seconds=round(time.perf_counter() - started, 4))
    return report


def find_cell(models: str, name: str) -> str:
    """The cell file under ``models/cells`` whose ``cell:`` is ``name`` (the recipe's cell)."""
    for path in sorted(Path(models, "cells").glob("*.y*ml")):
        if load_cell(path).cell == name:
            return str(path)
    raise InputError(f"no cell file for cell {name!r} in {Path(models, 'cells')} (the generated code is configured from it)")


def _address(text: str, what: str) -> tuple[str, int]:
    host, _, port = text.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"{what}: expected HOST:PORT, got {text!r}")
    return host, int(port)


def _drive(recipe: Recipe, library: Library, module: ModuleType, link: support.RobotLink, cell: subprocess.Popen, record: str | None) -> dict:
    """Wait for the cell process's ready line, then run the recipe with its cell service as the camera."""
    ready = json.loads(cell.stdout.readline() or '{"ready": false, "error": "the cell process ended before it was ready"}')
    if not ready.get("ready"):
        raise InputError(f"cell process: {ready.get('error', 'not ready')}")
    client = CellClient("127.0.0.1", ready["service_port"])
    try:
        return _drive_with(recipe, library, module, link, client, record, CONNECT_TIMEOUT_S)
    finally:
        client.close()


def _drive_with(recipe: Recipe, library: Library, module: ModuleType, link: support.RobotLink, client: CellClient | None,
                record: str | None, accept_timeout: float) -> dict:
    """Accept the robot, run the skills, then ask the cell service (if any) for its report."""
    try:
        link.accept(accept_timeout)
    except support.RunError as exc:
        raise DeviceError(f"the robot controller did not connect: {exc}") from None
    ops = CellCamera(client).ops() if client is not None else {}
    ctx = support.Context(module.ACTIVITIES, link, support.StandardDevices(ops=ops))
    skills = _run_skills(recipe, library, ctx)
    report: dict[str, Any] = {"status": "succeeded" if all(s["status"] == "succeeded" for s in skills) else "failed", "skills": skills}
    if client is not None:
        try:
            cell_data = client.report()
            report.update(parts=[{k: r[k] for k in ("id", "position_error_mm", "orientation_error_deg")} for r in cell_data["parts"]],
                          sim_seconds=cell_data["sim_seconds"], table_contacts=cell_data["table_contacts"],
                          cell_operations=[{k: op[k] for k in ("op", "path", "moved")} for op in cell_data["operations"]])
            if record:
                report["recorded"] = client.record(str(Path(record).resolve()))
        except DeviceError as exc:
            report.update(parts=None, sim_seconds=None, cell_error=str(exc))
    return report


def _run_skills(recipe: Recipe, library: Library, ctx: support.Context) -> list[dict[str, Any]]:
    """The recipe's skills in order through the generated functions; stop at the first failure."""
    rows: list[dict[str, Any]] = []
    produced: dict[int, dict[str, Any]] = {}
    failed = False
    for skill in recipe.ordered():
        row = {"order": skill.order, "type": skill.type, "status": "skipped", "seconds": 0.0, "message": ""}
        rows.append(row)
        if failed:
            row["message"] = "not run: an earlier skill failed"
            continue
        begun = time.perf_counter()
        try:
            outputs = ctx.call(skill.type, resolve_parameters(skill, produced))
        except (support.RunError, InputError) as exc:
            row.update(status="failed", message=str(exc))
            failed = True
            continue
        finally:
            row["seconds"] = round(time.perf_counter() - begun, 4)
        produced[skill.order] = outputs
        activity = library.get(skill.type)
        bad = next((f for f in SUCCESS_OUTPUTS if f in activity.output_map and outputs.get(f) is not True), None)
        row["status"] = "failed" if bad else "succeeded"
        if bad:
            row["message"] = f"skill reported {bad} = {outputs.get(bad)!r}"
            failed = True
    return rows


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
        if "robot_sessions" in data:
            return data["robot_sessions"]
    return [{"ended": f"cell process exited with code {cell.returncode} without a report"}]
