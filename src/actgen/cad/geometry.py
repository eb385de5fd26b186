"""Part geometry from STEP: vertices, edges, faces and wires of every instance, in world metres.

Each prototype part is explored once in its own frame (faces in ``TopExp_Explorer`` order, the
face index a session file selects by; vertices de-duplicated with an indexed map, since the plain
explorer visits a vertex once per edge; edges sampled as polylines within a chord tolerance) and
then moved by each instance's pose with numpy, so a 2,000-instance assembly is explored as fast
as its few prototypes. ``part_geometries`` gives ``actgen.geometry.PartGeometry`` for the recipe
authoring; ``CadPart`` keeps what a PartGeometry cannot hold (closed edges, wires, curved faces).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from actgen.cad import occt
from actgen.cad.assembly import Assembly, Instance, read_assembly
from actgen.geometry import Face, PartGeometry, Pose

CHORD_TOLERANCE_MM = 0.01  # edge polylines deviate from the true curve by at most this


@dataclass(frozen=True)
class CadEdge:
    vertex_ids: tuple[int, int]
    kind: str
    points: np.ndarray  # (K, 3) along the edge, first vertex to last
    length: float  # of the true curve, metres


@dataclass(frozen=True)
class CadWire:
    """A closed chain of edges of a face, in order; ``reversed`` tells which edges run backwards."""

    edge_ids: tuple[int, ...]
    reversed: tuple[bool, ...]
    vertex_ids: tuple[int, ...]


@dataclass(frozen=True)
class CadFace:
    index: int
    kind: str
    normal: np.ndarray  # outward, at the centre of the face's parameter range
    centre: np.ndarray
    vertex_ids: tuple[int, ...]  # of the outer wire, in order (counter-clockwise about the normal)
    wires: tuple[CadWire, ...]


@dataclass(frozen=True)
class Prototype:
    """One part's geometry in its own frame (metres), with the arrays every instance transforms."""

    vertices: np.ndarray
    edges: tuple[CadEdge, ...]
    faces: tuple[CadFace, ...]

    @cached_property
    def dense(self) -> np.ndarray:
        """Vertices and edge polylines together: their extremes bound the part."""
        return np.vstack([self.vertices, *(e.points for e in self.edges)])

    @cached_property
    def face_normals(self) -> np.ndarray:
        return np.array([f.normal for f in self.faces]).reshape(-1, 3)

    @cached_property
    def face_centres(self) -> np.ndarray:
        return np.array([f.centre for f in self.faces]).reshape(-1, 3)


@dataclass(frozen=True)
class CadPart:
    """One instance: the prototype moved to the instance's world pose."""

    instance: Instance
    prototype: Prototype = field(repr=False)

    @property
    def id(self) -> str:
        return self.instance.id

    @property
    def pose(self) -> Pose:
        return Pose.from_matrix(self.instance.matrix)

    def _world(self, points: np.ndarray) -> np.ndarray:
        m = self.instance.matrix
        return points @ m[:3, :3].T + m[:3, 3]

    @cached_property
    def vertices(self) -> np.ndarray:
        return self._world(self.prototype.vertices)

    def edge_points(self, index: int) -> np.ndarray:
        return self._world(self.prototype.edges[index].points)

    def face_normal(self, face: CadFace) -> np.ndarray:
        return self.instance.matrix[:3, :3] @ face.normal

    def wire_points(self, wire: CadWire) -> np.ndarray:
        """The wire as one polyline in world metres (closed: the start is not repeated)."""
        chunks = []
        for edge_id, backwards in zip(wire.edge_ids, wire.reversed):
            points = self.edge_points(edge_id)
            chunks.append((points[::-1] if backwards else points)[:-1])
        return np.vstack(chunks)

    def bounding_box(self) -> tuple[list[float], list[float]]:
        """Axis-aligned, in world metres (to 1 nm), from the vertices and edge polylines."""
        points = self._world(self.prototype.dense)
        return _rounded(points.min(axis=0)), _rounded(points.max(axis=0))

    def to_part_geometry(self) -> PartGeometry:
        """The part as ``PartGeometry``: straight-joined edges and faces of 3+ vertices, named ``f<index>``."""
        edges = [e.vertex_ids for e in self.prototype.edges if e.vertex_ids[0] != e.vertex_ids[1]]
        faces = [
            Face(f.vertex_ids, self.face_normal(f), f"f{f.index}")
            for f in self.prototype.faces
            if len(f.vertex_ids) >= 3
        ]
        return PartGeometry(self.id, self.vertices, list(dict.fromkeys(edges)), faces)

    def to_json(self) -> dict[str, Any]:
        low, high = self.bounding_box()
        rotation = self.instance.matrix[:3, :3]
        normals = _rounded(self.prototype.face_normals @ rotation.T)
        centres = _rounded(self._world(self.prototype.face_centres))
        return {
            **self.instance.to_json(),
            "bounding_box": {"min": low, "max": high},
            "vertices": len(self.vertices),
            "faces": [
                {"index": f.index, "kind": f.kind, "normal": n, "centre": c, "vertex_ids": list(f.vertex_ids)}
                for f, n, c in zip(self.prototype.faces, normals, centres)
            ],
        }


