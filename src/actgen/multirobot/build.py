"""Write a multi-robot assembly task: each robot's skill sequence, the handover, the interlocks.

``assembly_task(cell, jobs)`` turns a job list per robot lane (move a part; give or take a part
at the handover) into a task activity (a YAML-ready mapping): poses from the cell's parts (each
in the robot's base frame), one branch per robot lane, and for every zone that more than one robot
enters a **request / grant / release** interlock: before the robot's first step in the zone its
lane sends ``<zone>_request_<lane>`` and accepts ``<zone>_grant_<lane>``; after its last step it
sends ``<zone>_release_<lane>``; the zone's arbiter branch (task controller lane) grants the zone
in one fixed order (the order the robots would reach it). ``interlock=False`` leaves the
interlocks out: the variant the zone check must refuse. The zones each step enters are derived by
``actgen.multirobot.occupancy`` from the same poses (one truth).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from actgen.errors import InputError
from actgen.geometry import Pose
from actgen.library import Library
from actgen.model.elements import Layer
from actgen.multicell import MultiCell, RobotEntry
from actgen.multirobot.interlock import add_interlocks

LIFT_M = 0.05  # approach and depart this far above a grip or place pose
TOOL_DOWN = (0.0, 1.0, 0.0, 0.0)  # in each robot's base frame
HANDOVER_RISE_M = 0.095  # the giver and the taker leave the handover pose this far up ...
HANDOVER_AWAY_M = 0.12  # ... then this far towards their own side
RETREAT_BACK_M = 0.1  # a place departs this far back towards the robot's base ...
RETREAT_UP_M = 0.1  # ... and this far up: above the fixture zones
APPROACH_BACK_M = 0.06  # a place approaches from this far back towards its robot (not over the other's side)
TAKER_GAP_M = 0.002  # the taker does not press on a part the giver holds
CONTROLLER_LANE = "task_controller"


@dataclass(frozen=True)
class Job:
    """``move``: pick ``part`` at its start, place it at its target. ``give``: pick it, hand it
    over at ``hold`` (the part centre, cell frame). ``take``: take it at the handover, place it.
    A place approaches from the robot's own side, unless ``from_above`` (straight down)."""

    kind: str
    part: str
    hold: tuple[float, float, float] = (0.0, -0.05, 0.2)
    from_above: bool = False


def _pose(robot: RobotEntry, world: Sequence[float]) -> dict:
    """A tool-down pose at the cell-frame point ``world``, in the robot's base frame."""
    base = Pose.coerce({"position": list(robot.robot.base.position), "quaternion": list(robot.robot.base.quaternion)})
    local = base.inverse().apply(np.asarray(world, dtype=float))
    return {"position": [round(float(v), 5) + 0.0 for v in np.ravel(local)], "quaternion": list(TOOL_DOWN)}


def _up(point: Sequence[float], dz: float = LIFT_M) -> list[float]:
    return [float(point[0]), float(point[1]), float(point[2]) + dz]


class _Writer:
    def __init__(self, cell: MultiCell):
        self.cell = cell
        self.parameters: list[dict] = []
        self.branches: dict[str, list[dict]] = {}

    def parameter(self, name: str, value: Any, kind: str = "Pose") -> str:
        self.parameters.append({"name": name, "type": kind, "unit": "m", "default": value})
        return f"${name}"

    def grip_offset(self, part: str, lane: str) -> float:
        """Grip a long part off-centre, at the end nearer the robot (the other end is the other robot's)."""
        spec = self.cell.part(part)
        reach = max(spec.size[0] / 2 - 0.02, 0.0) if spec.size[0] >= 0.12 else 0.0
        base_x = self.cell.lanes[lane].robot.base.position[0]
        return -reach if base_x < spec.start.position[0] else reach

    def point(self, part: str, where: str, offset: float, centre: Sequence[float] | None = None) -> list[float]:
        spec = self.cell.part(part)
        frame = spec.start if where == "start" else spec.target
        if frame is None and centre is None:
            raise InputError(f"cell {self.cell.cell}: part {part} has no {where} pose")
        x, y, z = centre if centre is not None else frame.position  # type: ignore[union-attr]
        return [x + offset, y, z + spec.size[2] / 2]

    def call(self, lane: str, node: str, behavior: str, args: Mapping[str, str]) -> None:
        self.branches.setdefault(lane, []).append(
            {"id": node, "kind": "call", "lane": lane, "behavior": behavior, "args": dict(args)}
        )

    def pick_place(self, lane: str, part: str, kind: str, offset: float, where: str, above: bool = False) -> None:
        """A pick (approach above, grip, depart above) or a place, whose depart retreats up and
        back towards the robot's own side, out of the fixture zones, before the zone is released."""
        robot = self.cell.lanes[lane]
        point = self.point(part, where, offset)
        depart = _up(point) if kind == "grip" else self.retreat(lane, point)
        approach = _up(point) if kind == "grip" or above else self.retreat(lane, point, APPROACH_BACK_M, LIFT_M)
        names = {
            role: self.parameter(f"{part}_{kind}_{role}", _pose(robot, p))
            for role, p in (("approach", approach), (kind, point), ("depart", depart))
        }
        args = {
            "approach": names["approach"],
            "grip" if kind == "grip" else "place": names[kind],
            "depart": names["depart"],
        }
        self.call(lane, f"{'pick' if kind == 'grip' else 'place'}_{part}", "pick" if kind == "grip" else "place", args)

    def retreat(
        self, lane: str, point: Sequence[float], back: float = RETREAT_BACK_M, up: float = RETREAT_UP_M
    ) -> list[float]:
        """``point`` moved ``back`` towards the robot's own side and ``up``."""
        side = -1.0 if self.cell.lanes[lane].robot.base.position[0] < point[0] else 1.0
        return [point[0] + side * back, point[1], point[2] + up]

    def handover(self, lane: str, job: Job, give: bool) -> None:
        robot = self.cell.lanes[lane]
        offset = self.grip_offset(job.part, lane)
        hold = self.point(job.part, "start", offset, centre=job.hold)
        if not give:  # the taker's cup stops just above the held part (it grips within grip_distance)
            hold = _up(hold, TAKER_GAP_M)
        side = -1.0 if offset < 0 else 1.0
        away = [_up(hold, HANDOVER_RISE_M), [hold[0] + side * HANDOVER_AWAY_M, hold[1], hold[2] + HANDOVER_RISE_M]]
        role = "give" if give else "take"
        approach = self.parameter(f"{job.part}_{role}_approach", _pose(robot, _up(hold, 0.05)))
        at = self.parameter(f"{job.part}_{role}_{'hold' if give else 'grip'}", _pose(robot, hold))
        depart = self.parameter(f"{job.part}_{role}_depart", [_pose(robot, p) for p in away], "PoseList")
        args = {"approach": approach, "hold" if give else "grip": at, "depart": depart}
        self.call(lane, f"{role}_{job.part}", "give_part" if give else "take_part", args)


