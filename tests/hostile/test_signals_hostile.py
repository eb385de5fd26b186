"""SIGTERM to a ``--via-controller`` run stops it cleanly: the cell process is shut down, no
``actgen-virtual-*`` folder is left behind, and no traceback (the child's included) is printed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest
from hostile_helpers import CELL, RECIPE, ROOT, signal_after_first_skill

pytestmark = pytest.mark.sim


def test_sigterm_to_a_controller_run_cleans_up_and_exits_143(tmp_path):
    run = subprocess.Popen(
        [sys.executable, "-m", "actgen", "run", str(RECIPE), "--cell", str(CELL), "--via-controller"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(tmp_path)},
    )
    deadline = time.monotonic() + 60
    while not any(tmp_path.glob("actgen-virtual-*")) and time.monotonic() < deadline:
        time.sleep(0.1)
    err = signal_after_first_skill(run, signal.SIGTERM, timeout=40)
    assert run.returncode == 143 and "terminated" in err, (run.returncode, err[-2000:])
    assert "Traceback" not in err and "BrokenPipeError" not in err, err[-3000:]
    assert not list(tmp_path.glob("actgen-virtual-*"))


def test_the_commands_the_suite_starts_can_be_interrupted():
    """Even when the suite itself was started with SIGINT ignored (in the background, tests/conftest.py)."""
    code = "import signal; print(signal.getsignal(signal.SIGINT) is signal.default_int_handler)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == "True", done.stderr


# The run under a driver that notes each cell process's pid and, for the early phases, presses
# Ctrl-C itself at that exact moment (to its process group, as a terminal does; the cell process
# has its own session): "spawn" just after the cell process is forked, inside Popen (where an
# interrupt once left the child running, unreaped, holding the terminal's output open);
# "ready" while the PC waits for the ready line (the child importing pybullet).
DRIVER = """
import os, signal, subprocess, sys
from actgen.runtime.backends import controller
phase, pids = sys.argv.pop(1), sys.argv.pop(1)
def ctrl_c():
    os.killpg(os.getpgrp(), signal.SIGINT)
fork = subprocess.Popen._execute_child
def execute_child(self, args, *rest):
    fork(self, args, *rest)
    if "actgen.runtime.processes" in " ".join(map(str, args)):
        with open(pids, "a") as out:
            out.write(f"{self.pid}\\n")
        if phase == "spawn":
            ctrl_c()
subprocess.Popen._execute_child = execute_child
ready_line = controller._ready_line
def wait_ready(cell):
    if phase == "ready":
        ctrl_c()
    return ready_line(cell)
controller._ready_line = wait_ready
from actgen.cli import main
sys.exit(main())
"""


def _alive(pid: int) -> bool:
    """``pid`` runs (a zombie waiting for a parent that does not reap is gone for this purpose)."""
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as stat:
            return stat.read().rpartition(")")[2].split()[0] not in ("Z", "X")
    except FileNotFoundError:
        return False


@pytest.mark.parametrize("phase", ["spawn", "ready", "first skill"])
def test_ctrl_c_at_any_phase_of_a_krl_program_run_stops_it_and_its_cell_process(tmp_path, phase):
    """Ctrl-C while the cell process is forked, while it starts, or during the first skill: the
    run ends 130 "interrupted" without a traceback (the child's included), its temp folder gone
    and the cell process gone with it (stderr goes to a file, so a left child cannot hide as a
    hang)."""
    pids, err_path = tmp_path / "pids", tmp_path / "stderr"
    command = [sys.executable, "-c", DRIVER, phase, str(pids), "run", str(RECIPE), "--cell", str(CELL)]
    with err_path.open("w") as err_file:
        run = subprocess.Popen(
            [*command, "--via-controller", "--controller", "krl"],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=err_file,
            text=True,
            start_new_session=True,
            env={**os.environ, "TMPDIR": str(tmp_path)},
        )
        if phase == "first skill":
            first = run.stdout.readline()
            assert first.split()[:1] == ["1"], first
            os.killpg(run.pid, signal.SIGINT)
        try:
            run.communicate(timeout=40)
        except subprocess.TimeoutExpired:
            os.killpg(run.pid, signal.SIGKILL)
            raise AssertionError(f"the run did not stop within 40 s of Ctrl-C ({phase})") from None
    err = err_path.read_text()
    assert run.returncode == 130 and "interrupted" in err, (run.returncode, err[-2000:])
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-3000:]
    assert not list(tmp_path.glob("actgen-krl-*"))
    started = [int(pid) for pid in pids.read_text().split()]
    assert len(started) == 1 and not _alive(started[0]), f"the cell process {started} outlived the run"


def test_ctrl_c_in_code_an_import_runs_from_a_string_still_exits_130_under_python_m(tmp_path):
    """Most of the run's early Ctrl-C land in imports, many in a dataclass's generated ``__init__``
    (run from a string): CPython 3.11 then marked the interrupt unhandled and ``python -m actgen``
    died of SIGINT (returncode -2) after printing "interrupted"."""
    (tmp_path / "ctrl_c_in_an_import.py").write_text(
        "from actgen import cli\n"
        "def build_parser(command):\n"
        "    exec('raise KeyboardInterrupt')  # the Ctrl-C, inside a string's code as in dataclass()\n"
        "cli.build_parser = build_parser\n"
        "raise SystemExit(cli.main(['validate', 'anything.yaml']))\n",
        encoding="utf-8",
    )
    done = subprocess.run(
        [sys.executable, "-m", "ctrl_c_in_an_import"], cwd=tmp_path, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 130 and done.stderr == "actgen: interrupted\n", (done.returncode, done.stderr)


def test_ctrl_c_while_python_m_actgen_still_imports_the_cli_exits_130_without_a_traceback(tmp_path):
    """The first third of a second of every run is the CLI's own import, outside any command."""
    (tmp_path / "sitecustomize.py").write_text(
        "import sys\n"
        "class CtrlC:  # the Ctrl-C, arriving while actgen.cli imports its output module\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'actgen.cli.output':\n"
        "            raise KeyboardInterrupt\n"
        "sys.meta_path.insert(0, CtrlC())\n",
        encoding="utf-8",
    )
    path = os.pathsep.join([str(tmp_path), str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])
    done = subprocess.run(
        [sys.executable, "-m", "actgen", "validate", "anything.yaml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONPATH": path},
    )
    assert done.returncode == 130 and done.stderr == "actgen: interrupted\n", (done.returncode, done.stderr)
