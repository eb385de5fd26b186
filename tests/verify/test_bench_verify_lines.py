"""The FJ(4,5) lines of ``benchmarks/bench_verify.py``: issue 4's goal (>= 1000x faster than
pm4py's Woflan) is judged only against Woflan; the default run's ratio to the brute-force
explorer, which is not the goal's reference, is reported, never "NOT met"."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    sys.path.insert(0, str(ROOT / "benchmarks"))  # goals.py, as when the benchmark runs
    spec = importlib.util.spec_from_file_location("bench_verify", ROOT / "benchmarks" / "bench_verify.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


def test_the_brute_force_ratio_is_reported_and_names_the_goals_reference(capsys):
    line = _bench().brute_force_line(auto_time=0.0005, ref_time=0.07)  # 140x: below 1000x
    assert line.startswith("GOAL | verify FJ(4,5) auto vs the brute-force explorer |")
    assert line.endswith("| reported") and "pm4py" in line and "--pm4py" in line
    assert "NOT met" not in capsys.readouterr().out


def test_the_goal_is_judged_against_woflan():
    bench = _bench()
    assert bench.pm4py_line(auto_time=0.0006, woflan_cpu=194.0).endswith("| >= 1000x faster | met")
    assert bench.pm4py_line(auto_time=0.5, woflan_cpu=194.0).endswith("| >= 1000x faster | NOT met")
