"""The robot targets of a big run are rendered and checked in forked workers
(``codegen.fanout``): the same files, the same warnings in target order, and the error of the
first failing target, as in one process; small runs and runs without the check never fork."""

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


def test_a_big_run_renders_the_robot_targets_after_the_first_in_other_processes():
    rendered, warnings = run(cases=fanout.PARALLEL_CASES)
    assert list(rendered) == TARGETS
    pids = {t: int(files[f"{t}.txt"]) for t, files in rendered.items()}
    assert pids["python"] == pids["krl"] == os.getpid()
    assert os.getpid() not in (pids["rapid"], pids["urscript"])
    assert warnings == ["before"] + [f"from {t}" for t in TARGETS]


@pytest.mark.parametrize("cases, check", [(fanout.PARALLEL_CASES - 1, True), (10_000, False)])
def test_a_small_run_or_one_without_the_check_stays_in_process(cases, check):
    rendered, warnings = run(cases, check)
    assert {int(files[f"{t}.txt"]) for t, files in rendered.items()} == {os.getpid()}
    assert warnings == ["before"] + [f"from {t}" for t in TARGETS]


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
    with pytest.raises(CodegenError, match="krl cannot"):
        run(10_000, fail={"krl": codegen_error("krl cannot")})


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
    assert pools == [(2,)]  # rapid and urscript, in two workers
    alone = generated(10**9)
    assert pools == [(2,)] and forked == alone
    assert {"krl/actgen_selector.src", "rapid/actgen_selector.mod", "urscript/actgen_selector.script"} <= set(forked[0])
