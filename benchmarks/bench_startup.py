"""``actgen validate`` of one small model file as a user runs it: a fresh process each time (issue 21,
goal < 120 ms wall on a quiet machine).

Figures are the median wall time (and CPU time, user + system) of N fresh processes. The floors,
measured in the same run and interleaved with the command so a busy machine moves both alike: a
bare ``python -c pass`` and ``python -c "import actgen"``. The goal line is the warm command (the
user cache holds the loaded file and the checks' result, as from the second run on); the cold
line (cache off: every import, every template compiled) is reported beside it.
Run: .venv/bin/python benchmarks/bench_startup.py [N]
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from goals import goal  # noqa: E402  (this folder is not a package)

GOAL_MS = 120.0
SMALL = ROOT / "activity_models" / "primitives" / "io.yaml"


def fresh(argv: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall s, CPU s) of one fresh process, its output discarded; it must succeed."""
    start = time.perf_counter()
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=ROOT)
    _pid, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    error = process.stderr.read() if process.stderr else b""
    assert os.waitstatus_to_exitcode(status) == 0, error.decode(errors="replace")[-2000:]
    return wall, usage.ru_utime + usage.ru_stime


def main() -> int:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    print(f"machine load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; median of {runs} fresh processes")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # a user's installed actgen has its bytecode
        warm = dict(env, ACTGEN_CACHE_DIR=cache)
        cold = dict(env, ACTGEN_CACHE="off")
        commands = {
            "pass": ([sys.executable, "-c", "pass"], env),
            "import": ([sys.executable, "-c", "import actgen"], env),
            "warm": ([sys.executable, "-m", "actgen", "validate", str(SMALL)], warm),
            "cold": ([sys.executable, "-m", "actgen", "validate", str(SMALL)], cold),
        }
        for argv, chosen in commands.values():  # bytecode written, cache filled
            fresh(argv, chosen)
        samples: dict[str, list[tuple[float, float]]] = {name: [] for name in commands}
        for _ in range(runs):
            for name, (argv, chosen) in commands.items():
                samples[name].append(fresh(argv, chosen))
    wall = {name: statistics.median(w for w, _c in s) for name, s in samples.items()}
    cpu = {name: statistics.median(c for _w, c in s) for name, s in samples.items()}
    small = SMALL.relative_to(ROOT)
    floor = f"{wall['pass'] * 1e3:.0f} ms python -c pass, {wall['import'] * 1e3:.0f} ms import actgen"
    goal(
        f"actgen validate {small}, warm cache (wall)",
        f"{wall['warm'] * 1e3:.0f} ms",
        floor,
        wall["warm"] / wall["pass"],
        f"< {GOAL_MS:.0f} ms",
        wall["warm"] * 1e3 < GOAL_MS,
    )
    goal(
        f"actgen validate {small}, warm cache (CPU)",
        f"{cpu['warm'] * 1e3:.0f} ms",
        f"{cpu['pass'] * 1e3:.0f} ms python -c pass",
        cpu["warm"] / max(cpu["pass"], 1e-3),
        "",
        None,
    )
    goal(
        f"actgen validate {small}, cache off (wall)",
        f"{wall['cold'] * 1e3:.0f} ms",
        floor,
        wall["cold"] / wall["pass"],
        "",
        None,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
