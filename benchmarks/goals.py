"""One line per speed goal, the same shape in every benchmark, so ``make bench`` can list them all.

A goal line carries the figure, the floor it is compared with (measured in the same run: the plain
``json.loads`` of the same file for a load, the brute-force or previous method for the verifier,
the bare library import for a command), their ratio, the goal and whether it is met:

    GOAL | verify FJ(1024,5) deadlock | 0.312 s | floor 0.048 s: build the net | x6.5 | < 1 s | met

``benchmarks/run_all.py`` collects these lines from every benchmark's output (and lines of the form
``... goal ... met`` / ``NOT met`` from benchmarks that print their own table) into the summary.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

PREFIX = "GOAL |"


def seconds(value: float) -> str:
    """A duration as people read it: ms below a second."""
    return f"{value * 1000:.1f} ms" if value < 1 else f"{value:.2f} s"


def goal(name: str, figure: str, floor: str, ratio: float | None, target: str, met: bool | None) -> str:
    """Print (and return) one goal line; ``met`` None means reported only (no pass/fail)."""
    verdict = "reported" if met is None else ("met" if met else "NOT met")
    if ratio is None:
        ratio_text = "-"
    elif ratio < 0.5:
        ratio_text = f"x1/{1 / ratio:,.0f}"
    else:
        ratio_text = f"x{ratio:,.0f}" if ratio >= 100 else f"x{ratio:.2f}"
    line = f"{PREFIX} {name} | {figure} | floor {floor} | {ratio_text} | {target} | {verdict}"
    print(line, flush=True)
    return line


def process_cpu(argv: list[str], env: dict[str, str], cwd: Path) -> float:
    """CPU seconds (user + system) of one fresh process, which must succeed: what a command costs
    without the measuring process's own time in it."""
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=cwd)
    error = process.stderr.read() if process.stderr else b""  # read first: a full pipe would stall the child
    _pid, status, usage = os.wait4(process.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, error.decode(errors="replace")[-2000:]
    return usage.ru_utime + usage.ru_stime
