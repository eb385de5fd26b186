"""A cell with several robots on one table and the workspace zones they share.

The single-robot cell file (``actgen.cell``) has one ``robot``, ``tool``, ``io``, ``limits`` and a
``deployment`` per lane. A multi-robot cell file lists ``robots`` instead: each robot has a name,
the task lane it is bound to, its controller language and link, and the sections a one-robot cell
has. ``zones`` are axis-aligned boxes in the cell (world) frame that robots must not share; each
is a mutual-exclusion resource for the zone check (``actgen.verify.zones``). Everything else
(table, parts, camera, frames, sim, tolerance) is the one-robot cell's, checked the same way.

``robot_cell(name)`` gives one robot's view as an ordinary ``Cell`` (its deployment on the lane
``robot``, the role lane the shipped skills use), so code generation, the robot-code interpreter
bridge and the scene builder take it unchanged.
"""

from __future__ import annotations

from pathlib import Path

from pydantic import Field, ValidationError, field_validator, model_validator

from actgen.cell import (
    MAX_COORD_M,
    CameraSpec,
    Cell,
    ControllerKind,
    IoSpec,
    LaneDeployment,
    LimitsSpec,
    PartSpec,
    PoseSpec,
    RobotSpec,
    SimSpec,
    TableSpec,
    ToleranceSpec,
    ToolSpec,
    _bounded,
    _Strict,
    io_range_errors,
)
from actgen.errors import InputError, ModelError
from actgen.loaders.documents import read_yaml_mapping, validation_diagnostics
from actgen.loaders.yaml_tree import plain

ROLE_LANE = "robot"  # the lane the shipped skills and primitives run on; a robot's lane plays it
ROBOT_LANGUAGES = (ControllerKind.KRL, ControllerKind.URSCRIPT, ControllerKind.RAPID)


class RobotEntry(_Strict):
    """One robot of the cell: its name, the task lane bound to it, its controller and hardware."""

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
    lane: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
    controller: ControllerKind
    host: str = "127.0.0.1"
    port: int = Field(default=0, ge=0, le=65535)
    token: str | None = None
    robot: RobotSpec
    tool: ToolSpec = ToolSpec()
    io: IoSpec = IoSpec()
    limits: LimitsSpec = LimitsSpec()
    zone_margin_m: float = Field(
        default=0.01, ge=0, le=0.5, description="added to every link capsule's radius in the zone occupation"
    )

    @model_validator(mode="after")
    def _language(self) -> RobotEntry:
        if self.controller not in ROBOT_LANGUAGES:
            raise ValueError(
                f"robot {self.name}: controller must be a robot language "
                f"({', '.join(c.value for c in ROBOT_LANGUAGES)}), not {self.controller.value}"
            )
        errors = io_range_errors(self.io, self.controller.value)
        if errors:
            raise ValueError(f"robot {self.name}: " + "; ".join(errors))
        return self


class ZoneSpec(_Strict):
    """A box in the cell frame that at most one robot may occupy at a time, except the skill pairs
    in ``together`` (a handover: both robots are in the zone at once by design, synchronised)."""

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,31}$")
    min: tuple[float, float, float]
    max: tuple[float, float, float]
    skills: tuple[str, ...] = Field(default=(), description="skills declared to occupy the zone whatever their poses")
    together: tuple[tuple[str, str], ...] = Field(default=(), description="skill pairs allowed inside at once")
    doc: str = ""

    @model_validator(mode="after")
    def _box(self) -> ZoneSpec:
        _bounded(self.min + self.max, MAX_COORD_M, "zone coordinate (m)")
        flat = [axis for axis, lo, hi in zip("xyz", self.min, self.max, strict=False) if not lo < hi]
        if flat:
            raise ValueError(f"zone {self.name}: min must be below max on every axis (not on {', '.join(flat)})")
        return self

    def contains(self, point: tuple[float, float, float] | list[float]) -> bool:
        return all(lo <= v <= hi for v, lo, hi in zip(point, self.min, self.max, strict=False))


