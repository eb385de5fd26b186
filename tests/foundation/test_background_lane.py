"""The background lane (tests/background.py) runs its jobs in a child, in order, and hands each
reader its job's result, or its job's failure, or the lane's death; never a stale or partial one."""

from __future__ import annotations

import contextlib
import os
import select
import signal
from pathlib import Path

import pytest

import background
import forked_cli


@background.job("lane_check_result")
def _result(folder):
    (folder / "written").write_text("by the job", encoding="utf-8")
    return {"pid": os.getpid(), "folder": folder}


@background.job("lane_check_failure")
def _failure(folder):
    raise ValueError("broken on purpose")


@background.job("lane_check_death")
def _death(folder):
    os._exit(3)


@background.job("lane_check_after_death")
def _after_death(folder):
    return "never reached"


@background.job("lane_check_death_with_a_holder")
def _death_with_a_holder(folder):
    read_end, _write_end = os.pipe()
    if os.fork() == 0:  # a process the lane forked: it holds the lane's pipes open until it is killed
        os.read(read_end, 1)  # (it holds the write end too: this blocks for good)
        os._exit(0)
    os._exit(3)


@background.job("lane_check_blocks")
def _blocks(folder):
    select.select([], [], [])  # until the lane is ended


@pytest.fixture
def lane(monkeypatch, tmp_path_factory):
    """A lane of the given jobs in place of the session's (restored after the test)."""
    started = []
    assert forked_cli.single_threaded(), "a thread is running: a fork could inherit a held lock"

    def start(*names: str) -> background._Lane:
        folders = {name: tmp_path_factory.mktemp(name) for name in names}
        started.append(background._Lane(list(names), folders, tmp_path_factory.mktemp("cache")))
        monkeypatch.setattr(background, "_lane", started[-1])
        return started[-1]

    yield start
    for one in started:
        one.stop()
        one.child.close()


def test_a_jobs_result_comes_from_the_child_and_its_failure_is_the_readers(lane, tmp_path_factory):
    lane("lane_check_failure", "lane_check_result")
    found = background.result("lane_check_result", tmp_path_factory)
    assert found["pid"] != os.getpid()  # run in the lane, not here
    assert (found["folder"] / "written").read_text(encoding="utf-8") == "by the job"
    with pytest.raises(AssertionError, match="broken on purpose"):
        background.result("lane_check_failure", tmp_path_factory)


def test_a_lane_that_dies_fails_the_readers_of_what_it_did_not_reach(lane, tmp_path_factory):
    lane("lane_check_death", "lane_check_after_death")
    with pytest.raises(AssertionError, match=r"the background lane ended \(exit 3\) before lane_check_after_death"):
        background.result("lane_check_after_death", tmp_path_factory)


def test_a_lane_that_dies_is_seen_while_a_process_it_forked_holds_its_pipe(lane, tmp_path_factory, monkeypatch):
    """Its exit, not the pipe's end (which the forked process keeps open), fails the reader."""
    monkeypatch.setattr(background, "WAIT", 120.0)  # (a regression then fails as "hangs", not for good)
    lane("lane_check_death_with_a_holder", "lane_check_after_death")
    with pytest.raises(AssertionError, match=r"ended \(exit 3\) before lane_check_after_death"):
        background.result("lane_check_after_death", tmp_path_factory)


def test_a_lane_ends_with_the_test_process(tmp_path_factory):
    """A test process killed (CI's timeout) leaves no lane running its jobs on."""
    assert forked_cli.single_threaded()
    folders = {"lane_check_blocks": tmp_path_factory.mktemp("blocks")}
    cache = tmp_path_factory.mktemp("cache")
    told_r, told_w = os.pipe()
    test_process = os.fork()
    if test_process == 0:  # stands for pytest: starts a lane, says its pid, dies
        try:
            lane = background._Lane(["lane_check_blocks"], folders, cache)
            os.write(told_w, f"{lane.child.pid}\n".encode())
        finally:
            os._exit(0)
    os.close(told_w)
    lane_pid = int(os.read(told_r, 64).decode())
    os.close(told_r)
    os.waitpid(test_process, 0)
    try:
        assert _gone_within(lane_pid, 60.0), f"lane {lane_pid} still runs after its test process died"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(lane_pid, signal.SIGKILL)  # (only ever needed when the assertion failed)


def _gone_within(pid: int, seconds: float) -> bool:
    """Whether process ``pid`` has ended (gone, or a zombie nobody reaped) before ``seconds``."""
    import time

    deadline = time.monotonic() + seconds
    stat = Path(f"/proc/{pid}/stat")
    while time.monotonic() < deadline:
        try:
            state = stat.read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        select.select([], [], [], 0.05)  # (polling a state, not a timed wait)
    return False


def test_a_job_no_lane_runs_is_run_by_its_reader(monkeypatch, tmp_path_factory):
    monkeypatch.setattr(background, "_lane", None)
    monkeypatch.setattr(background, "_done_here", {})
    here = background.result("lane_check_result", tmp_path_factory)
    assert here["pid"] == os.getpid() and (here["folder"] / "written").is_file()
