"""Render and check a run's robot targets side by side: forked workers for a big selector.

Each robot target's render and parse check (most of ``actgen generate`` for a big library: about
a second per language for 400 cases) is independent of the others. Above ``PARALLEL_CASES``
selector cases, where the platform can fork, every robot target is rendered and checked in a
worker process of its own, forked after lowering: they inherit the lowered program, the compiled
templates and grammars, and send back only their files and warnings. The parent renders the Python
controller (no parse check to share) and does the caller's ``meanwhile`` work (the skill table)
while they run: on two cores the three workers and the parent then share the cores evenly, where
a parent that also checked a robot target was left with the longest share (about 1.3 s of work
against 1.0 s per worker, so the last 0.3 s ran on one core). Below that size (the shipped
library, most tests), for a single target, and in a process that runs other threads, everything
stays in process: a fork would cost more than it saves, or be unsafe. Either way the result is
the same: the files, the warnings in target order, and the error the first failing target (in
target order) raised.
"""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from actgen.errors import ActgenError, Diagnostic, ModelError

PARALLEL_CASES = 100  # selector cases from which the robot targets are checked side by side
WORKERS = 3  # at most: one per robot language (the machine this is tuned for has two cores; the parent works too)
PC_TARGET = "python"  # the one target that is not a robot program (no parse check to share)

Outcome = tuple[dict[str, str] | None, list[Diagnostic], BaseException | None]
_JOB: tuple[Callable[[str], Any], bool, Any] | None = None  # what a forked worker renders: (backend of, check, config)


def render_targets(
    targets: Sequence[str],
    backend_of: Callable[[str], Any],
    config: Any,
    check: bool,
    cases: int,
    prepare: Callable[[str], None] = lambda target: None,
    meanwhile: Callable[[], None] = lambda: None,
) -> dict[str, dict[str, str]]:
    """Target -> its files (``backend_of(target).render(check)``), in target order. ``prepare(target)``
    imports what the target's render needs: called for every target before the workers fork, so
    they inherit the modules (numpy, lark, the parsers: a quarter second each) instead of importing
    them again. ``meanwhile()`` runs once in this process, after its own targets (while the
    workers run, if there are any); an error of a target wins over its error."""
    robots = [t for t in targets if t != PC_TARGET]
    alone = len(targets) < 2  # one target: nothing to do side by side
    offload = robots if check and cases >= PARALLEL_CASES and not alone and _can_fork() else []
    if not offload:
        rendered = {t: backend_of(t).render(check) for t in targets}
        meanwhile()
        return rendered
    from actgen.codegen import parsecheck  # noqa: F401  imported once, before the fork, not in every worker

    for target in targets:
        prepare(target)

    global _JOB
    start = len(config.warnings)
    outcomes: dict[str, Outcome] = {}
    _JOB = (backend_of, check, config)
    try:
        with ProcessPoolExecutor(min(WORKERS, len(offload)), mp_context=multiprocessing.get_context("fork")) as pool:
            futures = {t: pool.submit(_work, t) for t in offload}  # forks now, with _JOB set
            for target in targets:
                if target not in futures:
                    outcomes[target] = _settled(_work(target))
            try:
                meanwhile()
            except Exception as exc:  # raised after the targets' errors, as in one process
                late: BaseException | None = exc
            else:
                late = None
            outcomes.update({t: _settled(f.result()) for t, f in futures.items()})
    finally:
        _JOB = None
    del config.warnings[start:]
    for target in targets:  # the warnings and the first error as one process would have had them
        files, warnings, error = outcomes[target]
        config.warnings.extend(warnings)
        if error is not None:
            raise error
    if late is not None:
        raise late
    return {t: outcomes[t][0] for t in targets}  # type: ignore[misc]


def _can_fork() -> bool:
    """Fork only a process with no other thread: a lock another thread holds (logging, a server's
    loop) would stay locked forever in the child."""
    return "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


def _work(target: str) -> Outcome:
    """Render ``target`` with the job's backend; its warnings and its error come back as data."""
    assert _JOB is not None
    backend_of, check, config = _JOB
    start = len(config.warnings)
    try:
        files, error = backend_of(target).render(check), None
    except ModelError as exc:  # its args are formatted text: rebuilt from its diagnostics
        files, error = None, _Rebuilt(type(exc), exc.diagnostics)
    except Exception as exc:  # every other error goes back as it is (a generator bug among them)
        files, error = None, exc
    warnings = config.warnings[start:]
    del config.warnings[start:]
    return files, warnings, error


class _Rebuilt(ActgenError):
    """A ``ModelError`` on its way from a worker: its class and diagnostics, which pickle."""

    def __init__(self, kind: type[ModelError], diagnostics: tuple[Diagnostic, ...]):
        super().__init__(kind, diagnostics)
        self.kind, self.diagnostics = kind, diagnostics


def _settled(outcome: Outcome) -> Outcome:
    files, warnings, error = outcome
    if isinstance(error, _Rebuilt):
        error = error.kind(error.diagnostics)
    return files, warnings, error
