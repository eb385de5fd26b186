"""Verification entry points: one activity, or every activity of a library, with a verdict.

Methods (a plain dict, one place to touch):

- ``auto``: sound callees summarised as one transition, structural reduction to the irreducible
  kernel, a stubborn-set search for deadlocks, then the fast explicit search of the kernel for
  every other property;
- ``explicit``: the fast explicit search of the whole inlined net, no reduction;
- ``full``: the reference brute-force search of the whole inlined net.

A search that hits a bound (``max_states`` markings, ``max_tokens`` on one place) can still prove
a model unsound (each finding has a real trace), never sound: without findings the verdict is
``inconclusive``. Either way the result says which bound was hit and what raises it
(``complete`` false, ``limit``), and nothing that needs a complete search (dead nodes, livelocks,
"no deadlock") is claimed.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from actgen.errors import InputError
from actgen.gcpause import paused_gc
from actgen.library import Library
from actgen.model.elements import Activity
from actgen.verify.build import build_net, uses_signals
from actgen.verify.datacheck import DataOutcome, verify_worlds
from actgen.verify.explore import explore
from actgen.verify.facts import Facts
from actgen.verify.findings import DEADLOCK, Finding, report
from actgen.verify.guards import analyse, classify
from actgen.verify.net import Net
from actgen.verify.oracle import explore_full
from actgen.verify.packed import DEFAULT_MAX_TOKENS
from actgen.verify.reduce import reduce_net
from actgen.verify.retries import unbounded_retries
from actgen.verify.stubborn import explore_stubborn

SOUND, UNSOUND, INCONCLUSIVE = "sound", "unsound", "inconclusive"
DEFAULT_MAX_STATES = 1_000_000
# How decisions read guards: "data" as constraints over typed parameters and outputs, "free" as free
# choice (constants excepted), "auto" as data when every guard can be read so, else free (noted).
GUARDS = ("auto", "data", "free")


@dataclass
class Result:
    activity: str
    verdict: str
    findings: list[Finding] = field(default_factory=list)
    states: int = 0
    method: str = "auto"
    seconds: float = 0.0
    note: str = ""
    complete: bool = True  # False: a bound was hit, ``limit`` says which and how to raise it
    limit: str = ""

    @property
    def sound(self) -> bool:
        return self.verdict == SOUND

    def to_json(self) -> dict:
        return {
            "activity": self.activity,
            "verdict": self.verdict,
            "findings": [f.to_json() for f in self.findings],
            "states": self.states,
            "method": self.method,
            "seconds": round(self.seconds, 6),
            "note": self.note,
            "complete": self.complete,
            "limit": self.limit,
        }


Search = Callable[[Net, int, int], tuple[Net, Facts]]  # net, max_states, max_tokens


def _auto(net: Net, max_states: int, max_tokens: int) -> tuple[Net, Facts]:
    kernel = reduce_net(net)
    facts = explore(kernel, max_states, max_tokens)
    if not facts.complete:
        deadlocks = explore_stubborn(kernel, max_states, max_tokens)
        known = {tuple(trace) for trace in facts.deadlocks}
        facts.deadlocks.extend(trace for trace in deadlocks.deadlocks if tuple(trace) not in known)
        facts.states = max(facts.states, deadlocks.states)
        if deadlocks.complete and not facts.deadlocks:
            facts.remark = "the stubborn-set search found no deadlock"
    facts.method = "auto"
    return kernel, facts


def _explicit(net: Net, max_states: int, max_tokens: int) -> tuple[Net, Facts]:
    return net, explore(net, max_states, max_tokens)


def _full(net: Net, max_states: int, max_tokens: int) -> tuple[Net, Facts]:
    return net, explore_full(net, max_states, max_tokens)


METHODS: dict[str, Search] = {"auto": _auto, "explicit": _explicit, "full": _full}
# Methods that summarise sound callees; the others inline the whole hierarchy.
SUMMARISING = frozenset({"auto"})


class Verifier:
    """Verifies activities of one library, remembering callee verdicts for summaries."""

    def __init__(
        self,
        library: Library,
        method: str = "auto",
        max_states: int = DEFAULT_MAX_STATES,
        guards: str = "auto",
        max_tokens: int = DEFAULT_MAX_TOKENS,
    ):
        if method not in METHODS:
            raise InputError(f"unknown verification method {method!r}; known methods: {', '.join(METHODS)}")
        if guards not in GUARDS:
            raise InputError(f"unknown guard reading {guards!r}; known: {', '.join(GUARDS)}")
        if max_states < 1:
            raise InputError("--max-states must be at least 1")
        if max_tokens < 1:
            raise InputError("--max-tokens must be at least 1")
        library.raise_for_errors()
        self.library, self.method, self.max_states, self.guards = library, method, max_states, guards
        self.max_tokens = max_tokens
        self.results: dict[str, Result] = {}
        self.memo: dict = {}  # what the net builds learn about the library (build_net)

    def summarise(self, callee: Activity) -> bool:
        if self.method not in SUMMARISING:
            return False
        return not uses_signals(self.library, callee, memo=self.memo) and self.verify(callee.name).sound

    def net(self, activity: Activity) -> Net:
        return build_net(self.library, activity, self.summarise, memo=self.memo)

    def verify(self, name: str) -> Result:
        if name in self.results:
            return self.results[name]
        with paused_gc():  # nets and search trees are many long-lived objects and free no cycles
            return self._verify(name)

    def _verify(self, name: str) -> Result:
        activity = self.library.get(name)
        began = time.perf_counter()
        self._free_net: Net | None = None
        outcome = self.data(activity) if self.guards != "free" else None
        if outcome is None or isinstance(outcome, str):
            net = self._free_net or self.net(activity)  # the analysis built the same net
            kernel, facts = METHODS[self.method](net, self.max_states, self.max_tokens)
            findings, states, complete, limit = report(net, kernel, facts), facts.states, facts.complete, facts.limit
            note = "; ".join(n for n in (limit, facts.remark, outcome) if n)
        else:
            findings, states, complete, limit = outcome.findings, outcome.states, outcome.complete, outcome.limit
            note = "; ".join(n for n in (limit, outcome.note) if n)
        findings = [*findings, *unbounded_retries(activity)]  # structural: no search sees a counter
        seconds = time.perf_counter() - began
        if findings:
            verdict = UNSOUND
        else:
            verdict = SOUND if complete else INCONCLUSIVE
        limit = limit if not complete else ""
        result = Result(name, verdict, findings, states, self.method, seconds, note, complete, limit)
        self.results[name] = result
        return result

    def data(self, activity: Activity) -> DataOutcome | str | None:
        """The data-aware verification, or why not: None when no guard reads a name (nothing
        changes), a note when a guard cannot be read as a constraint (``auto`` falls back)."""
        analysis = analyse(self.library, activity, self.summarise, self.memo)
        self._free_net = analysis.free_net
        if not analysis.problems and not analysis.data and self.guards == "auto":
            return None
        if not analysis.problems:
            classify(analysis)
        if analysis.problems:
            if self.guards == "data":
                raise InputError(
                    f"{activity.name}: --guards data cannot read every guard: " + "; ".join(analysis.problems)
                )
            return "free choice at decisions: " + "; ".join(analysis.problems)
        return verify_worlds(self, activity, analysis)

    def verify_all(self) -> list[Result]:
        return [self.verify(name) for name in sorted(self.library.activities)]


def verify_activity(
    library: Library,
    name: str,
    method: str = "auto",
    max_states: int = DEFAULT_MAX_STATES,
    guards: str = "auto",
    max_tokens: int = DEFAULT_MAX_TOKENS,
) -> Result:
    return Verifier(library, method, max_states, guards, max_tokens).verify(name)


def verify_library(
    library: Library,
    method: str = "auto",
    max_states: int = DEFAULT_MAX_STATES,
    guards: str = "auto",
    max_tokens: int = DEFAULT_MAX_TOKENS,
) -> list[Result]:
    return Verifier(library, method, max_states, guards, max_tokens).verify_all()


__all__ = [
    "DEADLOCK",
    "DEFAULT_MAX_TOKENS",
    "GUARDS",
    "INCONCLUSIVE",
    "METHODS",
    "SOUND",
    "UNSOUND",
    "Result",
    "Verifier",
    "verify_activity",
    "verify_library",
]
