"""Tasks for the engine tests that kill their own worker process (a uniquely named module: in
rootdir mode every folder's ``conftest`` has the same name). Spawned workers import this module
by name from the test's ``sys.path``; what to kill is told through the environment."""

from __future__ import annotations

import os
import signal
from pathlib import Path

from actgen.sweep.sample import SampleJob, run_sample

ROOT = Path(__file__).resolve().parents[2]
RECIPE = str(ROOT / "activity_models" / "recipes" / "assembly.json")
CELL = str(ROOT / "activity_models" / "cells" / "iiwa_cell.yaml")
MARKS = "ACTGEN_TEST_KILL_MARKS"  # folder for "already killed once" marker files
VICTIM = "ACTGEN_TEST_KILL_INDEX"  # the sample index whose worker is killed
ALWAYS = "ACTGEN_TEST_KILL_ALWAYS"  # "1": kill on every attempt


def kill_worker_once(job: SampleJob) -> dict:
    """SIGKILL this worker process the first time it starts the victim sample, then run it."""
    if job.index == int(os.environ[VICTIM]):
        mark = Path(os.environ[MARKS]) / f"killed-{job.index}"
        if os.environ.get(ALWAYS) == "1" or not mark.exists():
            mark.touch()
            os.kill(os.getpid(), signal.SIGKILL)
    return run_sample(job)


WORKERS = "ACTGEN_TEST_WORKER_LOG"  # file each worker appends its process id to, once per sample


def note_worker(job: SampleJob) -> dict:
    """Run the sample and note which worker process ran it (the envelope's probes share workers)."""
    with open(os.environ[WORKERS], "a", encoding="utf-8") as log:
        log.write(f"{os.getpid()}\n")
    return run_sample(job)
