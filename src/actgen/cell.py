"""The robot cell file (``activity_models/cells/*.yaml``): devices, parts, frames and deployment.

One file describes a cell for every consumer: the code generator reads ``deployment`` (which lane
runs on which controller), the simulator reads the rest. It is plain data (no pybullet here).
Poses are ``{position: [x, y, z], quaternion: [w, x, y, z]}`` in metres, in the world frame unless
a field says otherwise.
"""

from __future__ import annotations

from enum import Enum
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from actgen.errors import InputError, ModelError
from actgen.loaders.documents import plain, read_yaml_mapping, validation_diagnostics


class _Strict(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class PoseSpec(_Strict):
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)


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
    # robot lanes: the shared controller resources the generated program uses (docs/codegen.md)
    pc_address: str | None = Field(default=None, description="the PC as the robot reaches it (default: host, where the PC listens)")
    eki_flags: tuple[int, int, int] = Field(default=(1, 2, 3), description="KRL $FLAG numbers: header arrived, data arrived, channel alive")
    timers: tuple[int, int] = Field(default=(1, 2), description="KRL $TIMER numbers: frame timeouts, wait_input timeouts")
    interrupt: int = Field(default=20, ge=1, le=128, description="KRL interrupt number of the link-loss interrupt")

    @model_validator(mode="after")
    def _distinct_resources(self) -> "LaneDeployment":
        if len(set(self.eki_flags)) != 3 or not all(1 <= f <= 1024 for f in self.eki_flags):
            raise ValueError(f"eki_flags {list(self.eki_flags)} must be three different $FLAG numbers in 1..1024")
        if len(set(self.timers)) != 2 or not all(1 <= n <= 64 for n in self.timers):
            raise ValueError(f"timers {list(self.timers)} must be two different $TIMER numbers in 1..64")
        return self


class RobotSpec(_Strict):
    """The arm: a URDF (relative paths resolve in ``pybullet_data``), its base and flange."""

    urdf: str = "kuka_iiwa/model.urdf"
    base: PoseSpec = IDENTITY
    home_joints: tuple[float, ...] = ()
    end_effector_link: int | None = None
    flange_link: str = "lbr_iiwa_link_7"
    max_joint_speed: float = Field(default=1.5, gt=0, description="rad/s at speed 1.0")


class ToolSpec(_Strict):
    kind: str = "suction"
    tcp: PoseSpec = IDENTITY
    mass: float = Field(default=0.0, ge=0, le=100, description="kg, the tool as mounted: the robot's load data")
    cup_radius: float = 0.015
    length: float = 0.08
    grip_distance: float = 0.004


class IoSpec(_Strict):
    outputs: dict[str, int] = Field(default_factory=lambda: {"vacuum": 1})
    inputs: dict[str, int] = Field(default_factory=lambda: {"vacuum_ok": 1})


class PartSpec(_Strict):
    id: str
    shape: str = "box"
    size: tuple[float, float, float]
    mass: float = Field(gt=0)
    start: PoseSpec
    target: PoseSpec | None = None
    color: tuple[float, float, float, float] = (0.8, 0.3, 0.2, 1.0)
    fixed: bool = False
    jitter: bool = True


class TableSpec(_Strict):
    """A static box whose top face is at ``top`` (its centre point)."""

    size: tuple[float, float, float] = (0.8, 1.2, 0.05)
    top: tuple[float, float, float] = (0.6, 0.0, 0.0)
    color: tuple[float, float, float, float] = (0.75, 0.75, 0.7, 1.0)


class SimSpec(_Strict):
    """Simulator settings: step, seeded randomisation of part start poses, motion tolerances."""

    seed: int = 0
    time_step: float = Field(default=1.0 / 240.0, gt=0, le=0.05)
    start_jitter_m: float = Field(default=0.02, ge=0, le=0.2)
    start_jitter_deg: float = Field(default=25.0, ge=0, le=180)
    lin_step_m: float = Field(default=0.01, gt=0, le=0.1)
    ik_tolerance_m: float = Field(default=1e-5, gt=0)
    settle_seconds: float = Field(default=0.3, ge=0)


class CameraSpec(_Strict):
    width: int = Field(default=320, gt=0, le=4096)
    height: int = Field(default=240, gt=0, le=4096)
    fov_deg: float = Field(default=60.0, gt=0, lt=180)
    near: float = 0.05
    far: float = 3.0
    pose: PoseSpec = IDENTITY


class LimitsSpec(_Strict):
    """What the robot side accepts in a command (docs/codegen.md, "Value ranges"); the defaults
    are a KUKA LBR iiwa 14's, conservative for a collaborative cell. Workspace: robot base frame."""

    ptp_speed: float = Field(default=1.0, gt=0, le=1, description="largest move_ptp speed (fraction)")
    tcp_speed: float = Field(default=0.5, gt=0, le=10, description="largest move_lin/follow_path speed, m/s")
    dwell_s: float = Field(default=60.0, ge=0, le=3600, description="longest dwell, s")
    timeout_s: float = Field(default=60.0, ge=0, le=3600, description="longest wait_input timeout, s")
    workspace_min: tuple[float, float, float] = (-1.1, -1.1, -0.02)
    workspace_max: tuple[float, float, float] = (1.1, 1.1, 1.45)


class Cell(_Strict):
    cell: str
    doc: str = ""
    limits: LimitsSpec = LimitsSpec()
    deployment: dict[str, LaneDeployment] = Field(default_factory=dict)
    robot: RobotSpec = RobotSpec()
    tool: ToolSpec = ToolSpec()
    io: IoSpec = IoSpec()
    table: TableSpec = TableSpec()
    parts: tuple[PartSpec, ...] = ()
    camera: CameraSpec = CameraSpec()
    frames: dict[str, PoseSpec] = Field(default_factory=dict)
    sim: SimSpec = SimSpec()

    def lane(self, name: str) -> LaneDeployment:
        return self.deployment.get(name, LaneDeployment())

    def part(self, part_id: str) -> PartSpec:
        for spec in self.parts:
            if spec.id == part_id:
                return spec
        known = ", ".join(p.id for p in self.parts) or "none"
        raise InputError(f"cell {self.cell}: no part {part_id!r} (known: {known})")


def load_cell(path: str | Path) -> Cell:
    """Read and validate a cell file; every problem is reported with its line."""
    tree = read_yaml_mapping(path, "cell file")
    try:
        return Cell.model_validate(plain(tree))
    except ValidationError as exc:
        raise ModelError(validation_diagnostics(str(path), tree, exc)) from None
