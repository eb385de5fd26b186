"""The cell behind the server: one runtime backend, one worker thread, one run at a time.

The backend (``dry`` or a pybullet cell file, chosen as ``actgen run --cell`` chooses it) is
opened once and kept for the server's life, as a real cell is: the robot stays where the last
skill left it. Skills and recipes run in the worker thread through the task interpreter's own
functions (``run_skill``, ``run_recipe``), so a skill served over OPC UA behaves exactly as the
same skill in ``actgen run``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from actgen.cell import LimitsSpec, load_cell
from actgen.errors import InputError
from actgen.library import Library
from actgen.recipe.model import Recipe, RecipeSkill
from actgen.runtime import SkillStatus, backend_kind, open_backend, run_recipe
from actgen.runtime.interpreter import run_skill
from actgen.semantics import DEFAULT_MAX_STEPS
from actgen.semantics.devices import OpRequest
from actgen.serve.opcua.arguments import pose_numbers
from actgen.serve.opcua.control import GuardedBackend, RunControl, Throttle

SERVER_PART = "opcua/server|cell"  # the part id of the one-skill recipe a Start call runs
POSE_UPDATE_S = 0.05


@dataclass
class Outcome:
    """How a run ended: status ``succeeded`` / ``failed`` / ``halted``, why, outputs, seconds."""

    status: str
    message: str = ""
    seconds: float = 0.0
    outputs: dict[str, Any] = field(default_factory=dict)
    skills: list[dict[str, Any]] = field(default_factory=list)

    @property
    def succeeded(self) -> bool:
        return self.status == "succeeded"

    def to_json(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "message": self.message,
            "seconds": round(self.seconds, 6),
            "skills": self.skills,
        }


def one_skill_recipe(skill: str, cell: str, parameters: dict[str, Any] | None = None) -> Recipe:
    """The recipe of one Start call: the skill with the client's arguments."""
    return Recipe.model_validate(
        {
            "format": "actgen-recipe/1",
            "task": "opcua",
            "cell": cell,
            "units": {"length": "m", "orientation": "quaternion_wxyz"},
            "skills": [
                {
                    "order": 1,
                    "type": skill,
                    "part": SERVER_PART,
                    "targets": [SERVER_PART],
                    "parameters": parameters or {},
                }
            ],
        }
    )


class CellBase:
    """What every cell gives the server: one worker thread, one run at a time, the robot's pose
    and motion count (published through ``on_pose``)."""

    kind = "cell"

    def __init__(self, spec: str, library: Library):
        self.spec, self.library = spec, library
        self.limits = LimitsSpec()
        self.name = "dry"
        self.motions = 0
        self.pose: list[float] = []
        self.on_pose: Callable[[], None] = lambda: None  # the server publishes pose and motion count
        self.busy: str | None = None
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="actgen-cell")
        self._lock = threading.Lock()

    def robot_model(self) -> str:
        raise NotImplementedError

    def run_skill(self, skill: str, inputs: dict[str, Any], control: RunControl) -> Outcome:
        raise NotImplementedError

    def run_recipe(self, recipe: Recipe, control: RunControl) -> Outcome:
        raise NotImplementedError

    def claim(self, owner: str) -> str | None:
        """Reserve the cell for a run; returns who holds it when it is busy."""
        with self._lock:
            if self.busy is not None:
                return self.busy
            self.busy = owner
            return None

    def release(self) -> None:
        with self._lock:
            self.busy = None

    def submit(self, work: Callable[[], Outcome]) -> Future[Outcome]:
        return self._worker.submit(work)

    def close(self) -> None:
        self._worker.shutdown(wait=True)


def open_cell(
    spec: str,
    library: Library,
    seed: int | None = None,
    robot_cell: str | None = None,
    camera: str | None = None,
    generated: str | None = None,
) -> CellBase:
    """The cell a ``--cell`` value names: a runtime backend, or a robot controller over TCP."""
    if backend_kind(spec) == "tcp":
        from actgen.serve.opcua.robotlink import RobotCell

        return RobotCell(spec, library, robot_cell, camera, generated)
    return Cell(spec, library, seed)


class Cell(CellBase):
    """A runtime backend (dry or the pybullet cell), opened in the worker thread and kept."""

    def __init__(self, spec: str, library: Library, seed: int | None = None):
        super().__init__(spec, library)
        self.kind = backend_kind(spec)
        self.seed = seed
        self.cell_file = load_cell(spec) if self.kind == "sim" else None
        if self.cell_file:
            self.limits, self.name = self.cell_file.limits, self.cell_file.cell
        first = next(iter(sorted(a.name for a in library.activities.values() if a.layer.value == "skill")), None)
        if first is None:
            raise InputError("the library has no skills to serve")
        options = {"seed": seed} if seed is not None else {}
        self.backend = self._worker.submit(
            open_backend, spec, one_skill_recipe(first, self.name), library, options
        ).result()
        self._worker.submit(self._read_pose).result()

    def robot_model(self) -> str:
        return self.cell_file.robot.urdf if self.cell_file else "dry cell (no robot)"

    # -- runs (in the worker thread) ----------------------------------------------------------
    def run_skill(self, skill: str, inputs: dict[str, Any], control: RunControl) -> Outcome:
        step = RecipeSkill.model_validate(
            {"order": 1, "type": skill, "part": SERVER_PART, "targets": [SERVER_PART], "parameters": inputs}
        )
        with self._guarded(control) as backend:
            backend.begin_skill(step)
            report = run_skill(self.library, step, backend, dict(inputs), self.seed or 0, DEFAULT_MAX_STEPS)
            backend.end_skill(step, report)
        self._read_pose()
        status = "halted" if control.halted else report.status.value
        return Outcome(status, report.message, report.seconds, report.outputs, [report.to_json()])

    def run_recipe(self, recipe: Recipe, control: RunControl) -> Outcome:
        with self._guarded(control) as backend:
            report = run_recipe(recipe, self.library, backend, seed=self.seed or 0)
        self._read_pose()
        failure = report.failure
        status = "halted" if control.halted else report.status
        outputs = (
            report.skills[-1].outputs if report.skills and report.skills[-1].status is SkillStatus.SUCCEEDED else {}
        )
        return Outcome(
            status, failure.message if failure else "", report.seconds, outputs, [s.to_json() for s in report.skills]
        )

    def _guarded(self, control: RunControl) -> GuardedBackend:
        return GuardedBackend(self.backend, control, self._count_motion, Throttle(POSE_UPDATE_S, self._read_pose))

    def _count_motion(self, request: OpRequest) -> None:
        """A motion is about to start: the count and a fresh pose (the throttled reads during a
        motion may have missed a short one before it, and a client would see where it began)."""
        self.motions += 1
        self._read_pose()

    def _read_pose(self) -> None:
        """The TCP pose in the robot base frame: measured in the pybullet cell, the last
        commanded target in the dry cell (which has no robot to measure)."""
        if self.kind == "sim":
            scene = self.backend.handler.scene
            pose = scene.base.inverse() * scene.arm.tcp()
            self.pose = pose_numbers(pose.to_json())
        else:
            self.pose = _last_target(self.backend.handler.log) or self.pose
        self.on_pose()

    def close(self) -> None:
        try:
            self._worker.submit(self.backend.close).result()
        finally:
            super().close()


def _last_target(log: list[Any]) -> list[float]:
    for op in reversed(log):
        if op.op in ("move_ptp", "move_lin") and isinstance(op.args.get("target"), dict):
            return pose_numbers(op.args["target"])
        if op.op == "follow_path" and op.args.get("path"):
            return pose_numbers(op.args["path"][-1])
    return []
