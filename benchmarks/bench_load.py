"""The load path as a user meets it (issue 21 items 1-4): whole commands, measured against the floor.

The floor of every line is the plain ``json.loads`` of the same model written as JSON, measured in
the same run (in a fresh interpreter where the goal is a fresh command), so a busy machine moves
both figures alike. Figures are CPU seconds of the process (or of the child command) unless the
line says wall; the peak is the child's maximum resident set size.

Goals: 1000x50 library load + validate < 1 s; seq 100k ``simulate --json`` < 3 s end to end and
< 300 MiB peak; a second run of a command takes the compiled activity from the cache (its plan:
no load, no compile); the 12 MB indented-JSON model passes with a raised limit, at the cost of the
same model as block YAML (< 1.25x CPU and peak).
Run: .venv/bin/python benchmarks/bench_load.py  (``validate`` of one small file: bench_startup.py)
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
import tempfile
import time
from itertools import pairwise
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_LIBRARY_S = 1.0
GOAL_SIMULATE_S = 3.0
GOAL_SIMULATE_MIB = 300.0
GOAL_JSON_RATIO = 1.25  # the indented-JSON model against the same model as block YAML
LIBRARY_SIZE = (1000, 46)  # activities, actions each (+ initial, fork, join, final = 50 nodes)
SEQ_NODES = 100_000


def library_activity(index: int, actions: int) -> dict:
    half = actions // 2
    nodes = [{"id": "start", "kind": "initial", "lane": "robot"}, {"id": "split", "kind": "fork", "lane": "robot"}]
    nodes += [{"id": f"a{k}", "kind": "action", "lane": "robot" if k < half else "vision", "op": "noop", "duration": 0.5}
              for k in range(actions)]
    nodes += [{"id": "sync", "kind": "join", "lane": "robot"}, {"id": "done", "kind": "final", "lane": "robot"}]
    flow = [["start", "split", *[f"a{k}" for k in range(half)], "sync", "done"], ["split", *[f"a{k}" for k in range(half, actions)], "sync"]]
    return {"activity": f"gen_{index}", "layer": "primitive", "doc": f"generated activity {index}",
            "parameters": [{"name": "speed", "type": "float", "default": 1.0}], "lanes": ["robot", "vision"],
            "nodes": nodes, "flow": flow}


def sequential(n: int) -> dict:
    ids = ["start", *[f"a{i}" for i in range(n)], "done"]
    nodes = [{"id": "start", "kind": "initial", "lane": "l"}, *[{"id": f"a{i}", "kind": "action", "op": "w", "lane": "l"} for i in range(n)],
             {"id": "done", "kind": "final", "lane": "l"}]
    return {"activities": [{"activity": "seq", "layer": "primitive", "lanes": ["l"], "nodes": nodes,
                            "edges": [{"from": a, "to": b} for a, b in pairwise(ids)]}]}


def flow_yaml(document: dict) -> str:
    """Block YAML whose list items are one-line flow mappings (how big generated models look)."""
    lines: list[str] = []

    def scalar(value: object) -> str:
        return json.dumps(value) if not isinstance(value, str) else value

    def item(value: object) -> str:
        if isinstance(value, dict):
            return "{" + ", ".join(f"{k}: {item(v)}" for k, v in value.items()) + "}"
        if isinstance(value, list):
            return "[" + ", ".join(item(v) for v in value) + "]"
        return scalar(value)

    def block(mapping: dict, indent: str, first: str = "") -> None:
        lead = first
        for key, value in mapping.items():
            if isinstance(value, list) and value and isinstance(value[0], (dict, list)):
                lines.append(f"{lead}{key}:")
                for entry in value:
                    if isinstance(entry, dict) and any(isinstance(v, list) and v and isinstance(v[0], dict) for v in entry.values()):
                        block(entry, indent + "  ", first=indent + "- ")
                    else:
                        lines.append(f"{indent}- {item(entry)}")
            else:
                lines.append(f"{lead}{key}: {item(value)}")
            lead = indent

    block(document, "")
    return "\n".join(lines) + "\n"


# Starts the command and reports its own rusage: a process forked from this one would report this
# process's peak if larger (Linux keeps the old memory's high-water mark across exec, and the
# in-process phases make this process 600 MiB), so each command is started by this small launcher.
LAUNCHER = (
    "import os, subprocess, sys, time; start = time.perf_counter(); p = subprocess.Popen(sys.argv[2:]); "
    "_p, status, u = os.wait4(p.pid, 0); "
    "open(sys.argv[1], 'w').write(repr((time.perf_counter() - start, u.ru_utime + u.ru_stime, u.ru_maxrss))); "
    "sys.exit(os.waitstatus_to_exitcode(status))"
)


def child(argv: list[str], env: dict | None = None) -> tuple[float, float, float, subprocess.CompletedProcess]:
    """(wall s, CPU s, peak MiB, result) of one fresh process: its own rusage (``wait4``, taken by
    ``LAUNCHER``), since the maximum resident size of RUSAGE_CHILDREN is that of the largest child
    so far, and that of a child of this process at least this process's peak."""
    with tempfile.NamedTemporaryFile("r", suffix=".usage") as usage:
        done = subprocess.run([sys.executable, "-c", LAUNCHER, usage.name, *argv], capture_output=True, text=True,
                              env={**os.environ, **(env or {})}, cwd=ROOT)
        wall, cpu, peak_kib = ast.literal_eval(usage.read())
    return wall, cpu, peak_kib / 1024, subprocess.CompletedProcess(argv, done.returncode, done.stdout, done.stderr)


