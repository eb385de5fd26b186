"""The robot cell file (``activity_models/cells/*.yaml``): devices, parts, frames and deployment.

One file describes a cell for every consumer: the code generator reads ``deployment`` (which lane
runs on which controller), the simulator reads the rest. It is plain data (no pybullet here).
Poses are ``{position: [x, y, z], quaternion: [w, x, y, z]}`` in metres, in the world frame unless
a field says otherwise.
"""

from __future__ import annotations

import re
from enum import Enum
from pathlib import Path

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    ValidationInfo,
    field_validator,
    model_validator,
)

from actgen.cell_defaults import DEFAULT_LIMITS as _LIMITS
from actgen.errors import Diagnostic, InputError, ModelError, SourceLocation
from actgen.linktoken import token_groups
from actgen.loaders.documents import read_yaml_mapping, validation_diagnostics
from actgen.loaders.yaml_tree import plain

# A cell is a room, not a planet: every coordinate and size is bounded, so 1e308 never reaches
# pybullet or the code generator (where it overflowed or hung).
MAX_COORD_M = 1000.0
MAX_SIZE_M = 10.0
MAX_JOINT_RAD = 4 * 3.141592653589793

# The digital I/O numbers each robot language accepts (its controller's standard I/O range).
# KRL: $OUT[1..4096] / $IN[1..4096] (KSS 8); URScript: standard digital out/in 0..7; RAPID: the
# number names the EIO signal DO_n / DI_n, kept to 0..65535 so the name stays a short identifier.
IO_RANGES: dict[str, tuple[int, int]] = {"krl": (1, 4096), "urscript": (0, 7), "rapid": (0, 65535)}
IO_ANY = (0, 65535)

Coord = Field(ge=-MAX_COORD_M, le=MAX_COORD_M)


class _Strict(BaseModel):
    # allow_inf_nan=False: NaN and Inf in any float field are refused with their line (a NaN joint
    # angle used to hang pybullet's IK in C code, where Ctrl-C cannot reach it).
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


def _bounded(values: tuple[float, ...], limit: float, what: str) -> tuple[float, ...]:
    for value in values:
        if not -limit <= value <= limit:
            raise ValueError(f"{what} {value!r} is outside +-{limit:g}")
    return values


def _positive_size(values: tuple[float, ...]) -> tuple[float, ...]:
    for value in values:
        if not 0 < value <= MAX_SIZE_M:
            raise ValueError(f"every size must be in (0, {MAX_SIZE_M:g}] m, got {value!r}")
    return values


