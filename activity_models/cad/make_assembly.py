"""Make the demo assembly STEP file: a base plate and three blocks, placed as the cell says.

Run with the project's venv: ``.venv/bin/python activity_models/cad/make_assembly.py [OUT.step]``.
The blocks sit where ``activity_models/cells/iiwa_cell.yaml`` wants them assembled (each part's
``target``), in the cell's world frame; the plate is the cell's ``base_plate`` (its size and
placement), with two locating holes near its ends. The
STEP file is the unannotated product model the CAD programming route starts from.
"""

from __future__ import annotations

import sys
from pathlib import Path

from actgen.cad.builder import AssemblyBuilder, box, drill
from actgen.cell import load_cell
from actgen.geometry import Pose

HERE = Path(__file__).resolve().parent
CELL = HERE.parent / "cells" / "iiwa_cell.yaml"
PLATE = "base_plate"  # the cell part the blocks are assembled on
HOLE_INSET = 0.01  # locating holes: this far in from the plate's short ends, metres
HOLE_RADIUS = 0.004


def main(out: Path) -> None:
    cell = load_cell(CELL)
    blocks = [p for p in cell.parts if p.target is not None]
    if not blocks:
        raise SystemExit(f"{CELL}: no part has a target placement")
    plate_spec = cell.part(PLATE)  # one truth: the plate is the cell's, size and placement
    plate_size = tuple(plate_spec.size)
    plate_shape = box(plate_size)
    for side in (-1, 1):  # two locating holes near the plate's ends, along its x (its long side)
        hole = (side * (plate_size[0] / 2 - HOLE_INSET), 0.0, 0.0)
        plate_shape = drill(plate_shape, hole, (0.0, 0.0, 1.0), HOLE_RADIUS, plate_size[2] * 2)

    builder = AssemblyBuilder()
    assembly = builder.assembly("assembly")
    plate = builder.part("plate", plate_shape)
    block = builder.part("block", box(tuple(blocks[0].size)))
    builder.add(assembly, plate, PLATE, Pose(plate_spec.start.position, plate_spec.start.quaternion).to_matrix())
    for spec in blocks:
        builder.add(assembly, block, spec.id, Pose(spec.target.position, spec.target.quaternion).to_matrix())
    builder.write(out)
    print(f"wrote {out}: a {_mm(plate_size)} mm base plate and {len(blocks)} blocks of {_mm(blocks[0].size)} mm")


def _mm(size) -> str:
    return " x ".join(f"{v * 1000:.0f}" for v in size)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "assembly.step")
