"""The assembly tree of a STEP file and the paper's part ids ``part/instance|assembly``.

Each leaf instance gets the id of the paper: prototype name, instance name, name of the assembly
it is a component of. When a sub-assembly is itself instanced more than once, two leaves would
share that id; then (and only then) the instance component becomes the instance path from the
root, joined by ``.``, so ids stay unique and the plain ones keep the paper's form; a clash left
after that (siblings of one name) gets ``-k``, k counting in file order. Names are made code-safe
(see :func:`safe_name`), as the recipe and the generated robot code need.
"""

from __future__ import annotations

import hashlib
import re
from collections import Counter
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from actgen.cad import occt
from actgen.errors import InputError

# Id segments are code-safe (as actgen.recipe requires): other characters become "_".
_UNSAFE = re.compile(r"[^A-Za-z0-9_.\-]")
MAX_SEGMENT = 64
ID_PATTERN = re.compile(
    r"^([A-Za-z0-9_][A-Za-z0-9_.\-]*)/([A-Za-z0-9_][A-Za-z0-9_.\-]*)\|([A-Za-z0-9_][A-Za-z0-9_.\-]*)$"
)


@lru_cache(maxsize=8192)  # names repeat across instances (parts, assemblies): 3 regex runs per id
def safe_name(name: str) -> str:
    """A name as an id segment: letters, digits, ``_ . -``; long ones shortened with a hash."""
    safe = _UNSAFE.sub("_", name) or "unnamed"
    if not (safe[0].isalnum() or safe[0] == "_"):
        safe = "_" + safe
    if len(safe) > MAX_SEGMENT:
        digest = hashlib.sha1(name.encode("utf-8")).hexdigest()[:8]
        safe = f"{safe[: MAX_SEGMENT - 9]}-{digest}"
    return safe


def make_id(part: str, instance: str, assembly: str) -> str:
    return f"{safe_name(part)}/{safe_name(instance)}|{safe_name(assembly)}"


@dataclass(frozen=True)
class Instance:
    """One leaf part instance: its id, names, world pose (4x4, metres) and OCCT labels."""

    id: str
    part: str
    instance: str
    assembly: str
    path: tuple[str, ...]
    matrix: np.ndarray = field(compare=False, repr=False)
    part_label: Any = field(compare=False, repr=False)
    location: Any = field(compare=False, repr=False)  # TopLoc_Location in millimetres

    def to_json(self) -> dict[str, Any]:
        from actgen.geometry import Pose

        return {
            "id": self.id,
            "part": self.part,
            "instance": self.instance,
            "assembly": self.assembly,
            "path": list(self.path),
            "pose": Pose.from_matrix(self.matrix).to_json(),
        }


@dataclass(frozen=True)
class Assembly:
    """The parts of one STEP document, in file order, with the document kept for later work."""

    source: str
    document: Any = field(repr=False)
    instances: tuple[Instance, ...]

    @cached_property
    def by_id(self) -> dict[str, Instance]:
        return {instance.id: instance for instance in self.instances}

    def find(self, part_id: str, where: str) -> Instance:
        """The instance called ``part_id``; an unknown id is an error listing the known ones."""
        table = self.by_id
        if part_id not in table:
            known = ", ".join(list(table)[:20]) + (f", ... ({len(table)} in all)" if len(table) > 20 else "") or "none"
            raise InputError(f"{where}: target id {part_id!r} names no part of {self.source}; known parts: {known}")
        return table[part_id]


def location_matrix(location: Any) -> np.ndarray:
    """A TopLoc_Location (millimetres) as a 4x4 matrix in metres."""
    return _matrices([location])[0]


def _matrices(locations: list[Any]) -> np.ndarray:
    """TopLoc_Locations (millimetres) as (N, 4, 4) matrices in metres, in one array: twelve
    ``Value`` calls per location into one flat list, instead of a numpy matrix filled per entry."""
    values = []
    for location in locations:
        value = location.Transformation().Value
        values += [value(row, col) for row in (1, 2, 3) for col in (1, 2, 3, 4)]
    matrices = np.zeros((len(locations), 4, 4))
    matrices[:, :3, :] = np.array(values, dtype=float).reshape(-1, 3, 4)
    matrices[:, 3, 3] = 1.0
    matrices[:, :3, 3] *= occt.MM
    matrices.flags.writeable = False  # each instance holds a view of this one array
    return matrices


@dataclass
class _Leaf:
    part: str
    instance: str
    assembly: str
    path: tuple[str, ...]
    location: Any
    part_label: Any


