"""Benchmark: ``actgen cad parts`` on a generated 2,000-instance assembly, against the 3 s goal.

Run: ``.venv/bin/python benchmarks/bench_cad.py``. Builds an assembly of 20 instances of a
sub-assembly holding 100 parts of 4 kinds (a block, a drilled plate, a pin, a washer ring), so
ids need instance paths, and a flat one of 2,000 direct components; writes each as AP242; then
times the whole command (process start, OCP import, read, ids, poses, boxes, faces, JSON) as a
user runs it, best of two. The goal is judged on the command's CPU seconds (user + system of
the child): on the shared 2-core machine the wall time is 2-5x that whenever others run, and on
an idle one wall and CPU agree. The floor, measured the same way in the same run, is a fresh
python that only imports OCP, as any script does (OCP is one 150 MB extension module whose init
registers all 324 submodules, so importing fewer names saves nothing); ``cad parts`` pauses the
cyclic collector over that import (a tenth of it), so on the nested file it can come out at the
floor or just under it.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_SECONDS = 3.0
ROWS, PER_ROW = 20, 100


def build(path: Path, nested: bool) -> float:
    """Nested: 20 instances of a 100-part row (ids need paths); flat: 2,000 direct components."""
    from actgen.cad.builder import AssemblyBuilder, box, drill, translation

    start = time.perf_counter()
    builder = AssemblyBuilder()
    top = builder.assembly("line")
    kinds = [
        builder.part("block", box((0.06, 0.04, 0.03))),
        builder.part("plate", drill(box((0.1, 0.1, 0.01)), (0, 0, 0), (0, 0, 1), 0.01, 0.05)),
        builder.part("pin", box((0.008, 0.008, 0.04))),
        builder.part("washer", drill(box((0.02, 0.02, 0.002)), (0, 0, 0), (0, 0, 1), 0.004, 0.01)),
    ]
    if nested:
        row = builder.assembly("row")
        for k in range(PER_ROW):
            builder.add(row, kinds[k % len(kinds)], f"item_{k}", translation(0.12 * k, 0.0, 0.0))
        for r in range(ROWS):
            builder.add(top, row, f"row_{r}", translation(0.0, 0.15 * r, 0.0))
    else:
        for k in range(ROWS * PER_ROW):
            builder.add(
                top, kinds[k % len(kinds)], f"item_{k}", translation(0.12 * (k % PER_ROW), 0.15 * (k // PER_ROW), 0.0)
            )
    builder.write(path)
    return time.perf_counter() - start


def child(argv: list[str]) -> tuple[float, float, subprocess.CompletedProcess]:
    """(wall s, CPU s, the finished process) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, cwd=ROOT, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done


def timed_parts(path: Path) -> tuple[float, float, int]:
    wall, cpu, done = child([sys.executable, "-m", "actgen", "cad", "parts", str(path), "--json"])
    return wall, cpu, len(json.loads(done.stdout)["parts"])


def main() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from goals import goal

    floors = [child([sys.executable, "-c", "import OCP.OCP"])[:2] for _ in range(2)]
    floor_wall, floor_cpu = min(w for w, _ in floors), min(c for _, c in floors)
    print(f"python + import OCP alone: {floor_cpu:.2f} s CPU, {floor_wall:.2f} s wall (the floor)")
    for nested in (True, False):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "big.step"
            build_seconds = build(path, nested)
            size_mb = path.stat().st_size / 1e6
            runs = [timed_parts(path) for _ in range(2)]
        wall, cpu, count = min(r[0] for r in runs), min(r[1] for r in runs), runs[0][2]
        shape = f"{ROWS} x {PER_ROW} nested" if nested else "flat"
        print(
            f"{shape}: {count} instances of 4 prototypes, {size_mb:.1f} MB STEP (built in {build_seconds:.2f} s); "
            f"wall best {wall:.2f} s of {[round(r[0], 2) for r in runs]}"
        )
        goal(
            f"cad parts --json, {count} instances ({shape}), CPU incl. the OCP import",
            f"{cpu:.2f} s",
            f"{floor_cpu:.2f} s (python + import OCP)",
            cpu / floor_cpu,
            f"< {GOAL_SECONDS:.0f} s",
            cpu < GOAL_SECONDS and count == ROWS * PER_ROW,
        )


if __name__ == "__main__":
    main()