class PoseSpec(_Strict):
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @field_validator("position")
    @classmethod
    def _position(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        return _bounded(value, MAX_COORD_M, "coordinate (m)")  # type: ignore[return-value]

    @field_validator("quaternion")
    @classmethod
    def _quaternion(cls, value: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        _bounded(value, 1e3, "quaternion component")
        if sum(v * v for v in value) < 1e-12:
            raise ValueError("a quaternion must not be zero (w, x, y, z; [1, 0, 0, 0] is no turn)")
        return value


IDENTITY = PoseSpec(position=(0.0, 0.0, 0.0))


class ControllerKind(str, Enum):
    PYTHON = "python"
    KRL = "krl"
    URSCRIPT = "urscript"
    RAPID = "rapid"


class LaneDeployment(_Strict):
    """Where one swimlane runs: a robot controller language, or Python on the PC."""

    controller: ControllerKind = ControllerKind.PYTHON
    host: str = "127.0.0.1"
    port: int = Field(default=0, ge=0, le=65535)
    program: str | None = None
    token: str | None = Field(default=None, description="pre-shared robot-link token (docs/security.md)")

    @field_validator("token")
    @classmethod
    def _token(cls, value: str | None) -> str | None:
        token_groups(value)  # TokenError is a ValueError: reported with the line
        return value

    pc_address: str | None = Field(
        default=None, description="the PC as the robot reaches it (default: host, where the PC listens)"
    )
    eki_flags: tuple[int, int, int] = Field(
        default=(1, 2, 3), description="KRL $FLAG numbers: header arrived, data arrived, channel alive"
    )
    timers: tuple[int, int] = Field(
        default=(1, 2), description="KRL $TIMER numbers: frame timeouts, wait_input timeouts"
    )
    interrupt: int = Field(default=20, ge=1, le=128, description="KRL interrupt number of the link-loss interrupt")
    tool_number: int | None = Field(default=None, description="KRL: TOOL_DATA[n] (1..16) holds the cell's TCP")
    base_number: int | None = Field(default=None, description="KRL: BASE_DATA[n] (1..32) is the targets' frame")
    tool_name: str | None = Field(default=None, description="RAPID: the controller's tooldata holding the cell's TCP")
    wobj_name: str | None = Field(default=None, description="RAPID: the controller's wobjdata the targets are in")

    @model_validator(mode="after")
    def _distinct_resources(self) -> LaneDeployment:
        if len(set(self.eki_flags)) != 3 or not all(1 <= f <= 1024 for f in self.eki_flags):
            raise ValueError(f"eki_flags {list(self.eki_flags)} must be three different $FLAG numbers in 1..1024")
        if len(set(self.timers)) != 2 or not all(1 <= n <= 64 for n in self.timers):
            raise ValueError(f"timers {list(self.timers)} must be two different $TIMER numbers in 1..64")
        problems = controller_frame_errors(self)
        if problems:
            raise ValueError("; ".join(problems))
        return self


# The controller's numbered tools and bases (KUKA KSS 8.x: $config.dat declares TOOL_DATA[16],
# BASE_DATA[32], LOAD_DATA[16]); RAPID data and UR TCP names are identifiers (RAPID: a letter, then
# letters, digits or _, at most 32 characters).
KRL_TOOLS, KRL_BASES = (1, 16), (1, 32)
FRAME_NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,31}")
# URScript has none: a script cannot select an installation TCP by name, it sets the TCP as data
# (set_tcp), as UR's own external-control script does.
FRAME_FIELDS = {"krl": ("tool_number", "base_number"), "rapid": ("tool_name", "wobj_name")}


def controller_frame_errors(lane: LaneDeployment) -> list[str]:
    """What a lane's tool/base selection gets wrong for its controller (range, name, language)."""
    language = lane.controller.value
    given = [f for f in ("tool_number", "base_number", "tool_name", "wobj_name") if getattr(lane, f) is not None]
    allowed = FRAME_FIELDS.get(language, ())
    errors = [
        f"{f} is not a {language} setting (a {language} lane takes {', '.join(allowed) or 'none of them'})"
        for f in given
        if f not in allowed
    ]
    for field, (low, high), what in (("tool_number", KRL_TOOLS, "TOOL_DATA"), ("base_number", KRL_BASES, "BASE_DATA")):
        value = getattr(lane, field)
        if value is not None and field in allowed and not low <= value <= high:
            errors.append(f"{field} {value}: KRL has {what}[{low}..{high}]")
    for field in ("tool_name", "wobj_name"):
        value = getattr(lane, field)
        if value is not None and field in allowed and not FRAME_NAME_RE.fullmatch(value):
            errors.append(f"{field} {value[:40]!r}: a letter, then letters, digits or _, at most 32 characters")
    return errors


class RobotSpec(_Strict):
    """The arm: a URDF (relative paths resolve in ``pybullet_data``), its base and flange."""

    urdf: str = "kuka_iiwa/model.urdf"
    base: PoseSpec = IDENTITY
    home_joints: tuple[float, ...] = ()
    end_effector_link: int | None = None
    flange_link: str = "lbr_iiwa_link_7"
    max_joint_speed: float = Field(default=1.5, gt=0, le=100, description="rad/s at speed 1.0")

    @field_validator("home_joints")
    @classmethod
    def _joints(cls, value: tuple[float, ...]) -> tuple[float, ...]:
        return _bounded(value, MAX_JOINT_RAD, "joint angle (rad)")


class ToolSpec(_Strict):
    kind: str = "suction"
    tcp: PoseSpec = IDENTITY
    mass: float = Field(default=0.0, ge=0, le=100, description="kg, the tool as mounted: the robot's load data")
    cup_radius: float = Field(default=0.015, gt=0, le=1)
    length: float = Field(default=0.08, gt=0, le=MAX_SIZE_M)
    grip_distance: float = Field(default=0.004, gt=0, le=0.1)


class IoSpec(_Strict):
    outputs: dict[str, int] = Field(default_factory=lambda: {"vacuum": 1})
    inputs: dict[str, int] = Field(default_factory=lambda: {"vacuum_ok": 1})

    @field_validator("outputs", "inputs")
    @classmethod
    def _numbers(cls, value: dict[str, int]) -> dict[str, int]:
        low, high = IO_ANY
        for name, number in value.items():
            if not low <= number <= high:
                raise ValueError(f"I/O {name!r}: number {number} is outside {low}..{high}")
        return value


def io_range_errors(io: IoSpec, language: str) -> list[str]:
    """The I/O numbers that ``language``'s controller has no such signal for (IO_RANGES)."""
    if language not in IO_RANGES:
        return []
    low, high = IO_RANGES[language]
    return [
        f"io.{kind}.{name}: {language} has no digital {kind[:-1]} {number} (its range is {low}..{high})"
        for kind, table in (("outputs", io.outputs), ("inputs", io.inputs))
        for name, number in sorted(table.items())
        if not low <= number <= high
    ]


class ToleranceSpec(_Strict):
    """How far a placed part may end from its target and still count as placed (``actgen run``
    fails beyond it); the cell's value is the default, a recipe may set it per part."""

    position_mm: float = Field(
        default=2.0, gt=0, le=1000, description="largest distance of the part's centre from its target, mm"
    )
    orientation_deg: float = Field(
        default=2.0, gt=0, le=180, description="largest turn from the target orientation, degrees"
    )


class PartSpec(_Strict):
    id: str
    shape: str = "box"
    size: tuple[float, float, float]
    mass: float = Field(gt=0, le=10_000)
    start: PoseSpec
    target: PoseSpec | None = None
    color: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)
    fixed: bool = False
    jitter: bool = True

    @field_validator("size")
    @classmethod
    def _size(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        return _positive_size(value)  # type: ignore[return-value]


class TableSpec(_Strict):
    """A static box whose top face is at ``top`` (its centre point)."""

    size: tuple[float, float, float] = (0.8, 1.2, 0.05)
    top: tuple[float, float, float] = (0.6, 0.0, 0.0)
    color: tuple[float, float, float, float] = (0.75, 0.75, 0.7, 1.0)

    @field_validator("size")
    @classmethod
    def _size(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        return _positive_size(value)  # type: ignore[return-value]

    @field_validator("top")
    @classmethod
    def _top(cls, value: tuple[float, float, float]) -> tuple[float, float, float]:
        return _bounded(value, MAX_COORD_M, "coordinate (m)")  # type: ignore[return-value]


class SimSpec(_Strict):
    """Simulator settings: step, seeded randomisation of part start poses, motion tolerances."""

    seed: int = Field(default=0, ge=0, lt=2**32)
    time_step: float = Field(default=1.0 / 240.0, ge=1e-4, le=0.05)
    start_jitter_m: float = Field(default=0.02, ge=0, le=0.2)
    start_jitter_deg: float = Field(default=25.0, ge=0, le=180)
    lin_step_m: float = Field(default=0.01, gt=0, le=0.1)
    ik_tolerance_m: float = Field(default=1e-5, gt=0)
    settle_seconds: float = Field(default=0.3, ge=0, le=60)


class CameraSpec(_Strict):
    width: int = Field(default=320, gt=0, le=4096)
    height: int = Field(default=240, gt=0, le=4096)
    fov_deg: float = Field(default=60.0, gt=0, lt=180)
    near: float = Field(default=0.05, gt=0, le=MAX_COORD_M)
    far: float = Field(default=3.0, gt=0, le=MAX_COORD_M)
    pose: PoseSpec = IDENTITY

    @model_validator(mode="after")
    def _clip(self) -> CameraSpec:
        if not self.near < self.far:
            raise ValueError(f"camera near ({self.near:g} m) must be less than far ({self.far:g} m)")
        return self


class LimitsSpec(_Strict):
    """What the robot side accepts in a command (docs/codegen.md, "Value ranges"); the defaults
    are a KUKA LBR iiwa 14's (``actgen.cell_defaults``, what a command without a cell uses),
    conservative for a collaborative cell. Workspace: robot base frame."""

    ptp_speed: float = Field(default=_LIMITS.ptp_speed, gt=0, le=1, description="largest move_ptp speed (fraction)")
    tcp_speed: float = Field(
        default=_LIMITS.tcp_speed, gt=0, le=10, description="largest move_lin/follow_path speed, m/s"
    )
    dwell_s: float = Field(default=_LIMITS.dwell_s, ge=0, le=3600, description="longest dwell, s")
    timeout_s: float = Field(default=_LIMITS.timeout_s, ge=0, le=3600, description="longest wait_input timeout, s")
    workspace_min: tuple[float, float, float] = _LIMITS.workspace_min
    workspace_max: tuple[float, float, float] = _LIMITS.workspace_max

    @model_validator(mode="after")
    def _box(self) -> LimitsSpec:
        _bounded(self.workspace_min + self.workspace_max, MAX_COORD_M, "workspace coordinate (m)")
        inverted = [axis for axis, lo, hi in zip("xyz", self.workspace_min, self.workspace_max) if not lo < hi]
        if inverted:
            raise ValueError(f"workspace_min must be below workspace_max on every axis (not on {', '.join(inverted)})")
        return self


class Cell(_Strict):
    cell: str
    doc: str = ""
    limits: LimitsSpec = LimitsSpec()
    tolerance: ToleranceSpec = ToleranceSpec()
    deployment: dict[str, LaneDeployment] = Field(default_factory=dict)
    robot: RobotSpec = RobotSpec()
    tool: ToolSpec = ToolSpec()
    io: IoSpec = IoSpec()
    table: TableSpec = TableSpec()
    parts: tuple[PartSpec, ...] = ()
    camera: CameraSpec = CameraSpec()
    frames: dict[str, PoseSpec] = Field(default_factory=dict)
    sim: SimSpec = SimSpec()
    _source: Path | None = PrivateAttr(default=None)

    @property
    def source(self) -> Path | None:
        """The file this cell was read from (None for a cell built in code)."""
        return self._source

    @field_validator("io")
    @classmethod
    def _io_in_range(cls, value: IoSpec, info: ValidationInfo) -> IoSpec:
        for deployment in (info.data.get("deployment") or {}).values():
            errors = io_range_errors(value, deployment.controller.value)
            if errors:
                raise ValueError("; ".join(errors))
        return value

    @field_validator("parts")
    @classmethod
    def _unique_ids(cls, value: tuple[PartSpec, ...]) -> tuple[PartSpec, ...]:
        ids = [spec.id for spec in value]
        twice = sorted({i for i in ids if ids.count(i) > 1})
        if twice:
            raise ValueError(f"part id(s) {', '.join(map(repr, twice))} appear more than once; ids must be unique")
        return value

    def lane(self, name: str) -> LaneDeployment:
        return self.deployment.get(name, LaneDeployment())

    def part(self, part_id: str) -> PartSpec:
        for spec in self.parts:
            if spec.id == part_id:
                return spec
        known = ", ".join(p.id for p in self.parts) or "none"
        raise InputError(f"cell {self.cell}: no part {part_id!r} (known: {known})")


def load_cell(path: str | Path) -> Cell:
    """Read and validate a cell file; every problem is reported with its line. This is the one
    parser of cell files: a run parses its cell once and passes the ``Cell`` around (its
    ``source`` is the file, for a cell process that parses it once in its own process)."""
    tree = read_yaml_mapping(path, "cell file")
    if "robots" in tree and "robot" not in tree:
        raise ModelError([_multi_robot_cell(str(path), tree.line_of("robots"))])
    try:
        cell = Cell.model_validate(plain(tree))
    except ValidationError as exc:
        raise ModelError(validation_diagnostics(str(path), tree, exc)) from None
    cell._source = Path(path)
    return cell


def _multi_robot_cell(path: str, line: int) -> Diagnostic:
    """A two-robot cell given where one robot is expected: say which command reads it."""
    return Diagnostic(
        "multi-robot-cell",
        "this cell declares several robots (key 'robots'); a one-robot command cannot run it",
        SourceLocation(path, line or None),
        element="robots",
        hint="run, verify and simulate it with `actgen multirobot run|verify|simulate` (docs/multirobot.md)",
    )


def as_cell(cell: Cell | str | Path) -> Cell:
    """A ``Cell`` as given, or the cell file at that path parsed (for callers holding a path)."""
    return cell if isinstance(cell, Cell) else load_cell(cell)
