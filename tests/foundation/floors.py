"""The import floors of issue 15 ("one house"), in one place: a package may import only from its
own floor or lower. ``test_import_rules`` checks every ``import`` in src/actgen against it."""

from __future__ import annotations

FLOORS: dict[str, int] = {
    # 0: the ground every package stands on
    "errors": 0,
    "atomic": 0,
    "suggest": 0,
    "linktoken": 0,
    "gcpause": 0,
    "records": 0,  # the frozen records of the metamodel and the diagnostics (no dataclasses at start-up)
    "graphs": 0,
    "lazy": 0,
    "codestamp": 0,  # the caches' hash and the stamp of the code an entry was made by
    # 1: the metamodel
    "model": 1,
    # 2: reading documents, the cell parsed once
    "loaders": 2,
    "stdlib": 2,
    "library": 2,
    "cell": 2,
    "cell_defaults": 2,  # the cell's default limits and tool pose as plain data (no pydantic without a cell)
    "multicell": 2,
    # 3: what works on models without generating code
    # (the catalogue sits here: its constraints read the executor's built-in behaviours)
    "catalogue": 3,
    "geometry": 3,
    "semantics": 3,
    "verify": 3,
    "wire": 3,
    "diagrams": 3,
    "exporters": 3,
    "multirobot": 3,  # several robots in one task: lane binding, plans, zones (issue 17)
    # 4: models -> text, the interpreter core, recipes, CAD
    "codegen": 4,
    "robotcode": 4,
    "recipe": 4,
    "cad": 4,
    # 5: one folder per robot language
    "languages": 5,
    # 6: the pybullet cell and the virtual controller
    "sim": 6,
    # 7: running (every backend behind one skill loop)
    "runtime": 7,
    # 8: what runs runs
    "report": 8,
    "sweep": 8,
    "serve": 8,
    # 9: the command line imports everything; nothing imports it
    "cli": 9,
    "__main__": 9,
}

# Known violations, each (importing module under src/actgen, imported package): exact, with the
# reason and who removes it. The test fails on a violation not listed AND on a listed one that no
# longer occurs, so the list only shrinks.
PENDING: dict[tuple[str, str], str] = {}
