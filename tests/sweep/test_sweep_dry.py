"""Sweeps on the dry cell (fast): reproducibility by ``run --seed``, the report, a killed worker
retried with nothing lost, Ctrl-C keeping the finished samples."""

from __future__ import annotations

import contextlib
import io
import json
import os
import pty
import re
import select
import signal
import subprocess
import sys
import time

import pytest
from sweep_helpers import ALWAYS, MARKS, RECIPE, ROOT, VICTIM, kill_worker_once

from actgen.cli import main
from actgen.sweep import Sweep, parse_vary
from actgen.sweep.sample import run_sample
from one_process import run_here

VARY = ["vacuum.failure=0.15"]


def _without_timing(samples):
    return [{k: v for k, v in s.items() if k != "wall_seconds"} for s in samples]


@pytest.fixture(scope="module")
def dry_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    argv = [
        "sweep",
        RECIPE,
        "--cell",
        "dry",
        "--samples",
        "16",
        "--seed",
        "11",
        "--jobs",
        "2",
        "--json",
        "--out",
        str(out),
        *[f"--vary={v}" for v in VARY],
    ]
    printed = io.StringIO()  # in this process (the workers are spawned anyway); the Ctrl-C test runs the command
    with contextlib.redirect_stdout(printed):
        assert main(argv) == 0
    return json.loads(printed.getvalue()), out


def test_report_counts_and_files(dry_sweep):
    report, out = dry_sweep
    assert report["completed"] == 16 and len(report["results"]) == 16 and not report["lost"] and not report["retried"]
    statuses = [r["status"] for r in report["results"]]
    assert "failed" in statuses and "succeeded" in statuses  # 15% per suction attempt over 3 picks
    assert report["overall"]["succeeded"] == statuses.count("succeeded")
    low, high = report["overall"]["ci95"]
    assert low < report["overall"]["rate"] < high
    failed = [r for r in report["results"] if r["status"] == "failed"]
    assert all(r["vacuum_failures"] >= 1 for r in failed)  # a dry run fails only by a drawn fault
    assert sum(f["count"] for f in report["failures"]) == len(failed)
    assert json.loads((out / "sweep.json").read_text())["results"] == report["results"]
    assert (out / "success_vs_noise.png").stat().st_size > 1000


@pytest.mark.parametrize("pick", ["failed", "succeeded"])
def test_sample_is_reproduced_by_run_seed(dry_sweep, pick, capsys):
    report, _ = dry_sweep
    sample = next(r for r in report["results"] if r["status"] == pick)
    worst = {w["seed"]: w["command"] for w in report["worst"]}
    if pick == "failed":
        assert sample["seed"] in worst or len(worst) == 5  # the worst list names failed seeds first
    code = main(
        ["run", RECIPE, "--cell", "dry", "--seed", str(sample["seed"]), *[f"--vary={v}" for v in VARY], "--json"]
    )
    single = json.loads(capsys.readouterr().out)
    assert code == (0 if pick == "succeeded" else 1)
    assert single["status"] == sample["status"]
    assert [(s["order"], s["status"], s["message"]) for s in single["skills"]] == [
        (s["order"], s["status"], s["message"]) for s in sample["skills"]
    ]


def test_worst_commands_reproduce_their_seed(dry_sweep):
    report, _ = dry_sweep
    row = report["worst"][0]
    words = row["command"].split()
    assert words[:2] == ["actgen", "run"] and words[words.index("--seed") + 1] == str(row["seed"])
    done = run_here(*words[1:], "--json", cwd=ROOT)  # the command's answer, not its process (the Ctrl-C test runs one)
    assert json.loads(done.stdout)["status"] == row["status"]


def test_killed_worker_is_retried_and_reported(tmp_path, monkeypatch):
    monkeypatch.setenv(MARKS, str(tmp_path))
    monkeypatch.setenv(VICTIM, "2")
    sweep = Sweep(RECIPE, "dry", 6, 4, parse_vary(VARY), jobs=2, task=kill_worker_once)
    with sweep.pooled():  # a kept pool (the envelope's) that breaks is replaced for the samples left
        ran = sweep.run()
    assert (tmp_path / "killed-2").exists()  # the worker really died
    assert [s["index"] for s in ran["samples"]] == list(range(6)) and not ran["lost"]
    assert [r["index"] for r in ran["retried"]] and 2 in [r["index"] for r in ran["retried"]]
    assert _without_timing(ran["samples"]) == _without_timing([run_sample(job) for job in sweep.jobs_for(sweep.specs)])


def test_sample_that_always_kills_its_worker_is_lost_and_the_rest_kept(tmp_path, monkeypatch):
    monkeypatch.setenv(MARKS, str(tmp_path))
    monkeypatch.setenv(VICTIM, "1")
    monkeypatch.setenv(ALWAYS, "1")
    ran = Sweep(RECIPE, "dry", 4, 4, parse_vary(VARY), jobs=2, task=kill_worker_once).run()
    assert [s["index"] for s in ran["samples"]] == [0, 2, 3]
    assert ran["lost"] == [{"index": 1, "reason": "its worker process died 3 times"}]


def _until_samples_done(terminal: int, count: int, timeout: float = 120) -> str:
    """Read the progress bar the sweep draws on a terminal until it shows ``count`` samples done."""
    seen, deadline = "", time.monotonic() + timeout
    while time.monotonic() < deadline:
        ready, _, _ = select.select([terminal], [], [], 1)
        if ready:
            try:
                seen += os.read(terminal, 4096).decode(errors="replace")
            except OSError:  # the sweep ended and closed its terminal
                break
            done = re.findall(r"\] (\d+)/3000", seen)
            if done and int(done[-1]) >= count:
                return seen
    raise AssertionError(f"the sweep did not finish {count} samples within {timeout:g} s: {seen[-500:]!r}")


def test_ctrl_c_keeps_finished_samples(tmp_path):
    out = tmp_path / "o"
    argv = [
        sys.executable,
        "-m",
        "actgen",
        "sweep",
        RECIPE,
        "--cell",
        "dry",
        "--samples",
        "3000",
        "--jobs",
        "2",
        "--json",
        "--out",
        str(out),
    ]
    terminal, stderr_side = pty.openpty()  # standard error a terminal: the sweep draws its progress bar there
    process = subprocess.Popen(
        argv, stdout=subprocess.PIPE, stderr=stderr_side, text=True, cwd=ROOT, start_new_session=True
    )
    os.close(stderr_side)
    try:
        _until_samples_done(terminal, 1)  # a state, not a fixed sleep: some samples are in
        os.killpg(process.pid, signal.SIGINT)  # what a terminal's Ctrl-C sends: the whole group
        stdout, _ = process.communicate(timeout=60)
        stderr = _rest_of(terminal)
    finally:
        if process.poll() is None:
            process.kill()
        os.close(terminal)
    assert process.returncode == 130, stderr
    report = json.loads(stdout)
    assert report["interrupted"] and 0 < report["completed"] < 3000
    assert [r["index"] for r in report["results"]] == sorted(r["index"] for r in report["results"])
    assert json.loads((out / "sweep.json").read_text())["completed"] == report["completed"]
    assert "Traceback" not in stderr


def _rest_of(terminal: int) -> str:
    """What is left to read on the terminal once its writer has ended."""
    rest = b""
    while select.select([terminal], [], [], 0)[0]:
        try:
            chunk = os.read(terminal, 4096)
        except OSError:
            break
        if not chunk:
            break
        rest += chunk
    return rest.decode(errors="replace")
