"""The HTML report in headless Chromium: load time and the cost of one player step.

Goals (issue 18): the report of FJ(8,5) loads in under 2 s and a step costs under 16 ms; a
5,000-step trace plays smoothly. Measured on FJ(8,5)'s deadlock variant (simulation and
counterexample) and on FJ(8,625), whose simulation trace has 5,001 steps (on a 5,000-node
diagram). A step's cost includes the style recalculation and layout it causes (forced by reading
the page's geometry after each step). Needs Playwright and Debian's Chromium (``docs/report.md``);
prints a line and exits 0 without them.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.report.conftest import ARGS, chromium_path  # noqa: E402
from tests.report.fj import write_fj  # noqa: E402

LOAD_GOAL_S, STEP_GOAL_MS = 2.0, 16.0
STEP_SCRIPT = """(trace) => {
    const r = window.actgenReport;
    r.trace(trace);
    const n = document.querySelector('section.view:not([hidden]) .scrub').max * 1 + 1;
    const t0 = performance.now();
    for (let i = 0; i < n; i++) { r.go(i); document.body.getBoundingClientRect(); }
    return {n, ms: (performance.now() - t0) / n};
}"""


def build(model: Path, out: Path, *options: str) -> float:
    began = time.perf_counter()
    subprocess.run([sys.executable, "-m", "actgen", "report", str(model), *options, "--out", str(out)], check=True, cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - began


def measure(browser, report: Path, traces: list[str]) -> tuple[float, dict[str, dict]]:
    page = browser.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    began = time.perf_counter()
    page.goto(report.as_uri(), wait_until="load")
    loaded = time.perf_counter() - began
    steps = {trace: page.evaluate(STEP_SCRIPT, trace) for trace in traces}
    page.close()
    if errors:
        raise SystemExit(f"{report.name}: page errors {errors}")
    return loaded, steps


def main() -> int:
    path = chromium_path()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        print("bench_report: not run: the playwright package is not installed")
        return 0
    if path is None:
        print("bench_report: not run: no Chromium found (apt-get install chromium)")
        return 0
    folder = Path(tempfile.mkdtemp(prefix="actgen-bench-report-"))
    failures = []
    try:
        small = write_fj(folder, 8, 5, deadlock=True)
        large = write_fj(folder, 8, 625)
        small_build = build(small, folder / "fj_8_5.html")
        large_build = build(large, folder / "fj_8_625.html", "--no-verify", "--no-code")
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=path, args=ARGS)
            small_load, small_steps = measure(browser, folder / "fj_8_5.html", ["simulation", "finding-1"])
            large_load, large_steps = measure(browser, folder / "fj_8_625.html", ["simulation"])
            browser.close()
        print(f"FJ(8,5) deadlock variant: report built in {small_build:.2f} s, "
              f"{(folder / 'fj_8_5.html').stat().st_size / 1024:.0f} KiB; loads in {small_load:.3f} s (goal < {LOAD_GOAL_S} s)")
        for trace, result in small_steps.items():
            print(f"  {trace}: {result['n']} steps, {result['ms']:.3f} ms per step (goal < {STEP_GOAL_MS} ms)")
        print(f"FJ(8,625): report built in {large_build:.2f} s, {(folder / 'fj_8_625.html').stat().st_size / 1e6:.1f} MB; "
              f"loads in {large_load:.3f} s")
        result = large_steps["simulation"]
        print(f"  simulation: {result['n']} steps, {result['ms']:.3f} ms per step (goal < {STEP_GOAL_MS} ms)")
        if small_load >= LOAD_GOAL_S:
            failures.append(f"FJ(8,5) load {small_load:.2f} s")
        failures += [f"{t} step {r['ms']:.1f} ms" for t, r in [*small_steps.items(), ("FJ(8,625)", result)] if r["ms"] >= STEP_GOAL_MS]
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    for failure in failures:
        print(f"GOAL MISSED: {failure}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
