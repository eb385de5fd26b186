"""Benchmark: robustness sweeps of the demo assembly in the pybullet cell, one worker against two.

Goals (issue 19): two local workers at least 1.8 times faster than one, and a per-sample
overhead of the sweep under 10% of a single ``actgen run``. Measured in this one run:

- ``actgen run assembly.json --cell iiwa_cell.yaml`` as its own process (the reference),
- the same SAMPLES samples (+-2 mm / +-2 deg part noise, same seeds) on one worker and on two,
  each as ``Sweep.run`` in this process (the engine as ``actgen sweep`` uses it).

Overhead per sample = (sweep wall time - the samples' own run time / workers) / samples: what the
sweep spends beyond running samples (spawning workers, loading the library once per worker,
shipping results). Run: python benchmarks/bench_sweep.py [SAMPLES]
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from actgen.sweep import Sweep, parse_vary  # noqa: E402

RECIPE = str(ROOT / "activity_models" / "recipes" / "assembly.json")
CELL = str(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")
VARY = ["part.position=uniform:2", "part.angle=uniform:2"]
SPEEDUP_GOAL = 1.8
OVERHEAD_GOAL = 0.10


def single_run() -> float:
    begun = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "actgen", "run", RECIPE, "--cell", CELL, "--seed", "1", *[f"--vary={v}" for v in VARY]],
                          capture_output=True, text=True, cwd=ROOT, timeout=300)
    if done.returncode not in (0, 1):
        raise SystemExit(f"actgen run failed ({done.returncode}): {done.stderr[-800:]}")
    return time.perf_counter() - begun


def sweep(samples: int, jobs: int) -> tuple[float, float, list[str]]:
    """(wall seconds, the samples' own seconds summed, statuses)."""
    ran = Sweep(RECIPE, CELL, samples, 0, parse_vary(VARY), jobs=jobs).run()
    if len(ran["samples"]) != samples:
        raise SystemExit(f"sweep lost samples: {ran['lost']}")
    return ran["wall_seconds"], sum(s["wall_seconds"] for s in ran["samples"]), [s["status"] for s in ran["samples"]]


def main() -> int:
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 6
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(f"sweep of the demo assembly, {samples} samples, +-2 mm / +-2 deg; load average before: {load} ({os.cpu_count()} cores)")
    reference = single_run()
    one_wall, one_inner, one_status = sweep(samples, 1)
    two_wall, two_inner, two_status = sweep(samples, 2)
    if one_status != two_status:
        raise SystemExit("one and two workers disagree on the samples' outcomes")
    speedup = one_wall / two_wall
    overhead = (one_wall - one_inner) / samples
    print(f"  single actgen run (own process)     {reference:8.2f} s")
    print(f"  sweep, 1 worker                     {one_wall:8.2f} s  ({one_wall / samples:.2f} s per sample, samples' own time {one_inner / samples:.2f} s)")
    print(f"  sweep, 2 workers                    {two_wall:8.2f} s  ({two_wall / samples:.2f} s per sample)")
    print(f"  speed-up 2 workers / 1 worker       {speedup:8.2f} x   goal >= {SPEEDUP_GOAL}  {'ok' if speedup >= SPEEDUP_GOAL else 'MISSED'}")
    print(f"  overhead per sample                 {overhead:8.2f} s  = {overhead / reference:.1%} of one actgen run; goal < {OVERHEAD_GOAL:.0%}  "
          f"{'ok' if overhead / reference < OVERHEAD_GOAL else 'MISSED'}")
    print(f"  load average after: {', '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
