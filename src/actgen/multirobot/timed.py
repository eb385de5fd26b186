"""Timed runs of a multi-robot task: makespan, critical path, and when each zone is occupied.

``simulate_task`` plays the bound task (each robot its own lane) on the executor with the
primitives' nominal durations: the makespan and the critical path across both robots come from
the executor as for any activity. Each robot step's zones (``occupancy``) turn into intervals
(from the step's start to its end), and the Gantt chart gets one row per zone beside the robot
lanes (``zone_gantt``). A pybullet run's steps (on the physics clock) draw the same way
(``run_gantt``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from actgen.diagrams.gantt import draw_gantt
from actgen.diagrams.output import save_figure
from actgen.library import Library
from actgen.multicell import MultiCell
from actgen.multirobot.bind import bind_task
from actgen.multirobot.occupancy import Occupation, occupations
from actgen.multirobot.plan import read_plan
from actgen.semantics import execute
from actgen.semantics.trace import Event, EventKind, ExecutionResult, Status

ZONE_ROW = "zone "


@dataclass(frozen=True)
class ZoneInterval:
    zone: str
    lane: str
    step: str
    start: float
    end: float

    def to_json(self) -> dict[str, Any]:
        return {
            "zone": self.zone,
            "lane": self.lane,
            "step": self.step,
            "start": round(self.start, 4),
            "end": round(self.end, 4),
        }


@dataclass
class TimedTask:
    result: ExecutionResult
    zones: list[ZoneInterval]
    lanes: list[str]

    def to_json(self) -> dict[str, Any]:
        return {
            "task": self.result.activity,
            "status": self.result.status.value,
            "makespan": round(self.result.makespan, 4),
            "critical_path": list(self.result.critical_path),
            "lanes": self.lanes,
            "zones": [z.to_json() for z in self.zones],
            "message": self.result.message,
        }


def _step_events(result: ExecutionResult) -> dict[tuple[str, ...], Event]:
    """Each call event under the task by its node-id path (``("give_bar", "present")``)."""
    calls = [e for e in result.events if e.kind is EventKind.CALL]
    by_path: dict[str, tuple[str, ...]] = {}
    found: dict[tuple[str, ...], Event] = {}
    for event in sorted(calls, key=lambda e: e.depth):
        parent = event.path.rsplit("/", 1)[0]
        ids = (event.node,) if event.depth == 0 else by_path.get(parent, ()) + (event.node,)
        if event.depth == 0 or parent in by_path:
            by_path[event.path] = ids
            found.setdefault(ids, event)
    return found


def zone_intervals(
    found: Mapping[tuple[str, ...], Occupation], spans: Mapping[tuple[str, ...], tuple[float, float]]
) -> list[ZoneInterval]:
    """Each step's swept zones over its span, and the zones a robot stands in from the end of one
    step to the start of its next (``standing after ...``)."""
    rows = [
        ZoneInterval(zone, o.step.lane, o.step.label, *spans[path])
        for path, o in found.items()
        if path in spans
        for zone in sorted(o.zones)
    ]
    timed = [(spans[path], o) for path, o in found.items() if path in spans]
    for lane in sorted({o.step.lane for _, o in timed}):
        mine = sorted(((span, o) for span, o in timed if o.step.lane == lane), key=lambda t: t[0][0])
        for ((_, end), o), ((start, _), _) in zip(mine, mine[1:]):
            rows += [ZoneInterval(z, lane, f"standing after {o.step.label}", end, start) for z in sorted(o.rests)]
    return sorted((r for r in rows if r.end > r.start), key=lambda z: (z.zone, z.start))


def simulate_task(
    library: Library, task: str, cell: MultiCell, inputs: Mapping[str, Any] | None = None, seed: int = 0
) -> TimedTask:
    """The bound task on the executor (nominal durations) with its zone occupation."""
    bound = bind_task(library, task, cell.lanes)
    result = execute(bound, task, inputs=dict(inputs or {}), seed=seed)
    found = occupations(library, read_plan(library, task, inputs), cell)
    spans = {path: (e.start, e.end) for path, e in _step_events(result).items()}
    lanes = [lane.name for lane in library.get(task).lanes]
    return TimedTask(result, zone_intervals(found, spans), lanes)


def _with_zone_rows(result: ExecutionResult, zones: Sequence[ZoneInterval]) -> ExecutionResult:
    extra = [
        Event(
            z.start,
            z.end,
            f"{ZONE_ROW}{z.zone}",
            z.step,
            z.step,
            result.activity,
            EventKind.ACTION,
            f"{z.lane}: {z.step}",
        )
        for z in zones
    ]
    return replace(result, events=[*result.events, *extra])  # critical_events index the original events: unchanged


def zone_gantt(timed: TimedTask, path: str | os.PathLike, title: str | None = None) -> Path:
    """The Gantt chart: the robot lanes (and the task controller's), then one row per zone."""
    zones = sorted({z.zone for z in timed.zones})
    figure = draw_gantt(
        _with_zone_rows(timed.result, timed.zones), [*timed.lanes, *(ZONE_ROW + z for z in zones)], title
    )
    return save_figure(figure, path)


def run_gantt(report: Mapping[str, Any], library: Library, cell: MultiCell, path: str | os.PathLike) -> Path:
    """A pybullet run's Gantt chart on the physics clock: one bar per robot step, the zone rows."""
    task = str(report["task"])
    events = [
        Event(row["start"], row["end"], row["lane"], row["step"], row["step"], task, EventKind.ACTION, row["step"])
        for row in report["steps"]
    ]
    result = ExecutionResult(
        task,
        Status.COMPLETED if report["status"] == "completed" else Status.FAILED,
        float(report["makespan_s"]),
        events,
    )
    found = occupations(library, read_plan(library, task), cell)
    spans = {tuple(row["step"].split("/")): (row["start"], row["end"]) for row in report["steps"]}
    timed = TimedTask(result, zone_intervals(found, spans), sorted({r["lane"] for r in report["steps"]}))
    title = f"{task} in {cell.cell}: {report['status']}, makespan {report['makespan_s']:.2f} s (physics clock)"
    return zone_gantt(timed, path, title)
