"""Several robots in one pybullet world, stepping one physics clock together.

Each robot is an ``Arm`` with its suction cup (``actgen.sim.scene``'s URDF edit), on its own base,
with its own kinematic twin; table and parts are shared. ``Lockstep`` lets both robots move at the
same time on one clock: a physics step happens when every robot that is busy (a command in
flight, held by the task controller) has asked for it, so one robot never waits for the other's
motion to end and neither runs ahead. Every step checks robot-robot and robot-part contacts.
``RobotDevices`` is ``SimDevices`` for one robot of the world (motions, vacuum, I/O), stepping
through the lockstep.
"""

from __future__ import annotations

import math
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.multicell import MultiCell
from actgen.semantics.devices import DeviceError, OpRequest, OpResult
from actgen.sim.bullet import World
from actgen.sim.devices import SimDevices
from actgen.sim.robot import Arm, ArmBodies
from actgen.sim.scene import TCP_LINK, Scene, _add_part, _add_table, _tool_urdf, frame_of, start_poses

STEP_WAIT_S = 120.0  # a robot waiting this long for the other's step: the other side hangs


class TurnedBaseArm(Arm):
    """An arm whose base may be turned in the cell: the IK retry seed turns the home posture's
    first axis towards the target by the angle between them, measured in the cell frame (the
    one-robot cells' seed takes the first axis's zero as the cell's x axis)."""

    def _seeds(self, target: Pose, seed: np.ndarray) -> list[np.ndarray]:
        axis = self.forward(np.zeros(len(self.indices))).translation
        home = self.forward(self.home).translation
        turn = math.atan2(target.translation[1] - axis[1], target.translation[0] - axis[0]) - math.atan2(
            home[1] - axis[1], home[0] - axis[0]
        )
        towards = self.home.copy()
        towards[0] = min(max(self.home[0] + math.atan2(math.sin(turn), math.cos(turn)), self.lower[0]), self.upper[0])
        return [seed, towards, self.home]


@dataclass
class Contact:
    """Physics steps in which two bodies touched: first and last time, and how many steps."""

    first: float
    last: float
    steps: int = 1

    def to_json(self) -> dict:
        return {"first": round(self.first, 4), "last": round(self.last, 4), "steps": self.steps}


@dataclass
class TwoRobotWorld:
    cell: MultiCell
    world: World
    kinematics: World
    scenes: dict[str, Scene]  # robot name -> that robot's view of the shared world
    table: int
    parts: dict[str, int]
    robot_contacts: dict[str, Contact] = field(default_factory=dict)  # "a|b" -> contact
    part_contacts: dict[str, Contact] = field(default_factory=dict)  # "robot|part" -> contact
    table_contacts: dict[str, Contact] = field(default_factory=dict)  # robot -> contact
    _tmp: tempfile.TemporaryDirectory | None = None

    def check_contacts(self, clock: float, gripped: dict[str, str | None]) -> None:
        """Record this step's contacts; a robot touching the part its own cup holds is no contact."""
        names = sorted(self.scenes)
        for i, a in enumerate(names):
            near = self.world.contacts_of(self.scenes[a].robot_body)
            for b in names[i + 1 :]:
                if self.scenes[b].robot_body in near:
                    _note(self.robot_contacts, f"{a}|{b}", clock)
            if self.table in near:
                _note(self.table_contacts, a, clock)
            for part, body in self.parts.items():
                if part != gripped.get(a) and body in near:
                    _note(self.part_contacts, f"{a}|{part}", clock)

    def close(self) -> None:
        self.world.close()
        self.kinematics.close()
        if self._tmp is not None:
            self._tmp.cleanup()


def _note(table: dict[str, Contact], key: str, clock: float) -> None:
    seen = table.get(key)
    if seen is None:
        table[key] = Contact(clock, clock)
    else:
        seen.last, seen.steps = clock, seen.steps + 1