def actgen(*args: str, env: dict | None = None) -> tuple[float, float, float, subprocess.CompletedProcess]:
    return child([sys.executable, "-m", "actgen", *args], env)


def json_floor(paths: list[Path]) -> float:
    """CPU seconds of ``json.loads`` of ``paths`` in this process (best of 3)."""
    best = float("inf")
    for _ in range(3):
        start = time.process_time()
        for path in paths:
            json.loads(path.read_bytes())
        best = min(best, time.process_time() - start)
    return best


def fresh_json_floor(path: Path) -> tuple[float, float, float]:
    """(wall s, CPU s, peak MiB) of a fresh interpreter that only ``json.loads`` ``path``."""
    wall, cpu, peak, done = child([sys.executable, "-c", f"import json; json.loads(open({str(path)!r}, 'rb').read())"])
    assert done.returncode == 0, done.stderr
    return wall, cpu, peak


def line(label: str, figure: str, floor: str, ratio: float, goal: str, met: bool | None) -> None:
    """One ``GOAL |`` line (``goals.goal``): the figure, its floor from this run, their ratio."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from goals import goal as goal_line

    goal_line(label, figure, floor, ratio, goal or "-", met)


def bench_library(tmp: Path, env: dict) -> None:
    from actgen.library import Library

    count, actions = LIBRARY_SIZE
    yaml_dir, json_dir = tmp / "library", tmp / "library_json"
    yaml_dir.mkdir()
    json_dir.mkdir()
    for index in range(count):
        data = library_activity(index, actions)
        (yaml_dir / f"gen_{index:04d}.yaml").write_text(flow_yaml(data))
        (json_dir / f"gen_{index:04d}.json").write_text(json.dumps(data))
    floor = json_floor(sorted(json_dir.iterdir()))
    best = float("inf")
    os.environ["ACTGEN_CACHE"] = "off"  # the cold path: parse and check every file
    for _ in range(3):
        start = time.process_time()
        library = Library.load(yaml_dir)
        best = min(best, time.process_time() - start)
        assert len(library.activities) == count and library.ok, library.diagnostics[:3]
    del os.environ["ACTGEN_CACHE"]
    print(f"library {count}x{actions + 4}: {count * (actions + 4):,} nodes, {sum(f.stat().st_size for f in yaml_dir.iterdir()) / 1e6:.1f} MB YAML")
    line("load + validate (in process, cold)", f"{best:.3f} s", f"{floor:.3f} s", best / floor, f"< {GOAL_LIBRARY_S} s", best < GOAL_LIBRARY_S)
    actgen("validate", str(yaml_dir), env=env)  # fill the cache
    _wall, cpu, _peak, done = actgen("validate", str(yaml_dir), env=env)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    line("actgen validate DIR (warm cache, CPU)", f"{cpu:.3f} s", f"{floor:.3f} s", cpu / floor, f"< {GOAL_LIBRARY_S} s", cpu < GOAL_LIBRARY_S)


def bench_simulate(tmp: Path, env: dict) -> None:
    document = sequential(SEQ_NODES)
    model = tmp / "seq100k.yaml"
    model.write_text(flow_yaml(document))
    as_json = tmp / "seq100k.json"
    as_json.write_text(json.dumps(document))
    f_wall, f_cpu, f_peak = fresh_json_floor(as_json)
    print(f"seq {SEQ_NODES:,}: {model.stat().st_size / 1e6:.1f} MB YAML; floor: a fresh python doing json.loads of the same "
          f"model as JSON ({f_wall:.2f} s wall, {f_cpu:.2f} s CPU, {f_peak:.0f} MiB)")
    cold = {**env, "ACTGEN_CACHE": "off"}
    wall, cpu, peak, done = actgen("simulate", str(model), "--json", env=cold)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout)["steps"] == SEQ_NODES + 2
    line("simulate --json, end to end (wall)", f"{wall:.2f} s", f"{f_wall:.2f} s", wall / f_wall, f"< {GOAL_SIMULATE_S} s", wall < GOAL_SIMULATE_S)
    line("simulate --json, end to end (CPU)", f"{cpu:.2f} s", f"{f_cpu:.2f} s", cpu / f_cpu, f"< {GOAL_SIMULATE_S} s", cpu < GOAL_SIMULATE_S)
    line("  per node (CPU)", f"{cpu / SEQ_NODES * 1e6:.1f} us", f"{f_cpu / SEQ_NODES * 1e6:.1f} us", cpu / f_cpu, "< 30 us",
         cpu / SEQ_NODES * 1e6 < 30)
    line("simulate --json, peak memory", f"{peak:.0f} MiB", f"{f_peak:.0f} MiB", peak / f_peak, f"< {GOAL_SIMULATE_MIB:.0f} MiB",
         peak < GOAL_SIMULATE_MIB)
    actgen("simulate", str(model), "--json", env=env)  # fill the cache
    _wall, cpu, peak, done = actgen("simulate", str(model), "--json", env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    line("simulate --json, second run (cache, CPU)", f"{cpu:.2f} s", f"{f_cpu:.2f} s", cpu / f_cpu, f"< {GOAL_SIMULATE_S} s", cpu < GOAL_SIMULATE_S)
    line("  second run, peak memory", f"{peak:.0f} MiB", f"{f_peak:.0f} MiB", peak / f_peak, f"< {GOAL_SIMULATE_MIB:.0f} MiB",
         peak < GOAL_SIMULATE_MIB)
    phases(model)
    warm_phases(model, env["ACTGEN_CACHE_DIR"])


def phases(model: Path) -> None:
    """Where the CPU of ``simulate --json`` goes, phase by phase, in this process (least of 3;
    reported, no goal): the first place to look when the end-to-end line moves."""
    import gc

    from actgen.gcpause import paused_gc

    best: dict[str, float] = {}
    for _ in range(3):
        with paused_gc(freeze=True):  # as the command runs
            for label, seconds in _phase_round(model).items():
                best[label] = min(best.get(label, float("inf")), seconds)
        gc.collect()
    best["build nodes and edges"] = best.pop("read + build") - best["read YAML (bulk read, events)"]
    print("where the time goes (CPU, in process, least of 3): " + ", ".join(f"{k} {v:.3f} s" for k, v in best.items()))


def _phase_round(model: Path) -> dict[str, float]:
    """One pass of the command's phases, each timed alone (CPU seconds)."""
    import io

    from actgen.cli.output import print_json
    from actgen.cli.simulate import judge
    from actgen.library import Library
    from actgen.loaders.yaml_loader import load_yaml
    from actgen.loaders.yaml_tree import load_tree, read_text
    from actgen.model.wellformed import check_activity
    from actgen.semantics import DefaultDevices, compiled, execute
    from actgen.semantics.steps import steps_of

    data, path, spent = model.read_bytes(), str(model), {}

    def timed(label: str, work, *args, **options):
        start = time.process_time()
        value = work(*args, **options)
        spent[label] = time.process_time() - start
        return value

    timed("read YAML (bulk read, events)", load_tree, path, read_text(path, data), plain_items=True)
    result = timed("read + build", load_yaml, path, data)
    activity = result.activities[0]
    timed("single-activity checks", check_activity, activity)
    library = Library.from_activities(result.activities)
    compiled._COMPILED.clear()  # noqa: SLF001 - compiled afresh, as a fresh command does (from the columns)
    timed("step closures", steps_of, timed("compile", compiled.compiled, activity))
    run = timed("run (the loop and the result)", execute, library, activity.name, devices=DefaultDevices())
    payload = {**run.to_json(lazy_events=True), **judge(library, run, "timing")}
    timed("JSON output", print_json, payload, io.StringIO())
    compiled._COMPILED.clear()  # noqa: SLF001
    return spent


