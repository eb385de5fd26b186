"""The background lane (tests/background.py) runs its jobs in a child, in order, and hands each
reader its job's result, or its job's failure, or the lane's death; never a stale or partial one."""

from __future__ import annotations

import os

import pytest

import background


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


@pytest.fixture
def lane(monkeypatch, tmp_path_factory):
    """A lane of the given jobs in place of the session's (restored after the test)."""
    started = []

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
    with pytest.raises(AssertionError, match="the background lane stopped before lane_check_after_death"):
        background.result("lane_check_after_death", tmp_path_factory)


def test_a_job_no_lane_runs_is_run_by_its_reader(monkeypatch, tmp_path_factory):
    monkeypatch.setattr(background, "_lane", None)
    monkeypatch.setattr(background, "_done_here", {})
    here = background.result("lane_check_result", tmp_path_factory)
    assert here["pid"] == os.getpid() and (here["folder"] / "written").is_file()
