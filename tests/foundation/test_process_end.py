"""The quick process end (``actgen.cli.process_end``): what a normal exit would still do is done
(atexit handlers, flushed streams, the exit code), and it is taken only when nothing else runs."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from actgen.cli import process_end

ROOT = Path(__file__).resolve().parents[2]


def _python(code: str, tmp_path: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=60)


def test_quick_end_runs_atexit_flushes_and_keeps_the_code(tmp_path: Path) -> None:
    code = (
        "import atexit, sys\n"
        "from actgen.cli.process_end import end_process\n"
        "atexit.register(lambda: open('handler-ran', 'w').write('yes'))\n"
        "sys.stdout.write('x' * 200000)\n"  # more than a pipe holds: buffered until the flush
        "sys.stderr.write('last words')\n"
        "end_process(7, 'simulate')\n"
    )
    done = _python(code, tmp_path)
    assert done.returncode == 7
    assert done.stdout == "x" * 200000
    assert done.stderr == "last words"
    assert (tmp_path / "handler-ran").read_text() == "yes"


@pytest.mark.parametrize("command", ["run", "serve", None])
def test_other_commands_take_the_normal_exit(command: str | None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(process_end.os, "_exit", _refuse)
    with pytest.raises(SystemExit) as ended:
        process_end.end_process(3, command)
    assert ended.value.code == 3


def test_a_running_thread_takes_the_normal_exit(monkeypatch: pytest.MonkeyPatch) -> None:
    """os._exit would kill a thread the normal exit waits for."""
    monkeypatch.setattr(process_end.os, "_exit", _refuse)
    monkeypatch.setattr(process_end, "_finished", _refuse)  # (never asked: the thread decides first)
    release = threading.Event()
    worker = threading.Thread(target=release.wait)
    worker.start()
    try:
        with pytest.raises(SystemExit) as ended:
            process_end.end_process(0, "simulate")
        assert ended.value.code == 0
    finally:
        release.set()
        worker.join()


def test_an_unflushable_stream_takes_the_normal_exit(monkeypatch: pytest.MonkeyPatch) -> None:
    class Broken:
        def flush(self) -> None:
            raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(process_end.atexit, "_run_exitfuncs", lambda: None)  # not pytest's own handlers
    monkeypatch.setattr(process_end.sys, "stdout", Broken())
    monkeypatch.setattr(process_end.os, "_exit", _refuse)
    with pytest.raises(SystemExit):
        process_end.end_process(0, "validate")


def test_python_m_actgen_ends_with_the_whole_output_and_its_code(tmp_path: Path) -> None:
    model = ROOT / "activity_models"
    done = subprocess.run(
        [sys.executable, "-m", "actgen", "validate", str(model), "--json"],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert len(json.loads(done.stdout)["activities"]) > 10  # the whole JSON document arrived
    bad = tmp_path / "bad.yaml"
    bad.write_text("activities: [\n")
    refused = subprocess.run(
        [sys.executable, "-m", "actgen", "simulate", str(bad), "--json"], capture_output=True, text=True, timeout=120
    )
    assert refused.returncode == 2
    assert "bad.yaml:" in refused.stderr


def _refuse(*_args: object) -> bool:
    raise AssertionError("the quick exit was taken")
