"""Cross-check actgen's soundness verdicts against pm4py's Woflan through the PNML export (opt-in).

pm4py is AGPL, so actgen never imports it and it is in no extra of ``pyproject.toml``: it lives in
its own virtual environment (``.venv-pm4py/`` at the repository root, gitignored, created from PyPI
on first use) and runs in a subprocess that reads the PNML files actgen wrote. ``bench_verify.py
--pm4py`` uses the same pieces to time Woflan on FJ(N, M).

Run: ``.venv/bin/python benchmarks/crosscheck_pm4py.py [--models N] [--timeout S] [--venv DIR]``.
It exports the hand-written models of ``tests/verify/data``, FJ(3,2) in its four variants and
random models (the seeded generator of ``tests/verify/conftest.py``), asks Woflan whether each is
a sound workflow net and compares with ``actgen verify``. Exit 0 when every model
Woflan could judge agrees, 1 on any disagreement (each one printed), 2 when pm4py cannot be set up.

What is compared: Woflan judges workflow nets only (one source place, one sink place, every node
on a path between them), so models ending in flow finals, or with an accept waiting from the
start, are counted but not compared. Lanes are not in the P/T net, so ``lane_conflict`` findings
are left out of actgen's side. Models with calls are skipped: the PNML summarises every call as one
transition, while ``actgen verify`` inlines a callee that is not sound.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import queue
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Iterable, Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_VENV = ROOT / ".venv-pm4py"
PM4PY = "pm4py==2.7.23.11"  # the release the figures in docs/verification.md were measured with
PREFIX = "WOFLAN "
SETUP_SECONDS = 120.0  # allowed for pm4py's import and a PNML parse before the timed check starts
NOT_IN_PT_NET = {"lane_conflict"}

# Run by the pm4py interpreter: one JSON line per PNML file named on the command line. It is what
# pm4py.check_soundness does (build Woflan's object, run its steps, stop at the first failure),
# minus the deprecation warning, keeping Woflan's last diagnostic message as the reason.
WORKER = r"""
import json, sys, time, warnings
warnings.simplefilter("ignore")
import pm4py
from pm4py.algo.analysis.woflan import algorithm as woflan
from pm4py.objects.petri_net.obj import Marking
for path in sys.argv[1:]:
    try:
        net, im, _ = pm4py.read_pnml(path)
        fm = Marking({p: 1 for p in net.places if p.name == "o"})
        print("WOFLAN " + json.dumps({"started": path}), flush=True)
        cpu, wall = time.process_time(), time.perf_counter()
        check = woflan.woflan(net, im, fm, print_diagnostics=False)
        sound = bool(woflan.step_1(check, return_asap_when_unsound=True))
        result = {"sound": sound, "cpu": time.process_time() - cpu, "wall": time.perf_counter() - wall,
                  "workflow_net": "Petri Net is a workflow net." in check.diagnostic_messages,
                  "reason": (check.diagnostic_messages or [""])[-1]}
    except Exception as error:
        result = {"error": f"{type(error).__name__}: {error}"}
    print("WOFLAN " + json.dumps(dict(result, file=path)), flush=True)