def warm_phases(model: Path, cache: str) -> None:
    """Where the CPU of the second ``simulate --json`` goes (its plan from the cache: no load), in
    this process, least of 3 (reported, no goal)."""
    import argparse
    import gc
    import io

    from actgen.cli import simulate_plan
    from actgen.cli.output import print_json
    from actgen.gcpause import paused_gc
    from actgen.semantics import DefaultDevices
    from actgen.semantics.compiled import compiled
    from actgen.semantics.executor import run_compiled
    from actgen.semantics.steps import steps_of

    os.environ["ACTGEN_CACHE_DIR"] = cache
    args = argparse.Namespace(paths=[str(model)], input=[], inputs=None, sample_inputs=False, gantt=None, html=None,
                              devices="timing", activity=None)
    best: dict[str, float] = {}
    for _ in range(3):
        spent: dict[str, float] = {}
        with paused_gc(freeze=True):
            start = time.process_time()
            key = simulate_plan.key_of(args)
            spent["key (read and hash the files)"] = time.process_time() - start
            start = time.process_time()
            plan = simulate_plan.cached_plan(key, args.paths)
            form = compiled(plan.activities[plan.name])
            spent["read and decode the plan"] = time.process_time() - start
            start = time.process_time()
            steps_of(form)
            spent["step closures"] = time.process_time() - start
            start = time.process_time()
            result = run_compiled(form, plan.activities, plan.params, DefaultDevices())
            spent["run"] = time.process_time() - start
            start = time.process_time()
            print_json(result.to_json(lazy_events=True), io.StringIO())
            spent["JSON output"] = time.process_time() - start
        for label, seconds in spent.items():
            best[label] = min(best.get(label, float("inf")), seconds)
        gc.collect()
    del os.environ["ACTGEN_CACHE_DIR"]
    print("second run (CPU, in process, least of 3): " + ", ".join(f"{k} {v:.3f} s" for k, v in best.items()))