def _rounded(values: np.ndarray) -> list:
    return (np.round(values, 9) + 0.0).tolist()


def parts_to_json(parts: list[CadPart]) -> list[dict[str, Any]]:
    """``[part.to_json() for part in parts]``, the same dicts, computed per prototype at once: the
    instances of one prototype are moved together (one matrix product for all their boxes, face
    normals and centres), and a pose's quaternion is computed once per distinct rotation. Per-part
    numpy calls on 3x3 arrays cost more than the arithmetic (0.5 s for 2,000 parts)."""
    groups: dict[int, list[int]] = {}
    for position, part in enumerate(parts):
        groups.setdefault(id(part.prototype), []).append(position)
    rows: list[dict[str, Any]] = [{} for _ in parts]
    quaternions: dict[bytes, list[float]] = {}
    for members in groups.values():
        prototype = parts[members[0]].prototype
        matrices = np.stack([parts[k].instance.matrix for k in members])
        rotations, shifts = matrices[:, :3, :3], matrices[:, None, :3, 3]
        world = prototype.dense @ rotations.transpose(0, 2, 1) + shifts
        lows, highs = _rounded(world.min(axis=1)), _rounded(world.max(axis=1))
        normals = _rounded(prototype.face_normals @ rotations.transpose(0, 2, 1))
        centres = _rounded(prototype.face_centres @ rotations.transpose(0, 2, 1) + shifts)
        positions = (matrices[:, :3, 3] + 0.0).tolist()
        for j, k in enumerate(members):
            instance = parts[k].instance
            key = rotations[j].tobytes()
            if key not in quaternions:
                quaternions[key] = list(Pose.from_matrix(instance.matrix).quaternion)
            rows[k] = {
                "id": instance.id,
                "part": instance.part,
                "instance": instance.instance,
                "assembly": instance.assembly,
                "path": list(instance.path),
                "pose": {"position": positions[j], "quaternion": quaternions[key]},
                "bounding_box": {"min": lows[j], "max": highs[j]},
                "vertices": len(prototype.vertices),
                "faces": [
                    {"index": f.index, "kind": f.kind, "normal": n, "centre": c, "vertex_ids": list(f.vertex_ids)}
                    for f, n, c in zip(prototype.faces, normals[j], centres[j])
                ],
            }
    return rows


def _kind(enum_value: Any) -> str:
    return enum_value.name.split("_", 1)[-1].lower()


def explore(shape: Any) -> Prototype:
    """Vertices, edges and faces of one shape in its own frame, converted to metres."""
    occ = occt.ocp()
    vertex_map = occ.IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher()
    occ.TopExp.MapShapes_s(shape, occ.TopAbs_VERTEX, vertex_map)
    edge_map = occ.IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher()
    occ.TopExp.MapShapes_s(shape, occ.TopAbs_EDGE, edge_map)
    vertices = (
        np.array(
            [
                occ.BRep_Tool.Pnt_s(occ.TopoDS.Vertex(vertex_map.FindKey(i))).Coord()
                for i in range(1, vertex_map.Extent() + 1)
            ],
            dtype=float,
        ).reshape(-1, 3)
        * occt.MM
    )
    edges = tuple(_edge(occ, occ.TopoDS.Edge(edge_map.FindKey(i)), vertex_map) for i in range(1, edge_map.Extent() + 1))
    faces = []
    explorer = occ.TopExp_Explorer(shape, occ.TopAbs_FACE)
    while explorer.More():
        faces.append(_face(occ, len(faces), occ.TopoDS.Face(explorer.Current()), vertex_map, edge_map))
        explorer.Next()
    return Prototype(vertices, edges, tuple(faces))