"""


class Pm4pyUnavailable(RuntimeError):
    """pm4py could not be installed or started in its own environment."""


class Pm4pyTimeout(TimeoutError):
    """Woflan did not answer on ``file`` within the time allowed."""

    def __init__(self, file: str, seconds: float):
        super().__init__(f"pm4py took more than {seconds:.0f} s on {file}")
        self.file = file


def pm4py_python(venv: Path = DEFAULT_VENV) -> Path:
    """The interpreter of a venv that holds pm4py, created with ``venv`` and pip on first use."""
    python = venv / "bin" / "python"
    if python.exists() and _has_pm4py(python):
        return python
    print(f"setting up pm4py in {venv} (python -m venv, pip install {PM4PY}; a minute or two) ...", flush=True)
    steps = ([sys.executable, "-m", "venv", str(venv)], [str(python), "-m", "pip", "install", "-q", PM4PY])
    for step in steps:
        done = subprocess.run(step, check=False, capture_output=True, text=True)
        if done.returncode != 0:
            raise Pm4pyUnavailable(f"{' '.join(step)} failed: {done.stderr.strip()[-500:]}")
    if not _has_pm4py(python):
        raise Pm4pyUnavailable(f"pm4py does not import in {venv}")
    return python


def _has_pm4py(python: Path) -> bool:
    return subprocess.run([str(python), "-c", "import pm4py"], check=False, capture_output=True).returncode == 0


def woflan(python: Path, files: Iterable[Path], timeout: float) -> Iterator[dict]:
    """Woflan's verdict on each PNML file, in order, from one pm4py subprocess.

    Each result has ``file``, ``sound``, ``workflow_net``, ``reason`` and the ``cpu``/``wall``
    seconds of the check alone (pm4py's import and the PNML parse not counted), or ``error``. Raises
    ``Pm4pyTimeout`` when the check of one file takes longer than ``timeout`` seconds (pm4py's
    import and the parse get ``SETUP_SECONDS`` more); the worker is then killed.
    """
    files = [str(f) for f in files]
    with tempfile.TemporaryFile("w+") as errors:
        process = subprocess.Popen([str(python), "-c", WORKER, *files], stdout=subprocess.PIPE, stderr=errors, text=True)
        lines: queue.Queue[str] = queue.Queue()
        threading.Thread(target=_pump, args=(process.stdout, lines), daemon=True).start()
        try:
            for name in files:
                yield _next_result(lines, name, timeout, errors)
        finally:
            process.kill()
            process.wait()


def _next_result(lines: queue.Queue, name: str, timeout: float, errors) -> dict:
    """The worker's next verdict; the clock restarts when it says the timed check has started."""
    deadline = time.monotonic() + SETUP_SECONDS
    while True:
        try:
            line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            raise Pm4pyTimeout(name, timeout) from None
        if not line:
            errors.seek(0)
            raise Pm4pyUnavailable(f"pm4py worker ended early: {errors.read().strip()[-500:]}")
        if line.startswith(PREFIX):
            message = json.loads(line[len(PREFIX):])
            if "started" not in message:
                return message
            deadline = time.monotonic() + timeout


def _pump(stream, lines: queue.Queue) -> None:
    """Move the worker's output lines into ``lines``, then an empty string at its end."""
    for line in stream:
        lines.put(line)
    lines.put("")


def _random_library():
    """The seeded random-model generator of the verifier tests (one source of random models)."""
    spec = importlib.util.spec_from_file_location("verify_conftest", ROOT / "tests" / "verify" / "conftest.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.random_library


def actgen_side(library, activity: str) -> tuple[str, set[str]]:
    """actgen's verdict on ``activity`` restricted to what a P/T net can show, and its finding kinds."""
    from actgen.verify import verify_activity

    result = verify_activity(library, activity, "auto", 200_000, guards="free")  # PNML has no data: compare free choice
    kinds = {f.kind for f in result.findings}
    if result.verdict == "inconclusive":
        return "inconclusive", kinds
    return ("unsound" if kinds - NOT_IN_PT_NET else "sound"), kinds


def cases(count: int) -> Iterator[tuple[str, object, str]]:
    """(label, library, activity): the hand-written models, FJ(3,2) and its broken variants, then
    ``count`` random models."""
    from bench_verify import VARIANTS, fork_join

    from actgen.library import Library

    for variant in VARIANTS:
        yield f"FJ(3,2) {variant}", fork_join(3, 2, variant), "fj"
    for path in sorted((ROOT / "tests" / "verify" / "data").glob("*.yaml")):
        library = Library.load(path)
        for name, activity in library.activities.items():
            if not any(node.kind.value == "call" for node in activity.nodes):
                yield f"{path.name}:{name}", library, name
    random_library = _random_library()
    seed = found = 0
    while found < count:
        library = random_library(seed)
        if library is not None and "callee" not in library.activities:
            found += 1
            yield f"seed {seed}", library, "main"
        seed += 1


def _judge_all(python: Path, files: list[str], timeout: float) -> Iterator[dict]:
    """Woflan on every file; one that times out is reported as such and the worker restarted."""
    while files:
        try:
            for result in woflan(python, files, timeout):
                files = files[1:]
                yield result
        except Pm4pyTimeout as slow:
            files = files[1:]
            yield {"file": slow.file, "timeout": True}


def _outcome(verdict: str, result: dict) -> str:
    """How one model's two verdicts compare: a tally key."""
    if result.get("timeout"):
        return "timeout"
    if "error" in result:
        return "pm4py error"
    if not result["workflow_net"]:
        return "not a workflow net"
    return f"agree {verdict}" if (verdict == "sound") == result["sound"] else "DISAGREE"


def crosscheck(python: Path, count: int, timeout: float, folder: Path) -> int:
    """Compare the hand-written and ``count`` random models; print a summary and every mismatch."""
    from actgen.verify.pnml import export_pnml

    models: dict[str, tuple[str, str, set[str]]] = {}
    for number, (label, library, activity) in enumerate(cases(count)):
        verdict, kinds = actgen_side(library, activity)
        if verdict != "inconclusive":
            models[str(export_pnml(library, activity, folder / f"m{number}.pnml"))] = (label, verdict, kinds)
    print(f"{len(models)} models exported (hand-written ones and FJ(3,2), then {count} random ones without calls); asking Woflan ...", flush=True)
    tally = dict.fromkeys(("agree sound", "agree unsound", "DISAGREE", "not a workflow net", "pm4py error", "timeout"), 0)
    unsound_kinds: Counter[str] = Counter()
    began = time.perf_counter()
    for result in _judge_all(python, list(models), timeout):
        label, verdict, kinds = models[result["file"]]
        outcome = _outcome(verdict, result)
        tally[outcome] += 1
        if outcome == "agree unsound":
            unsound_kinds.update(kinds - NOT_IN_PT_NET)
        if outcome not in ("agree sound", "agree unsound", "not a workflow net"):
            woflan_says = "unsound" if not result.get("sound") else "sound"
            print(f"  {outcome} {label}: actgen {verdict} {sorted(kinds)}, Woflan {woflan_says} {result.get('reason') or result.get('error', '')}")
        elif not label.startswith("seed "):
            print(f"  {label}: actgen findings {sorted(kinds)} ({verdict} as a P/T net), Woflan: {outcome} ({result['reason']})")
    print(", ".join(f"{name} {number}" for name, number in tally.items()))
    print("agreed unsound, by actgen finding kind: " + ", ".join(f"{kind} {number}" for kind, number in sorted(unsound_kinds.items())))
    compared = tally["agree sound"] + tally["agree unsound"] + tally["DISAGREE"]
    print(f"compared {compared} workflow nets; Woflan took {time.perf_counter() - began:.1f} s in all")
    return 1 if tally["DISAGREE"] or tally["pm4py error"] else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--models", type=int, default=300, help="random models to compare (default 300)")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds Woflan may take on one model")
    parser.add_argument("--venv", type=Path, default=DEFAULT_VENV, help="the pm4py environment (created if missing)")
    args = parser.parse_args(argv)
    try:
        python = pm4py_python(args.venv)
        with tempfile.TemporaryDirectory(prefix="actgen-pm4py-") as folder:
            return crosscheck(python, args.models, args.timeout, Path(folder))
    except Pm4pyUnavailable as error:
        print(f"error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