def build_world(cell: MultiCell, seed: int | None = None) -> TwoRobotWorld:
    """The world of a multi-robot cell: every robot with its tool, the table, the parts."""
    seed = cell.sim.seed if seed is None else seed
    tmp = tempfile.TemporaryDirectory(prefix="actgen-cell2-")
    world = World(time_step=cell.sim.time_step)
    kinematics = World(gravity=0.0)
    arms: dict[str, tuple[Arm, int, object]] = {}
    for entry in cell.robots:
        view = cell.robot_cell(entry.name)
        folder = Path(tmp.name) / entry.name
        folder.mkdir()
        urdf = _tool_urdf(view, folder)
        base = frame_of(entry.robot.base)
        body = world.load_urdf(str(urdf), base.translation, base.quaternion)
        twin = kinematics.load_urdf(str(urdf), base.translation, base.quaternion)
        joints = tuple(world.revolute_joints(body))
        tcp = world.link_index(body, TCP_LINK)
        world.set_friction(body, tcp, 1.0)
        home = entry.robot.home_joints
        if len(home) != len(joints):
            raise InputError(
                f"cell {cell.cell}: robot {entry.name}: home_joints has {len(home)} values, "
                f"the arm has {len(joints)} joints"
            )
        arm = TurnedBaseArm(
            ArmBodies(world, body, kinematics, twin, joints, tcp),
            home,
            entry.robot.max_joint_speed,
            cell.sim.ik_tolerance_m,
        )
        arms[entry.name] = (arm, body, view)
    first = cell.robot_cell(cell.robots[0].name)
    table = _add_table(world, first)
    starts = start_poses(first, seed)
    parts = {p.id: _add_part(world, p, starts[p.id]) for p in cell.parts}
    scenes = {
        name: Scene(view, world, kinematics, arm, frame_of(cell.robot(name).robot.base), table, parts, starts, body)  # type: ignore[arg-type]
        for name, (arm, body, view) in arms.items()
    }
    return TwoRobotWorld(cell, world, kinematics, scenes, table, parts, _tmp=tmp)


class Lockstep:
    """One physics clock for several robots. ``hold(name)``: the robot is busy (a command is in
    flight) and the world must not run ahead of it; ``step(name)``: it wants the next step;
    ``release(name)``: idle again. A step happens when every held robot has asked for it."""

    def __init__(self, world: TwoRobotWorld):
        self.world = world
        self.clock = 0.0
        self.cond = threading.Condition()
        self.held: set[str] = set()
        self.ready: set[str] = set()
        self.generation = 0
        self.gripped: dict[str, str | None] = {}
        self.failure: str | None = None

    def hold(self, name: str) -> None:
        with self.cond:
            self.held.add(name)

    def release(self, name: str) -> None:
        with self.cond:
            self.held.discard(name)
            self.ready.discard(name)
            self._maybe_step()

    def step(self, name: str) -> float:
        with self.cond:
            self.held.add(name)
            self.ready.add(name)
            generation = self.generation
            self._maybe_step()
            if not self.cond.wait_for(lambda: self.generation != generation or self.failure is not None, STEP_WAIT_S):
                self.failure = (
                    f"robot {name} waited {STEP_WAIT_S:g} s for a physics step (robots held: {sorted(self.held)})"
                )
            if self.failure is not None:
                raise DeviceError(self.failure)
            return self.clock

    def abort(self, why: str) -> None:
        with self.cond:
            self.failure = why
            self.cond.notify_all()

    def _maybe_step(self) -> None:
        if self.ready and self.ready >= self.held:
            self.world.world.step()
            self.clock += self.world.world.time_step
            self.world.check_contacts(self.clock, self.gripped)
            self.generation += 1
            self.ready.clear()
            self.cond.notify_all()


class RobotDevices(SimDevices):
    """``SimDevices`` for one robot of a shared world: its physics steps go through the lockstep,
    its clock is the shared one, and the lockstep knows which part its cup holds."""

    def __init__(self, name: str, scene: Scene, lockstep: Lockstep):
        super().__init__(scene)
        self.name, self.lockstep = name, lockstep

    def run(self, request: OpRequest) -> OpResult:
        self.clock = self.lockstep.clock
        result = super().run(request)
        self.lockstep.gripped[self.name] = self.grip.part if self.grip else None
        return result

    def _step(self) -> None:
        self.lockstep.gripped[self.name] = self.grip.part if self.grip else None
        self.clock = self.lockstep.step(self.name)
