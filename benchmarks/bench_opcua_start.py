"""OPC UA server start: the standard address space from the shelf in the user cache, against
asyncua's normal init, measured in the same run.
Run: .venv/bin/python benchmarks/bench_opcua_start.py [RUNS]

Each figure is the minimum CPU (user + system) of fresh processes: ``floor`` imports asyncua and
actgen's server module and does nothing; ``normal`` adds ``Server().init()`` (asyncua builds its
~6000 standard nodes); ``shelf`` adds ``nodeshelf.initialised(Server)`` on a warm shelf
(serve/opcua/nodeshelf.py). The goal is on what the shelved init adds to the floor."""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from goals import goal, process_cpu, seconds  # noqa: E402  (this folder is not a package)

GOAL_S = 0.4
SCRIPT = """
import asyncio, sys
from asyncua import Server
from actgen.serve.opcua import nodeshelf
mode = sys.argv[1]
if mode == "normal":
    asyncio.run(Server().init())
elif mode == "shelf":
    asyncio.run(nodeshelf.initialised(Server))
    assert nodeshelf.STATS["hit"] == 1 or sys.argv[2:] == ["fill"], dict(nodeshelf.STATS)
"""


def cpu(argv: list[str], env: dict[str, str]) -> float:
    """CPU seconds of one fresh process in the repository's root (``goals.process_cpu``)."""
    return process_cpu(argv, env, ROOT)


def main() -> int:
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(f"machine load average {os.getloadavg()[0]:.2f}; minimum CPU of {runs} fresh processes")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])
        env = dict(os.environ, PYTHONPATH=path, ACTGEN_CACHE_DIR=str(Path(tmp) / "cache"))
        env.pop("ACTGEN_CACHE", None)
        command = [sys.executable, "-c", SCRIPT]
        cpu([*command, "shelf", "fill"], env)  # the first start writes the shelf
        samples: dict[str, list[float]] = {"floor": [], "normal": [], "shelf": []}
        for _ in range(runs):
            for mode in samples:
                samples[mode].append(cpu([*command, mode], env))
    best = {mode: min(values) for mode, values in samples.items()}
    floor = f"{seconds(best['floor'])} imports only"
    normal, shelved = best["normal"] - best["floor"], best["shelf"] - best["floor"]
    goal("OPC UA server init, asyncua's normal build (CPU)", seconds(normal), floor, None, "reference", None)
    goal(
        "OPC UA server init, standard nodes from the shelf (CPU)",
        seconds(shelved),
        floor,
        shelved / normal if normal > 0 else None,
        f"< {seconds(GOAL_S)}",
        shelved < GOAL_S,
    )
    return 0 if shelved < GOAL_S else 1


if __name__ == "__main__":
    sys.exit(main())
