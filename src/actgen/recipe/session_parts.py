"""The parts of a session file: geometry (inline YAML, an OBJ mesh, or STEP via ``actgen.cad``)
and the instances of the assembly with their placements, read from the cell file.

Inline and mesh geometry is written in the part's own frame (origin at the part's centre, z up,
for the shipped blocks) and placed at the cell part's ``start``. STEP geometry is already in the
assembly (world) frame, in its assembled state; its part frame is the bounding-box centre with
world axes (or ``cad_frame``), its start and target come from the cell part as well.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from actgen.cell import Cell, PartSpec, PoseSpec
from actgen.errors import ActgenError, InputError
from actgen.geometry.mesh import read_obj
from actgen.geometry.part import PartGeometry
from actgen.geometry.pose import Pose
from actgen.geometry.rotation import GeometryError
from actgen.loaders.yaml_tree import YList, YMap
from actgen.recipe.model import PART_ID_PATTERN
from actgen.suggest import did_you_mean

SIZE_TOLERANCE = 1e-6  # metres: the session's geometry must be the cell's part

GeometryReader = Callable[[str | Path], dict[str, PartGeometry]]
# Geometry sources that live above this package plug in here: ``actgen.cad.step_reader`` registers
# "step" (PartGeometry per part id, world metres). Inline YAML and OBJ meshes are read below.
GEOMETRY_READERS: dict[str, GeometryReader] = {}


def register_geometry_reader(kind: str, reader: GeometryReader) -> None:
    GEOMETRY_READERS[kind] = reader


class SessionProblem(ActgenError):
    """One problem in a session file, at a line; the session reader collects them."""

    def __init__(self, message: str, line: int | None = None):
        super().__init__(message)
        self.line = line


@dataclass(frozen=True)
class Instance:
    """One part of the assembly. ``geometry`` is in the world with the part frame at ``frame``;
    ``start`` is where the part is at pick time (the localisation's nominal pose), ``target``
    where it goes. Inline geometry is placed at the start (frame == start); STEP geometry is
    where the CAD assembly has it (the assembled state), its frame at its bounding-box centre."""

    id: str
    geometry: PartGeometry | None
    frame: Pose
    start: Pose
    target: Pose | None = None

    def require_geometry(self, line: int | None) -> PartGeometry:
        if self.geometry is None:
            raise SessionProblem(f"instance {self.id!r} has no geometry (give 'geometry:' or run with --step)", line)
        return self.geometry


def allowed_keys(data: YMap, keys: tuple[str, ...], what: str) -> None:
    for key in data:
        if key not in keys:
            raise SessionProblem(
                f"unknown key {key!r} in {what}{did_you_mean(key, keys)} (allowed keys: {', '.join(keys)})",
                data.line_of(key),
            )


def mapping(value: Any, what: str, line: int | None) -> YMap:
    if not isinstance(value, YMap):
        raise SessionProblem(f"{what} must be a mapping", getattr(value, "line", line))
    return value


def inline_geometry(name: str, data: YMap, base: Path) -> PartGeometry:
    """Geometry from ``{vertices, edges, faces: {name: [ids]}}`` or ``{mesh: FILE, scale}``."""
    allowed_keys(data, ("vertices", "edges", "faces", "mesh", "scale", "doc"), f"part {name!r}")
    try:
        if "mesh" in data:
            return read_obj(base / str(data["mesh"]), name, float(data.get("scale", 1.0)))
        faces = mapping(data["faces"], f"faces of part {name!r}", data.line).items() if "faces" in data else []
        return PartGeometry.build(name, data.get("vertices"), data.get("edges") or [], list(faces))
    except (GeometryError, TypeError, ValueError) as exc:
        raise SessionProblem(str(exc), data.line) from None


def _spec_pose(spec: PoseSpec) -> Pose:
    return Pose(spec.position, spec.quaternion)


def _pose_literal(value: Any, line: int | None) -> Pose:
    try:
        return Pose.coerce(value)
    except InputError as exc:
        raise SessionProblem(str(exc), getattr(value, "line", line)) from None


def read_instances(
    tree: YMap, parts: YMap, cell: Cell, base: Path, step_geometries: Callable[[], dict[str, PartGeometry]]
) -> dict[str, Instance]:
    """Instances by part id, on the session's ``parts`` (its ``geometry.parts``); ``step_geometries``
    is called only if an instance wants STEP geometry."""
    local = {
        name: inline_geometry(name, mapping(data, f"part {name!r}", parts.line_of(name)), base)
        for name, data in parts.items()
    }
    cell_parts = {p.id: p for p in cell.parts}
    instances: dict[str, Instance] = {}
    raw = mapping(tree.get("instances"), "instances", tree.line)
    for part_id, data in raw.items():
        line = raw.line_of(part_id)
        if not PART_ID_PATTERN.match(part_id):
            raise SessionProblem(f"{part_id!r} is not a part id ('part/instance|assembly')", line)
        data = mapping(data, f"instance {part_id!r}", line)
        allowed_keys(
            data, ("geometry", "cell_part", "placement", "target", "step", "cad_frame"), f"instance {part_id!r}"
        )
        spec = None
        if "cell_part" in data:
            spec = cell_parts.get(str(data["cell_part"]))
            if spec is None:
                known = ", ".join(cell_parts) or "none"
                raise SessionProblem(
                    f"cell {cell.cell!r} has no part {data['cell_part']!r}; its parts: {known}",
                    data.line_of("cell_part"),
                )
        start = _spec_pose(spec.start) if spec else None
        target = _spec_pose(spec.target) if spec and spec.target else None
        if "placement" in data:
            start = _pose_literal(data["placement"], data.line_of("placement"))
        if "target" in data:
            target = _pose_literal(data["target"], data.line_of("target"))
        if data.get("step"):
            geometry = step_geometries().get(part_id)
            if geometry is None:
                raise SessionProblem(f"the STEP file has no part {part_id!r}", data.line_of("step"))
            _check_size(geometry, spec, data.line_of("step"))
            frame = (
                _pose_literal(data["cad_frame"], data.line_of("cad_frame"))
                if "cad_frame" in data
                else _box_frame(geometry)
            )
            instances[part_id] = Instance(part_id, geometry, frame, start or frame, target or frame)
        elif "geometry" in data:
            name = str(data["geometry"])
            if name not in local:
                raise SessionProblem(
                    f"no part geometry {name!r}; parts: {', '.join(local) or 'none'}", data.line_of("geometry")
                )
            _check_size(local[name], spec, data.line_of("geometry"))
            start = start or Pose()
            instances[part_id] = Instance(part_id, local[name].transformed(start), start, start, target)
        else:
            start = start or Pose()
            instances[part_id] = Instance(part_id, None, start, start, target)
    return instances


def _box_frame(geometry: PartGeometry) -> Pose:
    low, high = geometry.vertices.min(axis=0), geometry.vertices.max(axis=0)
    return Pose(tuple((low + high) / 2))


def _check_size(geometry: PartGeometry, spec: PartSpec | None, line: int | None) -> None:
    """The session's geometry must be the cell's part (same extent along its axes)."""
    if spec is not None and max(abs(a - b) for a, b in zip(geometry.extent(), spec.size)) > SIZE_TOLERANCE:
        raise SessionProblem(
            f"part geometry {geometry.id!r} measures {[round(float(v), 6) for v in geometry.extent()]} m, "
            f"but cell part {spec.id!r} is {list(spec.size)} m",
            line,
        )


def check_sequence_of_ids(value: Any, line: int | None, what: str) -> list[int]:
    if not isinstance(value, YList) or not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise SessionProblem(f"{what} must be a list of vertex ids (integers)", getattr(value, "line", line))
    return list(value)
