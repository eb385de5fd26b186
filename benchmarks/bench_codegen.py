"""Code generation speed: all four targets for the shipped library (goal < 1 s) and for a
generated 500-skill library. Run: .venv/bin/python benchmarks/bench_codegen.py

Times include the lowering, rendering, and the parse + structure check of every robot file.
Issue 21's goal is a ``GOAL`` line (``goals.py``): ``actgen generate`` of the 500 skills with all
four targets through the CLI, the parse check included, < 3 s wall on a quiet 2-core machine (the
robot targets are checked side by side in forked workers, ``codegen.fanout``, so the command's
CPU seconds, its workers' included and printed beside, exceed its wall time). Its floor, measured
the same way in the same run, is ``actgen validate`` of the same files: the loading every command
pays. A second line reports the command's CPU seconds (its workers' included) against the floor's:
the forks shorten the wall time, not the work a loaded CI machine does. On a shared machine under
load the wall figures grow with the load average printed.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from actgen.cell import load_cell  # noqa: E402
from actgen.codegen.generator import config_from_cell  # noqa: E402
from actgen.languages import generate  # noqa: E402
from actgen.library import Library  # noqa: E402

MODELS = ROOT / "activity_models"
CELL = MODELS / "cells" / "iiwa_cell.yaml"

def robot_skill(i: int) -> dict:
    return {
        "activity": f"grab_{i}",
        "layer": "skill",
        "doc": f"Generated robot skill {i}.",
        "parameters": [{"name": n, "type": "Pose"} for n in ("approach", "grip", "depart")],
        "outputs": [{"name": "ok", "type": "bool"}],
        "lanes": ["robot"],
        "nodes": [
            {"id": "start", "kind": "initial", "lane": "robot"},
            {"id": "a", "kind": "call", "lane": "robot", "behavior": "move_ptp", "args": {"target": "$approach"}},
            {"id": "g", "kind": "call", "lane": "robot", "behavior": "move_lin", "args": {"target": "$grip", "speed": 0.05}},
            {"id": "s", "kind": "call", "lane": "robot", "behavior": "vacuum_on"},
            {"id": "c", "kind": "call", "lane": "robot", "behavior": "wait_input", "args": {"input": "vacuum_ok"}},
            {"id": "d", "kind": "decision", "lane": "robot"},
            {"id": "lift", "kind": "call", "lane": "robot", "behavior": "move_lin", "args": {"target": "$depart"}},
            {"id": "rel", "kind": "call", "lane": "robot", "behavior": "vacuum_off"},
            {"id": "good", "kind": "final", "lane": "robot"},
            {"id": "bad", "kind": "final", "lane": "robot"},
        ],
        "flow": [["start", "a", "g", "s", "c", "d"], ["lift", "good"], ["rel", "bad"]],
        "edges": [
            {"from": "d", "to": "lift", "guard": "c.ok"},
            {"from": "d", "to": "rel", "guard": "else"},
            {"from": "c.ok", "to": "$ok"},
        ],
    }


def pc_skill(i: int) -> dict:
    return {
        "activity": f"find_grab_{i}",
        "layer": "skill",
        "doc": f"Generated localised skill {i}.",
        "parameters": [{"name": "wait_pose", "type": "Pose"}, {"name": "features", "type": "FeatureSet"}, {"name": "grip", "type": "Pose"}],
        "outputs": [{"name": "ok", "type": "bool"}],
        "lanes": ["task_controller", "robot", "vision"],
        "nodes": [
            {"id": "start", "kind": "initial", "lane": "task_controller"},
            {"id": "split", "kind": "fork", "lane": "task_controller"},
            {"id": "clear", "kind": "call", "lane": "robot", "behavior": "move_ptp", "args": {"target": "$wait_pose"}},
            {"id": "look", "kind": "call", "lane": "vision", "behavior": "localize_object", "args": {"features": "$features"}},
            {"id": "both", "kind": "join", "lane": "task_controller"},
            {"id": "world", "kind": "call", "lane": "task_controller", "behavior": "pose_in_frame", "args": {"local": "$grip"}},
            {"id": "grab", "kind": "call", "lane": "robot", "behavior": f"grab_{i}", "args": {"approach": "$wait_pose", "depart": "$wait_pose"}},
            {"id": "done", "kind": "final", "lane": "task_controller"},
        ],
        "flow": [["start", "split", "clear", "both"], ["split", "look", "both"], ["both", "world", "grab", "done"]],
        "edges": [
            {"from": "look.pose", "to": "world.frame"},
            {"from": "world.pose", "to": "grab.grip"},
            {"from": "grab.ok", "to": "$ok"},
        ],
    }


def big_library(folder: Path, robot_skills: int = 400, pc_skills: int = 100) -> Library:
    activities = [robot_skill(i) for i in range(robot_skills)] + [pc_skill(i) for i in range(pc_skills)]
    (folder / "big.yaml").write_text(yaml.safe_dump({"activities": activities}, sort_keys=False))
    library = Library.load([MODELS / "primitives", MODELS / "skills", folder / "big.yaml"])
    library.raise_for_errors()
    return library


def timed(fn, repeat: int = 3) -> tuple[float, float, object]:
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return times[0], min(times), result


def child(argv: list) -> tuple[float, float]:
    """Wall and CPU seconds (user + system, the command's workers included) of one command, which
    must succeed."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([str(a) for a in argv], cwd=ROOT, check=True, capture_output=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def cli_goal(folder: Path, activities: int) -> None:
    """``actgen generate`` of the big library through the CLI, against ``actgen validate`` of it."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from goals import goal

    actgen = Path(sys.executable).with_name("actgen")
    paths = [MODELS / "primitives", MODELS / "skills", folder / "big.yaml"]
    floor = min(child([actgen, "validate", *paths]) for _ in range(2))
    command = [actgen, "generate", *paths, "--target", "all", "--cell", CELL]
    runs = [child([*command, "--out", folder / f"out{k}"]) for k in range(3)]
    wall, cpu = min(runs)
    print(f"machine load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs; generate runs (wall, CPU): "
          + ", ".join(f"{w:.2f} s, {c:.2f} s" for w, c in runs))
    goal(f"codegen of 500 skills ({activities} activities) through the CLI, all targets, parse check, wall",
         f"{wall:.2f} s ({cpu:.2f} s CPU)", f"{floor[0]:.2f} s (actgen validate)", wall / floor[0], "< 3 s", wall < 3.0)
    cpus = min(c for _, c in runs)  # forks shorten the wall time, not the work: what a loaded CI machine pays
    goal("codegen of 500 skills through the CLI, CPU seconds (workers included), least of the runs",
         f"{cpus:.2f} s", f"{floor[1]:.2f} s CPU (actgen validate)", cpus / floor[1], "reported", None)


def main() -> None:
    config = lambda: config_from_cell(load_cell(CELL))  # noqa: E731
    shipped = Library.load(MODELS)
    first, best, result = timed(lambda: generate(shipped, config=config()))
    _, unchecked, _ = timed(lambda: generate(shipped, config=config(), check=False))
    size = sum(len(t) for t in result.files.values())
    print(f"shipped library ({len(shipped.activities)} activities), all 4 targets: first {first:.3f} s (incl. grammar and template compile), best {best:.3f} s with the parse check ({unchecked:.3f} s without); goal 1 s -> ratio {1.0 / best:.1f}; {size} bytes in {len(result.files)} files")
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        big = big_library(Path(tmp))
        load = time.perf_counter() - start
        first, best, result = timed(lambda: generate(big, config=config(), check=False), repeat=2)
        size = sum(len(t) for t in result.files.values())
        cases = len(__import__("json").loads(result.files["skill_table.json"])["skills"])
        print(f"generated library ({len(big.activities)} activities, {cases} selector cases), all 4 targets without the parse check: best {best:.3f} s; goal 5 s -> ratio {5.0 / best:.2f}; load {load:.2f} s (not counted); {size / 1e6:.1f} MB")
        cli_goal(Path(tmp), len(big.activities))


if __name__ == "__main__":
    main()