def bench_big_json(tmp: Path, env: dict) -> None:
    document = sequential(SEQ_NODES)
    for node in document["activities"][0]["nodes"]:
        node.pop("lane")
    model = tmp / "seq100k_indented.yaml"
    model.write_text(json.dumps(document, indent=1))
    _f_wall, f_cpu, f_peak = fresh_json_floor(model)
    size = model.stat().st_size
    cold = {**env, "ACTGEN_CACHE": "off"}
    _w, _c, _p, refused = actgen("simulate", str(model), "--json", env=cold)
    assert refused.returncode == 2 and "--max-bytes" in refused.stderr + refused.stdout, refused.stderr[-500:]
    # simulate, not validate: validate's code-generation preflight refuses 100,000 items on its own
    _wall, cpu, peak, done = actgen("simulate", str(model), "--json", "--max-bytes", "16M", env=cold)
    assert done.returncode == 0, done.stderr[-2000:]
    # a tool's JSON export is read as fast as the same model written as block YAML (loaders/yaml_json.py)
    as_yaml = tmp / "seq100k_nolane.yaml"
    as_yaml.write_text(flow_yaml(document))
    _w, y_cpu, y_peak, same = actgen("simulate", str(as_yaml), "--json", env=cold)
    assert same.returncode == 0 and same.stdout.replace(str(as_yaml), str(model)) == done.stdout, same.stderr[-2000:]
    for _ in range(2):  # least of 3 interleaved pairs: one pair may straddle the machine's speed change
        _w, again, _p, _d = actgen("simulate", str(model), "--json", "--max-bytes", "16M", env=cold)
        _w, y_again, _p, _d = actgen("simulate", str(as_yaml), "--json", env=cold)
        cpu, y_cpu = min(cpu, again), min(y_cpu, y_again)
    print(f"indented JSON model, {size / 1e6:.1f} MB: refused by the default limit with the hint, then (least of 3)")
    line("simulate --json --max-bytes 16M (CPU)", f"{cpu:.2f} s", f"{f_cpu:.2f} s", cpu / f_cpu, "", None)
    line("  peak memory", f"{peak:.0f} MiB", f"{f_peak:.0f} MiB", peak / f_peak, "", None)
    line("  against the same model as YAML (CPU)", f"{cpu:.2f} s", f"YAML {y_cpu:.2f} s", cpu / y_cpu, "< x1.25",
         cpu / y_cpu < GOAL_JSON_RATIO)
    line("  against the same model as YAML (peak)", f"{peak:.0f} MiB", f"YAML {y_peak:.0f} MiB", peak / y_peak, "< x1.25",
         peak / y_peak < GOAL_JSON_RATIO)


def main() -> int:
    print(f"machine load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        env = {"ACTGEN_CACHE_DIR": str(tmp / "cache"), "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
        bench_library(tmp, env)
        bench_simulate(tmp, env)
        bench_big_json(tmp, env)
    return 0


if __name__ == "__main__":
    sys.exit(main())
