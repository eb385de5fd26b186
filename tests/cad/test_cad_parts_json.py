"""``cad parts --json`` writes every instance of a prototype at once (``parts_to_json``): the same
dicts as each part's own ``to_json``, for rotated, nested and repeated instances. The walk reads
each sub-assembly's components once however often it is instanced: the poses of a row used at
two depths are still each instance's own product of placements."""

from __future__ import annotations

from cad_helpers import batch, code

SCENARIO = """
import math, os, tempfile
from actgen.cad.builder import AssemblyBuilder, box, drill, translation
from actgen.cad.assembly import read_assembly
from actgen.cad.geometry import cad_parts, parts_to_json
builder = AssemblyBuilder()
top = builder.assembly("cell")
row = builder.assembly("row")
block = builder.part("block", box((0.06, 0.04, 0.03)))
plate = builder.part("plate", drill(box((0.1, 0.1, 0.01)), (0, 0, 0), (0, 0, 1), 0.01, 0.05))
turns = []
for k in range(5):
    turn = np.eye(4)
    a = math.radians(17 * k)
    turn[:3, :3] = [[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]]
    turn[:3, 3] = [0.12 * k, 0.01 * k, 0.0]
    builder.add(row, (block, plate)[k % 2], f"item_{k}", turn)
    turns.append(turn)
tilt = np.eye(4)
tilt[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
builder.add(top, row, "row_a", translation(0.0, 0.5, 0.0))
builder.add(top, row, "row_b", tilt)
sub = builder.assembly("sub")
builder.add(sub, row, "inner", tilt)
builder.add(top, sub, "s1", translation(0.3, 0.2, 0.1))
builder.add(top, plate, "loose", translation(1.0, 0.0, 0.2))
path = os.path.join(tempfile.mkdtemp(), "mixed.step")
builder.write(path)
parts = cad_parts(read_assembly(path))
placements = {"row_a": translation(0.0, 0.5, 0.0), "row_b": tilt, "s1.inner": translation(0.3, 0.2, 0.1) @ tilt}
errors = {}
for p in parts:
    if p.instance.instance.startswith("item_"):
        wanted = placements[".".join(p.instance.path[:-1])] @ turns[int(p.instance.instance[5:])]
        errors[p.id] = float(np.abs(p.instance.matrix - wanted).max())
emit({"each": [p.to_json() for p in parts], "batched": parts_to_json(parts), "errors": errors,
      "paths": [list(p.instance.path) for p in parts]})
"""


def test_batched_parts_json_is_each_parts_own_json():
    (done,) = batch([code("parts_json", SCENARIO)])
    value = done.result()
    assert len(value["each"]) == 16
    assert value["paths"][10:15] == [["s1", "inner", f"item_{k}"] for k in range(5)]
    assert len(value["errors"]) == 15 and max(value["errors"].values()) < 1e-12  # every row instance
    assert len({tuple(p["pose"]["quaternion"]) for p in value["each"]}) >= 6  # rotations differ
    assert value["batched"] == value["each"]