@dataclass(frozen=True)
class _Component:
    """One component of an assembly as OCCT holds it; read once per assembly, however often the
    assembly is instanced (a 100-part row used 20 times is read once, not 20 times)."""

    name: str
    target: Any  # the referred label: a part or a sub-assembly
    target_name: str
    is_assembly: bool
    location: Any  # relative to the assembly, millimetres


class _Reader:
    """The assembly walk with what repeats cached: components per assembly, names per label."""

    def __init__(self) -> None:
        self.occ = occt.ocp()
        self.tool = self.occ.XCAFDoc_ShapeTool
        self.components: dict[int, tuple[_Component, ...]] = {}
        self.referred: dict[int, tuple[str, bool]] = {}  # top-level label tag -> name, is assembly

    def of(self, label: Any) -> tuple[_Component, ...]:
        key = label.Tag()  # assemblies are top-level shape labels: their tags are unique
        if key not in self.components:
            self.components[key] = self._read(label)
        return self.components[key]

    def _read(self, label: Any) -> tuple[_Component, ...]:
        occ, tool = self.occ, self.tool
        sequence = occ.Sequence_TDF_Label()
        tool.GetComponents_s(label, sequence, False)
        found = []
        for k in range(1, sequence.Length() + 1):
            component, target = sequence.Value(k), occ.TDF_Label()
            tool.GetReferredShape_s(component, target)
            tag = target.Tag()
            if tag not in self.referred:
                self.referred[tag] = (occt.label_name(target), bool(tool.IsAssembly_s(target)))
            name, is_assembly = self.referred[tag]
            # an unnamed instance is called after its part and its index among the siblings
            instance = occt.label_name(component) or f"{name or 'part'}-{k}"
            found.append(_Component(instance, target, name, is_assembly, tool.GetLocation_s(component)))
        return tuple(found)

    def walk(self, label: Any, assembly: str, path: tuple[str, ...], location: Any, out: list[_Leaf]) -> None:
        for component in self.of(label):
            here = location.Multiplied(component.location)
            where = path + (component.name,)
            if component.is_assembly:
                self.walk(component.target, component.target_name or "assembly", where, here, out)
            else:
                out.append(
                    _Leaf(component.target_name or "part", component.name, assembly, where, here, component.target)
                )


def read_assembly(path: str | Path) -> Assembly:
    """Read a STEP file and list its leaf instances; a file without assembly structure is refused."""
    document = occt.read_step(path)
    return assembly_of(document, str(path))


def assembly_of(document: Any, source: str) -> Assembly:
    occ = occt.ocp()
    tool_cls = occ.XCAFDoc_ShapeTool
    free = occ.Sequence_TDF_Label()
    occt.shape_tool(document).GetFreeShapes(free)
    roots = [free.Value(i) for i in range(1, free.Length() + 1)]
    if not any(tool_cls.IsAssembly_s(root) for root in roots):
        raise InputError(
            f"{source}: the STEP file has no assembly structure (no product with components); "
            "CAD programming needs named part instances"
        )
    leaves: list[_Leaf] = []
    stem = Path(source).stem or "assembly"
    reader = _Reader()
    for root in roots:
        name = occt.label_name(root)
        if tool_cls.IsAssembly_s(root):
            reader.walk(root, name or stem, (), occ.TopLoc_Location(), leaves)
        else:  # a loose part next to the assembly: its own instance in the file's assembly
            part = name or "part"
            leaves.append(_Leaf(part, part, stem, (part,), occ.TopLoc_Location(), root))
    return Assembly(source, document, tuple(_instances(leaves)))


def _instances(leaves: list[_Leaf]) -> list[Instance]:
    plain = [make_id(leaf.part, leaf.instance, leaf.assembly) for leaf in leaves]
    counts = Counter(plain)
    ids = [
        simple if counts[simple] == 1 else make_id(leaf.part, ".".join(safe_name(p) for p in leaf.path), leaf.assembly)
        for leaf, simple in zip(leaves, plain)
    ]
    seen: Counter[str] = Counter()
    repeated = Counter(ids)
    unique = []
    for part_id in ids:
        if repeated[part_id] > 1:
            seen[part_id] += 1
            part, rest = part_id.split("/", 1)
            instance, assembly = rest.split("|", 1)
            part_id = f"{part}/{instance}-{seen[part_id]}|{assembly}"
        unique.append(part_id)
    matrices = _matrices([leaf.location for leaf in leaves])
    return [
        Instance(part_id, leaf.part, leaf.instance, leaf.assembly, leaf.path, matrix, leaf.part_label, leaf.location)
        for part_id, leaf, matrix in zip(unique, leaves, matrices)
    ]
