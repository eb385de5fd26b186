"""Data-aware verification speed: FJ(N, M) with a data guard on every branch.

Every lane of FJ(N, M) (a fork, N lanes of M actions, a join) ends in a decision on parameters
before the join. Variants:

- ``private``: lane i branches on its own parameter ``s_i`` (float in [0, 1]): ``s_i > 0.5`` or
  ``else``, both ways into the join: sound;
- ``shared``: every lane branches on the same ``speed > 0.5`` / ``else``: sound (two input regions);
- ``gap``: as ``private``, but lane 0's guards are ``s_0 > 0.6`` and ``s_0 < 0.4`` with no else: a
  ``no_branch`` finding with a witness;
- ``loop``: as ``shared``, but lane 0 goes back to its first action while ``speed > 0.5``, a
  value the loop never changes: a ``livelock`` finding with a witness.

Run: ``.venv/bin/python benchmarks/bench_dataverify.py``. CPU seconds (``time.process_time``).
Goal: each FJ(64,5) variant decided in < 1 s. Ratios are against references measured in the same
run: the same model verified with free choice (``--guards free``: what reading the guards costs),
and the brute-force explorer (``--method full``) on FJ(4,5).
"""

from __future__ import annotations

import sys
import time

from actgen.errors import SourceLocation
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind, Parameter
from actgen.verify import Verifier

VARIANTS = ("private", "shared", "gap", "loop")
EXPECTED = {"private": set(), "shared": set(), "gap": {"no_branch"}, "loop": {"livelock"}}


def _guards(variant: str, lane: int) -> tuple[str, str]:
    if variant == "gap" and lane == 0:
        return "s_0 > 0.6", "s_0 < 0.4"
    if variant in ("shared", "loop"):
        return "speed > 0.5", "else"
    return f"s_{lane} > 0.5", "else"


def data_fork_join(lanes: int, steps: int, variant: str) -> Library:
    """FJ(lanes, steps) with a data-guarded decision at the end of every lane, named ``fj``."""
    nodes = [Node(id="start", kind=NodeKind.INITIAL, lane="l0"), Node(id="split", kind=NodeKind.FORK, lane="l0"),
             Node(id="both", kind=NodeKind.JOIN, lane="l0"), Node(id="done", kind=NodeKind.FINAL, lane="l0")]
    edges = [Edge(source="start", target="split"), Edge(source="both", target="done")]
    for lane in range(lanes):
        name = f"l{lane}"
        previous = "split"
        if variant == "loop" and lane == 0:
            nodes.append(Node(id="again", kind=NodeKind.MERGE, lane=name))
            edges.append(Edge(source="split", target="again"))
            previous = "again"
        for step in range(steps):
            node = f"a{lane}_{step}"
            nodes.append(Node(id=node, kind=NodeKind.ACTION, lane=name, op="work", loc=SourceLocation("fj", len(nodes) + 1)))
            edges.append(Edge(source=previous, target=node))
            previous = node
        first, second = _guards(variant, lane)
        nodes += [Node(id=f"d{lane}", kind=NodeKind.DECISION, lane=name), Node(id=f"fast{lane}", kind=NodeKind.ACTION, lane=name, op="work"),
                  Node(id=f"m{lane}", kind=NodeKind.MERGE, lane=name)]
        edges += [Edge(source=previous, target=f"d{lane}"), Edge(source=f"fast{lane}", target=f"m{lane}"), Edge(source=f"m{lane}", target="both")]
        if variant == "loop" and lane == 0:  # round again while speed > 0.5, which nothing changes
            edges += [Edge(source="d0", target="again", guard=first), Edge(source="d0", target="fast0", guard="else")]
            continue
        nodes.append(Node(id=f"slow{lane}", kind=NodeKind.ACTION, lane=name, op="work"))
        edges += [Edge(source=f"d{lane}", target=f"fast{lane}", guard=first), Edge(source=f"d{lane}", target=f"slow{lane}", guard=second),
                  Edge(source=f"slow{lane}", target=f"m{lane}")]
    if variant in ("shared", "loop"):
        parameters = (Parameter(name="speed", type="float", range=(0.0, 1.0)),)
    else:
        parameters = tuple(Parameter(name=f"s_{i}", type="float", range=(0.0, 1.0)) for i in range(lanes))
    activity = Activity(name="fj", layer=Layer.PRIMITIVE, parameters=parameters, lanes=tuple(Lane(name=f"l{i}") for i in range(lanes)),
                        nodes=tuple(nodes), edges=tuple(edges))
    return Library.from_activities([activity])


def _short(witness: dict | None) -> str:
    if witness is None:
        return "no witness"
    items = list(witness["inputs"].items())
    shown = ", ".join(f"{k} = {v}" for k, v in items[:3])
    return shown + (f" (+{len(items) - 3} more inputs)" if len(items) > 3 else "")


def timed(function):
    began = time.process_time()
    value = function()
    return value, time.process_time() - began


def best(library: Library, method: str = "auto", guards: str = "auto", repeat: int = 3):
    """The result and the least CPU seconds of ``repeat`` fresh verifications."""
    runs = [timed(lambda: Verifier(library, method, 5_000_000, guards).verify("fj")) for _ in range(repeat)]
    return runs[0][0], min(seconds for _, seconds in runs)


def main() -> int:
    failures: list[str] = []
    print("== FJ(64,5), a data guard on every branch (goal: each variant decided in < 1 s) ==")
    print("variant  verdict     data-aware   free choice (same run)   findings and witnesses")
    for variant in VARIANTS:
        library = data_fork_join(64, 5, variant)
        result, seconds = best(library)
        free, free_seconds = best(library, guards="free")
        kinds = {f.kind for f in result.findings}
        witnesses = "; ".join(f"{f.kind}: {_short(f.witness)}" for f in result.findings) or "-"
        print(f"{variant:8s} {result.verdict:10s} {seconds * 1000:8.1f} ms   {free_seconds * 1000:8.1f} ms ({free.verdict}, x{seconds / free_seconds:.1f})   {witnesses}")
        if kinds != EXPECTED[variant] or any(f.witness is None for f in result.findings):
            failures.append(f"FJ(64,5) {variant}: findings {sorted(kinds)}, expected {sorted(EXPECTED[variant])} with witnesses")
        if seconds >= 1.0:
            failures.append(f"FJ(64,5) {variant}: {seconds:.2f} s")

    print("\n== FJ(4,5) with data guards: auto against the brute-force explorer, same run ==")
    for variant in VARIANTS:
        library = data_fork_join(4, 5, variant)
        reference, ref_seconds = best(library, "full", repeat=1)
        result, seconds = best(library)
        same = (reference.verdict, {f.kind for f in reference.findings}) == (result.verdict, {f.kind for f in result.findings})
        print(f"{variant:8s} brute force {reference.verdict:9s} {reference.states:7,d} states {ref_seconds * 1000:8.1f} ms;"
              f" auto {seconds * 1000:6.2f} ms -> {ref_seconds / seconds:,.0f}x{'' if same else '  DISAGREE'}")
        if not same:
            failures.append(f"FJ(4,5) {variant}: auto and brute force disagree")

    print("\nall goals met" if not failures else "\nGOALS MISSED:\n  " + "\n  ".join(failures))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
