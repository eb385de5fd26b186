"""The robot targets of a big run are rendered and checked in forked workers
(``codegen.fanout``), the Python controller and the caller's ``meanwhile`` work in the parent: the
same files, the same warnings in target order, and the error of the first failing target, as in
one process; small runs and runs without the check never fork."""

from __future__ import annotations

import os
import threading
from types import SimpleNamespace

import pytest
from codegen_paths import CELL

from actgen.cell import load_cell
from actgen.codegen import fanout
from actgen.codegen.backends.base import CodegenError, codegen_error
from actgen.codegen.generator import config_from_cell
from actgen.codegen.parsecheck import GeneratedCodeError
from actgen.errors import Diagnostic, Severity
from actgen.languages import generate

TARGETS = ["python", "krl", "rapid", "urscript"]


class Fake:
    """A backend whose render says which process ran it, warns, and fails where told to."""

    def __init__(self, target: str, config, fail: dict):
        self.target, self.config, self.fail = target, config, fail

    def render(self, check: bool = True) -> dict[str, str]:
        self.config.warnings.append(Diagnostic("codegen-warning", f"from {self.target}", severity=Severity.WARNING))
        if self.target in self.fail:
            raise self.fail[self.target]
        return {f"{self.target}.txt": str(os.getpid())}


def run(cases: int, check: bool = True, fail: dict | None = None):
    config = SimpleNamespace(warnings=[Diagnostic("lowering", "before", severity=Severity.WARNING)])
    rendered = fanout.render_targets(TARGETS, lambda t: Fake(t, config, fail or {}), config, check, cases)
    return rendered, [w.message for w in config.warnings]


def test_a_big_run_renders_every_robot_target_in_another_process():
    rendered, warnings = run(cases=fanout.PARALLEL_CASES)
    assert list(rendered) == TARGETS
    pids = {t: int(files[f"{t}.txt"]) for t, files in rendered.items()}
    assert pids["python"] == os.getpid()
    assert os.getpid() not in (pids["krl"], pids["rapid"], pids["urscript"])
    assert warnings == ["before"] + [f"from {t}" for t in TARGETS]


@pytest.mark.parametrize("cases", [fanout.PARALLEL_CASES, 1])
def test_the_meanwhile_work_runs_once_in_this_process_after_its_own_targets(cases):
    config = SimpleNamespace(warnings=[])
    seen: list[tuple[int, bool]] = []
    done: dict[str, dict[str, str]] = {}

    def backend(target: str):
        return SimpleNamespace(render=lambda check: done.setdefault(target, {f"{target}.txt": str(os.getpid())}))

    fanout.render_targets(
        TARGETS, backend, config, True, cases, meanwhile=lambda: seen.append((os.getpid(), "python" in done))
    )
    assert seen == [(os.getpid(), True)]


def test_a_targets_error_wins_over_the_meanwhile_error():
    config = SimpleNamespace(warnings=[])
    fail = {"rapid": GeneratedCodeError("rapid/x.mod:3: does not parse")}

    def meanwhile() -> None:
        raise ValueError("the table")

    with pytest.raises(GeneratedCodeError):
        fanout.render_targets(TARGETS, lambda t: Fake(t, config, fail), config, True, 10_000, meanwhile=meanwhile)
    with pytest.raises(ValueError, match="the table"):
        fanout.render_targets(TARGETS, lambda t: Fake(t, config, {}), config, True, 10_000, meanwhile=meanwhile)


@pytest.mark.parametrize("cases, check", [(fanout.PARALLEL_CASES - 1, True), (10_000, False)])
def test_a_small_run_or_one_without_the_check_stays_in_process(cases, check):
    rendered, warnings = run(cases, check)
    assert {int(files[f"{t}.txt"]) for t, files in rendered.items()} == {os.getpid()}
    assert warnings == ["before"] + [f"from {t}" for t in TARGETS]


def test_a_single_target_stays_in_process():
    config = SimpleNamespace(warnings=[])
    rendered = fanout.render_targets(["krl"], lambda t: Fake(t, config, {}), config, True, 10_000)
    assert rendered == {"krl": {"krl.txt": str(os.getpid())}}


def test_a_process_with_other_threads_does_not_fork():
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        rendered, _ = run(10_000)
    finally:
        stop.set()
        other.join()
    assert {int(files[f"{t}.txt"]) for t, files in rendered.items()} == {os.getpid()}


def test_the_first_failing_target_in_target_order_raises_with_its_diagnostics():
    urscript = codegen_error("urscript cannot", "cell.yaml", "pick")
    fail = {"rapid": GeneratedCodeError("rapid/x.mod:3: does not parse"), "urscript": urscript}
    with pytest.raises(GeneratedCodeError, match="rapid/x.mod:3: does not parse"):
        run(10_000, fail=fail)
    with pytest.raises(CodegenError) as caught:  # a ModelError's diagnostics survive the way back
        run(10_000, fail={"urscript": urscript})
    assert caught.value.diagnostics == urscript.diagnostics
    assert str(caught.value) == str(urscript)


def test_an_error_in_the_parent_still_comes_after_the_workers_have_ended():
    with pytest.raises(CodegenError, match="python cannot"):  # the parent renders the Python controller
        run(10_000, fail={"python": codegen_error("python cannot"), "rapid": codegen_error("rapid cannot")})


def test_the_shipped_library_gives_the_same_files_and_warnings_forked_or_not(shipped_library, monkeypatch):
    pools = []

    class Counted(fanout.ProcessPoolExecutor):
        def __init__(self, *args, **kwargs):
            pools.append(args)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(fanout, "ProcessPoolExecutor", Counted)

    def generated(threshold: int):
        monkeypatch.setattr(fanout, "PARALLEL_CASES", threshold)
        result = generate(shipped_library, config=config_from_cell(load_cell(CELL)))
        return result.files, [w.format() for w in result.warnings]

    forked = generated(1)
    assert pools == [(3,)]  # krl, rapid and urscript, one worker each
    alone = generated(10**9)
    assert pools == [(3,)] and forked == alone
    assert {"krl/actgen_selector.src", "rapid/actgen_selector.mod", "urscript/actgen_selector.script"} <= set(forked[0])
