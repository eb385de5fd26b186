"""What ``actgen run``'s check of the recipe in its cell adds to a dry run (goal: < 0.15 s CPU).

A dry run checks the recipe in its own cell (the model tree's cell file of its ``cell`` name):
the nominal poses against the parts' starts and, on a 6-axis arm, every linear motion sampled
through inverse kinematics, whose findings the user cache keeps. Figures are the minimum CPU
time (user + system) of N fresh processes, interleaved so a busy machine moves all alike:

- floor: the shipped assembly recipe renamed to a cell the model tree does not have (no check);
- shipped: the shipped assembly recipe as it is (its cell, the iiwa, has 7 axes: nominal poses only);
- KR 6 warm: the same recipe written for the KR 6 cell, the motion check's findings in the cache
  (every run after the first): the goal line;
- KR 6 cold: the same with the cache off (scipy and kinematics imported, the motions sampled).

Run: .venv/bin/python benchmarks/bench_run_checks.py [N]
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from goals import goal, process_cpu, seconds  # noqa: E402  (this folder is not a package)

GOAL_S = 0.15
MODELS = ROOT / "activity_models"
ASSEMBLY = MODELS / "recipes" / "assembly.json"


def cpu(argv: list[str], env: dict[str, str]) -> float:
    """CPU seconds of one fresh process in the repository's root (``goals.process_cpu``)."""
    return process_cpu(argv, env, ROOT)


def recipe_for(folder: Path, cell: str) -> Path:
    document = json.loads(ASSEMBLY.read_text())
    document["cell"] = cell
    path = folder / f"assembly_{cell}.json"
    path.write_text(json.dumps(document, indent=2))
    return path


def main() -> int:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 7
    print(f"machine load average {os.getloadavg()[0]:.2f}; minimum CPU of {runs} fresh processes")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
        warm = dict(env, ACTGEN_CACHE_DIR=str(folder / "cache"))
        cold = dict(env, ACTGEN_CACHE="off")
        run = [sys.executable, "-m", "actgen", "run"]
        tail = ["--cell", "dry", "--library", str(MODELS)]
        commands = {
            "floor": ([*run, str(recipe_for(folder, "not_in_the_tree")), *tail], warm),
            "shipped": ([*run, str(ASSEMBLY), *tail], warm),
            "warm": ([*run, str(recipe_for(folder, "kr6_suction_cell")), *tail], warm),
            "cold": ([*run, str(recipe_for(folder, "kr6_suction_cell")), *tail], cold),
        }
        for argv, chosen in commands.values():  # bytecode written, caches filled
            cpu(argv, chosen)
        samples: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(runs):
            for name, (argv, chosen) in commands.items():
                samples[name].append(cpu(argv, chosen))
    best = {name: min(values) for name, values in samples.items()}
    floor = f"{seconds(best['floor'])} run --cell dry without a cell check"
    added = best["warm"] - best["floor"]
    goal(
        "run --cell dry, assembly recipe for the KR 6: what the cell check adds, warm cache (CPU)",
        seconds(added),
        floor,
        best["warm"] / best["floor"],
        f"< {seconds(GOAL_S)}",
        added < GOAL_S,
    )
    goal(
        "run --cell dry, the shipped assembly recipe (iiwa: nominal poses only): what the check adds (CPU)",
        seconds(best["shipped"] - best["floor"]),
        floor,
        best["shipped"] / best["floor"],
        f"< {seconds(GOAL_S)}",
        best["shipped"] - best["floor"] < GOAL_S,
    )
    goal(
        "run --cell dry, assembly recipe for the KR 6: what the cell check adds, cache off (CPU)",
        seconds(best["cold"] - best["floor"]),
        floor,
        best["cold"] / best["floor"],
        "",
        None,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
