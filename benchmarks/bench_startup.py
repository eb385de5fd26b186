"""``actgen validate`` of one small model file as a user runs it: a fresh process each time (issue 21,
goal < 120 ms wall on a quiet machine).

Figures are the median wall time (and CPU time, user + system) of N fresh processes. The floors,
measured in the same run and interleaved with the command so a busy machine moves both alike: a
bare ``python -c pass`` and ``python -c "import actgen"``. The goal line is the warm command (the
user cache holds the loaded file and the checks' result, as from the second run on); the cold
line (cache off: every import, every template compiled) is reported beside it.

Two more goals for hostile input (once timed asserts in tests/foundation/test_bad_input.py, which
keep asserting the refusals): ``validate`` of a YAML alias bomb and of a 20 MB model file each
exits 2 within 2 s of CPU, against the same run's cache-off ``validate`` of the small file (a
refusal should cost no more than a fresh command).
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


GOAL_REFUSED_S = 2.0


def refused(argv: list[str], env: dict[str, str]) -> float:
    """CPU seconds of one fresh process that must refuse its input (exit 2)."""
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=ROOT)
    _pid, status, usage = os.wait4(process.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 2, f"{argv}: exit {os.waitstatus_to_exitcode(status)}, not 2"
    return usage.ru_utime + usage.ru_stime


def hostile_files(folder: Path) -> dict[str, Path]:
    """The alias bomb (nine levels of nine aliases) and a 20 MB model file of tests/foundation."""
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    bomb = folder / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    big = folder / "big.yaml"
    chunk = "  - {activity: x, layer: primitive, doc: '" + "y" * 200 + "'}\n"
    big.write_text("activities:\n" + chunk * (20_000_000 // len(chunk)))
    return {"a YAML alias bomb": bomb, "a 20 MB model file": big}


def hostile_goals(env: dict[str, str], runs: int) -> None:
    cold = dict(env, ACTGEN_CACHE="off")
    validate = [sys.executable, "-m", "actgen", "validate"]
    with tempfile.TemporaryDirectory() as folder:
        for name, path in hostile_files(Path(folder)).items():
            cpu = statistics.median(refused([*validate, str(path)], cold) for _ in range(runs))
            floor = statistics.median(fresh([*validate, str(SMALL)], cold)[1] for _ in range(runs))
            goal(f"actgen validate refuses {name} (exit 2, CPU)", f"{cpu:.2f} s",
                 f"{floor:.2f} s validate {SMALL.name}, cache off", cpu / floor, f"< {GOAL_REFUSED_S:g} s",
                 cpu < GOAL_REFUSED_S)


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
    hostile_goals(env, max(3, runs // 3))
    return 0


if __name__ == "__main__":
    sys.exit(main())