def _jobs(writer: _Writer, jobs: Mapping[str, Sequence[Job]]) -> None:
    for lane, sequence in jobs.items():
        if lane not in writer.cell.lanes:
            raise InputError(
                f"cell {writer.cell.cell}: no robot on lane {lane!r} (robot lanes: {', '.join(writer.cell.lanes)})"
            )
        for job in sequence:
            if job.kind == "move":
                writer.pick_place(lane, job.part, "grip", 0.0, "start")
                writer.pick_place(lane, job.part, "place", 0.0, "target", job.from_above)
            elif job.kind == "give":
                writer.pick_place(lane, job.part, "grip", writer.grip_offset(job.part, lane), "start")
                writer.handover(lane, job, give=True)
            elif job.kind == "take":
                writer.handover(lane, job, give=False)
                writer.pick_place(lane, job.part, "place", writer.grip_offset(job.part, lane), "target", job.from_above)
            else:
                raise InputError(f"unknown job kind {job.kind!r} (move, give, take)")


def _activity(name: str, doc: str, writer: _Writer, arbiters: Mapping[str, list[dict]]) -> dict:
    """The task mapping: initial, a fork into one branch per chain, a join, a final (one chain: no fork)."""
    lanes = [CONTROLLER_LANE, *writer.branches]
    chains = [*writer.branches.values(), *arbiters.values()]
    nodes: list[dict] = [{"id": "start", "kind": "initial", "lane": CONTROLLER_LANE}]
    if len(chains) == 1:
        nodes += [*chains[0], {"id": "done", "kind": "final", "lane": CONTROLLER_LANE}]
        flow = [["start", *(n["id"] for n in chains[0]), "done"]]
    else:
        nodes.append({"id": "split", "kind": "fork", "lane": CONTROLLER_LANE})
        flow = [["start", "split"]]
        for chain in chains:
            nodes.extend(chain)
            flow.append(["split", *(n["id"] for n in chain), "meet"])
        nodes += [
            {"id": "meet", "kind": "join", "lane": CONTROLLER_LANE},
            {"id": "done", "kind": "final", "lane": CONTROLLER_LANE},
        ]
        flow.append(["meet", "done"])
    return {
        "activity": name,
        "layer": Layer.TASK.value,
        "doc": doc,
        "parameters": writer.parameters,
        "lanes": lanes,
        "nodes": nodes,
        "flow": flow,
    }


def assembly_task(
    cell: MultiCell,
    library: Library,
    jobs: Mapping[str, Sequence[Job]],
    name: str,
    doc: str = "",
    interlock: bool = True,
) -> dict:
    """The task activity (a mapping, as its YAML file holds it) for ``jobs`` in ``cell``."""
    writer = _Writer(cell)
    _jobs(writer, jobs)
    arbiters: dict[str, list[dict]] = {}
    if interlock:
        draft = _activity(name, doc, writer, {})
        arbiters = add_interlocks(cell, library, draft, writer.branches)
    return _activity(name, doc or f"{name}: {len(writer.parameters)} poses", writer, arbiters)
