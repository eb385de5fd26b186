"""Reading part geometry from a Wavefront OBJ mesh (``v`` and ``f`` lines; the rest is ignored).

Edges are the face boundaries; OBJ has no units, so a ``scale`` turns file units into metres.
"""

from __future__ import annotations

from pathlib import Path

from actgen.geometry.part import PartGeometry
from actgen.geometry.rotation import GeometryError
from actgen.loaders.limited import read_limited

MAX_MESH_BYTES = 32 * 1024 * 1024


def read_obj(path: str | Path, part_id: str, scale: float = 1.0) -> PartGeometry:
    file = Path(path)
    try:
        text = read_limited(file, MAX_MESH_BYTES).decode("utf-8", errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise GeometryError(f"{file}: cannot read mesh: {exc}") from None
    vertices: list[list[float]] = []
    faces: list[tuple[str, list[int]]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields or fields[0] not in ("v", "f"):
            continue
        try:
            if fields[0] == "v":
                vertices.append([float(v) * scale for v in fields[1:4]])
            else:
                ids = [int(f.split("/")[0]) for f in fields[1:]]
                faces.append((f"f{len(faces) + 1}", [i - 1 if i > 0 else len(vertices) + i for i in ids]))
        except ValueError:
            raise GeometryError(f"{file}:{number}: malformed {fields[0]!r} line") from None
    edges = sorted({tuple(sorted((ids[k], ids[(k + 1) % len(ids)]))) for _, ids in faces for k in range(len(ids))})
    return PartGeometry.build(part_id, vertices, edges, faces)