def _vertex_id(vertex: Any, vertex_map: Any) -> int:
    return vertex_map.FindIndex(vertex) - 1


def _edge(occ: Any, edge: Any, vertex_map: Any) -> CadEdge:
    first = _vertex_id(occ.TopExp.FirstVertex_s(edge), vertex_map)
    last = _vertex_id(occ.TopExp.LastVertex_s(edge), vertex_map)
    curve = occ.BRepAdaptor_Curve(edge)
    kind = _kind(curve.GetType())
    if kind == "line":
        points = np.array([curve.Value(curve.FirstParameter()).Coord(), curve.Value(curve.LastParameter()).Coord()])
    else:
        sampler = occ.GCPnts_QuasiUniformDeflection(curve, CHORD_TOLERANCE_MM)
        points = np.array([sampler.Value(i).Coord() for i in range(1, sampler.NbPoints() + 1)])
    length = occ.GCPnts_AbscissaPoint.Length_s(curve) * occt.MM
    return CadEdge((first, last), kind, points * occt.MM, float(length))


def _face(occ: Any, index: int, face: Any, vertex_map: Any, edge_map: Any) -> CadFace:
    surface = occ.BRepAdaptor_Surface(face)
    u = (surface.FirstUParameter() + surface.LastUParameter()) / 2
    v = (surface.FirstVParameter() + surface.LastVParameter()) / 2
    point, normal = occ.gp_Pnt(), occ.gp_Vec()
    occ.BRepGProp_Face(face).Normal(u, v, point, normal)
    n = np.array(normal.Coord())
    n = n / (np.linalg.norm(n) or 1.0)
    outer = occ.BRepTools.OuterWire_s(face)
    wires = [_wire(occ, outer, face, vertex_map, edge_map)]
    for wire in _face_wires(occ, face):
        if not wire.IsSame(outer):
            wires.append(_wire(occ, wire, face, vertex_map, edge_map))
    return CadFace(
        index, _kind(surface.GetType()), n, np.array(point.Coord()) * occt.MM, wires[0].vertex_ids, tuple(wires)
    )


def _face_wires(occ: Any, face: Any) -> list[Any]:
    found = []
    explorer = occ.TopExp_Explorer(face, occ.TopAbs_WIRE)
    while explorer.More():
        found.append(occ.TopoDS.Wire(explorer.Current()))
        explorer.Next()
    return found


def _wire(occ: Any, wire: Any, face: Any, vertex_map: Any, edge_map: Any) -> CadWire:
    explorer = occ.BRepTools_WireExplorer(wire, face)
    edge_ids, backwards, vertex_ids = [], [], []
    while explorer.More():
        edge = explorer.Current()
        edge_ids.append(edge_map.FindIndex(edge) - 1)
        backwards.append(edge.Orientation() == occ.TopAbs_REVERSED)
        vertex_ids.append(_vertex_id(explorer.CurrentVertex(), vertex_map))
        explorer.Next()
    return CadWire(tuple(edge_ids), tuple(backwards), tuple(dict.fromkeys(vertex_ids)))


def cad_parts(assembly: Assembly) -> list[CadPart]:
    """Every instance of ``assembly`` with its geometry; each prototype is explored once."""
    occ = occt.ocp()
    cache: dict[int, Prototype] = {}
    parts = []
    for instance in assembly.instances:
        key = instance.part_label.Tag()
        if key not in cache:
            cache[key] = explore(occ.XCAFDoc_ShapeTool.GetShape_s(instance.part_label))
        parts.append(CadPart(instance, cache[key]))
    return parts


def part_geometries(step_path: str | Path) -> dict[str, PartGeometry]:
    """The contract for ``actgen recipe make --step``: PartGeometry per part id, world metres
    (``actgen.cad.step_reader`` registers it with the recipe sessions)."""
    return {part.id: part.to_part_geometry() for part in cad_parts(read_assembly(step_path))}