class MultiCell(_Strict):
    cell: str
    doc: str = ""
    robots: tuple[RobotEntry, ...] = Field(min_length=1)
    pc_lanes: tuple[str, ...] = Field(default=("task_controller", "vision"), description="lanes that run on the PC")
    zones: tuple[ZoneSpec, ...] = ()
    tolerance: ToleranceSpec = ToleranceSpec()
    table: TableSpec = TableSpec()
    parts: tuple[PartSpec, ...] = ()
    camera: CameraSpec = CameraSpec()
    frames: dict[str, PoseSpec] = Field(default_factory=dict)
    sim: SimSpec = SimSpec()

    @field_validator("robots")
    @classmethod
    def _robots(cls, value: tuple[RobotEntry, ...]) -> tuple[RobotEntry, ...]:
        for what in ("name", "lane"):
            seen = [getattr(r, what) for r in value]
            twice = sorted({n for n in seen if seen.count(n) > 1})
            if twice:
                raise ValueError(
                    f"robot {what}(s) {', '.join(map(repr, twice))} appear more than once; each must be unique"
                )
        ports = [r.port for r in value if r.port]
        if len(ports) != len(set(ports)):
            raise ValueError(f"robot ports {ports} must differ (each robot has its own link)")
        return value

    @model_validator(mode="after")
    def _references(self) -> MultiCell:
        lanes = {r.lane for r in self.robots}
        both = sorted(lanes & set(self.pc_lanes))
        if both:
            raise ValueError(f"lane(s) {', '.join(both)} are bound to a robot and listed as PC lanes")
        names = [z.name for z in self.zones]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"zone name(s) {', '.join(map(repr, twice))} appear more than once")
        ids = [p.id for p in self.parts]
        twice = sorted({i for i in ids if ids.count(i) > 1})
        if twice:
            raise ValueError(f"part id(s) {', '.join(map(repr, twice))} appear more than once; ids must be unique")
        return self

    # -- lookups -------------------------------------------------------------------------------
    def robot(self, name: str) -> RobotEntry:
        for entry in self.robots:
            if entry.name == name:
                return entry
        raise InputError(f"cell {self.cell}: no robot {name!r} (known: {', '.join(r.name for r in self.robots)})")

    def robot_of_lane(self, lane: str) -> RobotEntry | None:
        return next((r for r in self.robots if r.lane == lane), None)

    @property
    def lanes(self) -> dict[str, RobotEntry]:
        return {r.lane: r for r in self.robots}

    def part(self, part_id: str) -> PartSpec:
        for spec in self.parts:
            if spec.id == part_id:
                return spec
        raise InputError(
            f"cell {self.cell}: no part {part_id!r} (known: {', '.join(p.id for p in self.parts) or 'none'})"
        )

    def zone(self, name: str) -> ZoneSpec:
        for zone in self.zones:
            if zone.name == name:
                return zone
        raise InputError(
            f"cell {self.cell}: no zone {name!r} (known: {', '.join(z.name for z in self.zones) or 'none'})"
        )

    def robot_cell(self, name: str) -> Cell:
        """One robot's view as a one-robot ``Cell``: its deployment on the role lane ``robot``."""
        entry = self.robot(name)
        deployment = {lane: LaneDeployment() for lane in self.pc_lanes}
        deployment[ROLE_LANE] = LaneDeployment(
            controller=entry.controller, host=entry.host, port=entry.port, token=entry.token
        )
        return Cell(
            cell=f"{self.cell}.{entry.name}",
            doc=self.doc,
            limits=entry.limits,
            tolerance=self.tolerance,
            deployment=deployment,
            robot=entry.robot,
            tool=entry.tool,
            io=entry.io,
            table=self.table,
            parts=self.parts,
            camera=self.camera,
            frames=self.frames,
            sim=self.sim,
        )


def is_multi_cell(path: str | Path) -> bool:
    """True when the cell file lists ``robots`` (a multi-robot cell), read the safe way."""
    return "robots" in read_yaml_mapping(path, "cell file")


def load_multi_cell(path: str | Path) -> MultiCell:
    """Read and validate a multi-robot cell file; every problem is reported with its line."""
    tree = read_yaml_mapping(path, "cell file")
    if "robots" not in tree:
        raise InputError(
            f"{path}: not a multi-robot cell (it has no 'robots' list; one-robot cells are read by actgen.cell)"
        )
    try:
        return MultiCell.model_validate(plain(tree))
    except ValidationError as exc:
        raise ModelError(validation_diagnostics(str(path), tree, exc)) from None
