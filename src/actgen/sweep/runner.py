"""A sweep from start to report: seeds, jobs, an engine, progress, the summary, the envelope search.

The samples of one sweep are ``SampleJob``s that differ in their seed only; which engine runs
them does not change any sample's result. ``Sweep.run`` collects results as they arrive, so an
interrupted sweep still reports every finished sample (``interrupted`` is then true).
"""

from __future__ import annotations

import contextlib
import shlex
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, TextIO

from actgen.errors import InputError
from actgen.sweep.engines import LocalPool, Outcome, run_local, run_ray
from actgen.sweep.sample import SampleJob, run_sample, sample_seeds
from actgen.sweep.spec import VarySpec, spec_args, to_json
from actgen.sweep.stats import rate, summarise

Task = Callable[[SampleJob], dict]


@dataclass
class Sweep:
    recipe: str
    cell: str
    samples: int
    seed: int = 0
    specs: list[VarySpec] = field(default_factory=list)
    library: str | None = None
    engine: str = "local"
    jobs: int = 1
    address: str | None = None
    task: Task = run_sample  # tests swap in a task that kills its worker
    pool: LocalPool | None = field(default=None, init=False, repr=False, compare=False)

    @contextlib.contextmanager
    def pooled(self) -> Iterator[None]:
        """Every ``run`` inside shares one set of local workers (the sweep and its envelope
        probes); nested uses share the outer one; the workers end when the outermost use ends."""
        if self.pool is not None or self.engine != "local":
            yield
            return
        self.pool = LocalPool(max(1, self.jobs))
        try:
            yield
        finally:
            pool, self.pool = self.pool, None
            pool.close()

    def jobs_for(self, specs: Sequence[VarySpec]) -> list[SampleJob]:
        texts = tuple(s.text for s in specs)
        return [
            SampleJob(k, seed, self.recipe, self.cell, self.library, texts)
            for k, seed in enumerate(sample_seeds(self.seed, self.samples))
        ]

    def run(
        self, specs: Sequence[VarySpec] | None = None, progress: TextIO | None = None, label: str = ""
    ) -> dict[str, Any]:
        """Run every sample; returns {samples (by index), retried, lost, interrupted, wall_seconds}."""
        jobs = self.jobs_for(self.specs if specs is None else specs)
        results: dict[int, dict] = {}
        bar = Progress(len(jobs), progress, label)
        started = time.perf_counter()

        def on_result(index: int, result: dict) -> None:
            results[index] = result
            bar.update(result["status"] == "succeeded")

        outcome, interrupted = Outcome(), False
        try:
            if self.engine == "ray":
                outcome = run_ray(self.task, jobs, self.address, on_result)
            elif self.engine == "local":
                outcome = run_local(self.task, jobs, max(1, self.jobs), on_result, self.pool)
            else:
                raise InputError(f"--engine {self.engine!r}: expected local or ray")
        except KeyboardInterrupt:
            interrupted = True
        bar.close()
        return {
            "samples": [results[i] for i in sorted(results)],
            "retried": outcome.retried,
            "lost": outcome.lost,
            "interrupted": interrupted,
            "wall_seconds": round(time.perf_counter() - started, 3),
        }

    def reproduce(self, seed: int, specs: Sequence[VarySpec] | None = None) -> str:
        """The ``actgen run`` command that reproduces the sample with this seed."""
        words = [
            "actgen",
            "run",
            self.recipe,
            "--cell",
            self.cell,
            "--seed",
            str(seed),
            *spec_args(self.specs if specs is None else specs),
        ]
        if self.library:
            words += ["--library", self.library]
        return shlex.join(words)

    def header(self) -> dict[str, Any]:
        return {
            "recipe": self.recipe,
            "cell": self.cell,
            "samples": self.samples,
            "seed": self.seed,
            "engine": self.engine,
            "jobs": self.jobs if self.engine == "local" else None,
            "vary": to_json(self.specs),
        }


def report(sweep: Sweep, ran: dict[str, Any], tolerance: dict[str, tuple[float, float]], worst: int) -> dict[str, Any]:
    """The sweep's JSON report: header, summary, retries, and per-sample results."""
    summary = summarise(ran["samples"], tolerance, worst)
    for row in summary["worst"]:
        row["command"] = sweep.reproduce(row["seed"])
    return {
        **sweep.header(),
        "completed": len(ran["samples"]),
        "interrupted": ran["interrupted"],
        "wall_seconds": ran["wall_seconds"],
        **summary,
        "retried": ran["retried"],
        "lost": ran["lost"],
        "results": ran["samples"],
    }


def envelope(sweep: Sweep, parameter: str, target: float, steps: int, progress: TextIO | None = None) -> dict[str, Any]:
    """Bisection on the magnitude of one ``--vary`` specification, in [0, its given value], for the
    largest magnitude whose success rate stays >= ``target``; every probe uses the same seeds."""
    spec = next((s for s in sweep.specs if s.option_name == parameter), None)
    if spec is None:
        raise InputError(
            f"--envelope {parameter}: no --vary {parameter}=... to search; given: "
            f"{', '.join(s.option_name for s in sweep.specs) or 'none'}"
        )
    if spec.value <= 0 or spec.dist == "fixed" and spec.name != "vacuum.failure":
        raise InputError(
            f"--envelope {parameter}: give the largest magnitude to search as --vary {parameter}=uniform:X or normal:X "
            "(X > 0)"
        )
    probes: list[dict[str, Any]] = []

    def probe(value: float) -> bool:
        specs = [s.scaled(value / spec.value) if s is spec else s for s in sweep.specs]
        ran = sweep.run(specs, progress, label=f"{parameter}={value:.4g} ")
        if ran["interrupted"]:
            raise KeyboardInterrupt
        ok = sum(r["status"] == "succeeded" for r in ran["samples"])
        probes.append({"value": round(value, 6), **rate(ok, len(ran["samples"]))})
        return ok >= target * len(ran["samples"])

    with sweep.pooled():
        largest = _bisect(probe, spec.value, steps)
    return {
        "parameter": parameter,
        "dist": spec.dist,
        "target": target,
        "largest": round(largest, 6),
        "holds_at_given": largest == spec.value,
        "probes": probes,
    }


def _bisect(probe: Callable[[float], bool], given: float, steps: int) -> float:
    """The largest magnitude in [0, given] that ``probe`` accepts: both ends, then ``steps`` halvings."""
    low, high = 0.0, given
    if probe(high):
        return high
    if not probe(low):
        return 0.0
    for _ in range(max(0, steps)):
        middle = (low + high) / 2
        low, high = (middle, high) if probe(middle) else (low, middle)
    return low


class Progress:
    """A one-line progress bar on a terminal (carriage returns); silent when not a terminal."""

    def __init__(self, total: int, stream: TextIO | None, label: str = ""):
        self.total, self.stream, self.label = total, stream, label
        self.done = self.ok = 0
        self.started = time.perf_counter()
        self.live = stream is not None and stream.isatty()

    def update(self, succeeded: bool) -> None:
        self.done += 1
        self.ok += succeeded
        if not self.live:
            return
        width = 30
        filled = int(width * self.done / max(1, self.total))
        elapsed = time.perf_counter() - self.started
        eta = elapsed / self.done * (self.total - self.done)
        self.stream.write(
            f"\r{self.label}[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total}  "
            f"ok {self.ok}  failed {self.done - self.ok}  {elapsed:5.0f} s, {eta:4.0f} s left "
        )
        self.stream.flush()

    def close(self) -> None:
        if self.live and self.done:
            self.stream.write("\n")
            self.stream.flush()


def default_progress() -> TextIO:
    return sys.stderr
