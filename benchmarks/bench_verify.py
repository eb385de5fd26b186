"""Verifier speed on the fork/join family FJ(N, M) and its broken variants.

FJ(N, M): a fork, N lanes (each its own swimlane) of M sequential actions, a join; (M+1)^N
reachable markings. Variants: ``deadlock`` (a decision at the end of lane 0 may skip the join),
``improper`` (that decision may go straight to a second activity final, bypassing the join),
``unsafe`` (no join: the lanes meet in a merge before the final).

Run: ``.venv/bin/python benchmarks/bench_verify.py [--pm4py]``. Times are CPU seconds of this process
(``time.process_time``), so a busy machine does not distort them. Prints measured figures and the ratios
against the goals and against the reference brute-force explorer measured in the same run.

Issue 21 goals (``GOAL`` lines, see ``goals.py``): FJ(256,5) < 0.2 s and FJ(1024,5) < 1 s for each
variant, with the family's findings and a complete search. The brute force cannot finish there (6^N
markings), so their floor is building the net of the same model, which every method pays.

``--pm4py`` also times pm4py's Woflan soundness check on FJ(4,5) and FJ(5,5) in the same run (several
minutes): pm4py is AGPL and never imported here; ``crosscheck_pm4py.py`` keeps it in its own venv
(``.venv-pm4py/``, created from PyPI on first use), and the nets reach it as ``actgen export --format
pnml`` files. The FJ(4,5) goal (issue 4: >= 1000x faster than Woflan) is judged only there; the default
run prints the ratio to the brute-force explorer as ``reported`` (that explorer is not the goal's reference).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from actgen.errors import SourceLocation
from actgen.exporters.yaml import write_yaml
from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind, Parameter
from actgen.verify import Verifier
from actgen.verify.build import build_net
from actgen.verify.explore import explore
from actgen.verify.oracle import explore_full
from actgen.verify.reduce import reduce_net
from actgen.verify.stubborn import explore_stubborn

VARIANTS = ("sound", "deadlock", "improper", "unsafe")
FAMILY = {"sound": set(), "deadlock": {"deadlock"}, "improper": {"improper_completion"}, "unsafe": {"improper_completion", "unsafe"}}
SCALE_GOALS = {256: 0.2, 1024: 1.0}  # lanes -> seconds, each variant


def fork_join(lanes: int, steps: int, variant: str = "sound") -> Library:
    """The library holding FJ(lanes, steps) in the given variant, named ``fj``."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown variant {variant!r}; known: {', '.join(VARIANTS)}")
    nodes = [Node(id="start", kind=NodeKind.INITIAL, lane="l0"), Node(id="split", kind=NodeKind.FORK, lane="l0")]
    edges = [Edge(source="start", target="split")]
    closer = "meet" if variant == "unsafe" else "both"
    nodes.append(Node(id=closer, kind=NodeKind.MERGE if variant == "unsafe" else NodeKind.JOIN, lane="l0"))
    nodes.append(Node(id="done", kind=NodeKind.FINAL, lane="l0"))
    edges.append(Edge(source=closer, target="done"))
    for lane in range(lanes):
        previous = "split"
        for step in range(steps):
            node = f"a{lane}_{step}"
            nodes.append(Node(id=node, kind=NodeKind.ACTION, lane=f"l{lane}", op="work", loc=SourceLocation("fj", len(nodes) + 1)))
            edges.append(Edge(source=previous, target=node))
            previous = node
        if lane == 0 and variant in ("deadlock", "improper"):
            nodes.append(Node(id="check", kind=NodeKind.DECISION, lane="l0"))
            other = NodeKind.FLOW_FINAL if variant == "deadlock" else NodeKind.FINAL
            nodes.append(Node(id="bypass", kind=other, lane="l0"))
            edges += [Edge(source=previous, target="check"), Edge(source="check", target=closer, guard="ok"), Edge(source="check", target="bypass", guard="else")]
        else:
            edges.append(Edge(source=previous, target=closer))
    activity = Activity(
        name="fj",
        layer=Layer.PRIMITIVE,
        parameters=(Parameter(name="ok", type="bool"),),
        lanes=tuple(Lane(name=f"l{i}") for i in range(lanes)),
        nodes=tuple(nodes),
        edges=tuple(edges),
    )
    return Library.from_activities([activity])


def timed(function, *args):
    """The value and the CPU seconds it took (the machine may be shared: wall time would lie)."""
    began = time.process_time()
    value = function(*args)
    return value, time.process_time() - began


def verify(library: Library, method: str, max_states: int = 5_000_000):
    return timed(lambda: Verifier(library, method, max_states).verify("fj"))


def auto_seconds(library: Library, repeat: int = 200) -> float:
    """Mean CPU seconds of one ``auto`` verification (one run is too short to time alone)."""
    _, batch = timed(lambda: [Verifier(library, "auto").verify("fj") for _ in range(repeat)])
    return batch / repeat


def export_with_cli(library: Library, folder: Path) -> Path:
    """The PNML of ``fj`` as users get it: the model written as YAML, then ``actgen export``."""
    model = folder / "fj.yaml"
    model.write_bytes(write_yaml(library.activities.values()))
    out = folder / "fj.pnml"
    actgen = Path(sys.executable).with_name("actgen")
    subprocess.run([str(actgen), "export", str(model), "--activity", "fj", "--format", "pnml", "--out", str(out)], check=True, capture_output=True)
    return out


def brute_force_line(auto_time: float, ref_time: float) -> str:
    """FJ(4,5) against the brute-force explorer: reported only, as that explorer is not the
    reference of issue 4's goal (>= 1000x faster than pm4py's Woflan, judged by ``pm4py_line``)."""
    from goals import goal

    return goal("verify FJ(4,5) auto vs the brute-force explorer", f"{auto_time * 1000:.3f} ms",
                f"{ref_time * 1000:.1f} ms (brute force)", auto_time / ref_time,
                "reported (goal >= 1000x vs pm4py's Woflan: run with --pm4py)", None)


def pm4py_line(auto_time: float, woflan_cpu: float) -> str:
    """FJ(4,5) against pm4py's Woflan measured in the same run: issue 4's goal, judged."""
    from goals import goal

    return goal("verify FJ(4,5) auto vs pm4py's Woflan", f"{auto_time * 1000:.3f} ms", f"{woflan_cpu:.1f} s (pm4py Woflan, CPU)",
                auto_time / woflan_cpu, ">= 1000x faster", woflan_cpu / auto_time >= 1000)


def against_pm4py(timeout: float, venv: Path | None) -> list[str]:
    """Time Woflan on FJ(4,5) and FJ(5,5) against ``auto``; the goals missed."""
    from crosscheck_pm4py import (
        DEFAULT_VENV,
        Pm4pyTimeout,
        Pm4pyUnavailable,
        pm4py_python,
        woflan,
    )

    failures = []
    print("\n== FJ(N,5): the reduced search against pm4py's Woflan, same run (goal on FJ(4,5): >= 1000x) ==")
    try:
        python = pm4py_python(venv or DEFAULT_VENV)
    except Pm4pyUnavailable as error:
        return [f"pm4py could not be set up: {error}"]
    for lanes in (4, 5):
        library = fork_join(lanes, 5)
        mine = auto_seconds(library)
        with tempfile.TemporaryDirectory(prefix="actgen-fj-") as folder:
            pnml = export_with_cli(library, Path(folder))
            print(f"FJ({lanes},5): Woflan running (took 194 s on FJ(4,5) on this machine class; timeout {timeout:.0f} s) ...", flush=True)
            try:
                result = next(woflan(python, [pnml], timeout))
            except Pm4pyTimeout:
                print(f"FJ({lanes},5): Woflan did not finish in {timeout:.0f} s; auto {mine * 1000:.3f} ms -> more than {timeout / mine:,.0f}x")
                if lanes == 4:
                    failures.append(f"FJ(4,5): Woflan did not finish in {timeout:.0f} s (no ratio measured)")
                continue
        if "error" in result:
            failures.append(f"FJ({lanes},5): pm4py error {result['error']}")
            continue
        ratio = result["cpu"] / mine
        woflan_says = "sound" if result["sound"] else "unsound"
        print(f"FJ({lanes},5): Woflan {woflan_says} in {result['cpu']:.1f} s CPU ({result['wall']:.1f} s wall); auto sound in {mine * 1000:.3f} ms -> {ratio:,.0f}x faster")
        if not result["sound"]:
            failures.append(f"FJ({lanes},5): Woflan says unsound ({result['reason']}), actgen sound")
        if lanes == 4:
            pm4py_line(mine, result["cpu"])
            if ratio < 1000:
                failures.append(f"FJ(4,5) ratio {ratio:.0f}x < 1000x against pm4py")
    return failures


def at_scale() -> list[str]:
    """FJ(256,5) and FJ(1024,5) in each variant: time, findings, completeness (issue 21 item 5)."""
    from goals import goal, seconds  # this folder's module; tests load this file only for fork_join
    failures = []
    print("\n== FJ(N,5) at scale: each variant, auto, best of 2 (goals: N=256 < 0.2 s, N=1024 < 1 s, the family's findings) ==")
    times: dict[tuple[int, str], float] = {}
    for lanes, limit in SCALE_GOALS.items():
        for variant in VARIANTS:
            library = fork_join(lanes, 5, variant)
            floor = min(timed(build_net, library, library.get("fj"))[1] for _ in range(2))
            runs = [verify(library, "auto") for _ in range(2)]
            result, best = runs[0][0], min(t for _, t in runs)
            times[lanes, variant] = best
            kinds = {f.kind for f in result.findings}
            right = kinds == FAMILY[variant] and result.complete and all(f.trace for f in result.findings)
            trace = max((len(f.trace) for f in result.findings), default=0)
            goal(f"verify FJ({lanes},5) {variant}: {result.verdict}, {sorted(kinds) or 'no findings'}, trace {trace}",
                 seconds(best), f"{seconds(floor)} (build the net)", best / floor, f"< {limit:g} s, right findings", best < limit and right)
            if not right:
                failures.append(f"FJ({lanes},5) {variant}: findings {sorted(kinds)}, complete {result.complete} ({result.limit})")
            elif best >= limit:
                failures.append(f"FJ({lanes},5) {variant}: {best:.3f} s >= {limit} s")
    small, large = min(SCALE_GOALS), max(SCALE_GOALS)
    growth = ", ".join(f"{v} {times[large, v] / times[small, v]:.1f}x" for v in VARIANTS)
    print(f"growth FJ({small},5) -> FJ({large},5) ({large // small}x the lanes; {large // small}x is linear): {growth}")
    return failures


def explicit_rate(goal_rate: int = 100_000) -> list[str]:
    """The explicit search of the whole unreduced FJ(6,5) and FJ(7,5), min CPU of 3 runs each,
    against the brute-force explorer's rate on FJ(6,5) in the same run. Each must visit every
    interleaving of the lanes (6^N + 4 markings) and find nothing."""
    from goals import goal

    print(f"\n== full explicit exploration rate (goal: FJ(7,5) >= {goal_rate:,} states/s) ==")
    failures = []
    net = build_net(fork_join(6, 5), fork_join(6, 5).get("fj"))
    facts, seconds = timed(explore_full, net, 5_000_000)
    brute = facts.states / seconds
    print(f"brute force FJ(6,5): {facts.states:,} states in {seconds:.2f} s = {brute:,.0f} states/s (reference)")
    for lanes in (6, 7):
        net = build_net(fork_join(lanes, 5), fork_join(lanes, 5).get("fj"))
        runs = [timed(explore, net, 5_000_000) for _ in range(3)]
        facts, seconds = runs[0][0], min(t for _, t in runs)
        rate = facts.states / seconds
        found = facts.deadlocks or facts.unsafe or facts.improper or facts.conflicts or facts.livelock
        if facts.states != 6**lanes + 4 or not facts.complete or found:
            failures.append(f"explicit FJ({lanes},5): {facts.states:,} states, complete {facts.complete}, findings")
        figure = f"{rate:,.0f} states/s"
        if lanes == 7:
            goal(f"verify explicit FJ(7,5), {facts.states:,} states in {seconds:.2f} s", figure,
                 f"{brute:,.0f} states/s (brute force FJ(6,5))", rate / brute, f">= {goal_rate:,} states/s",
                 rate >= goal_rate)
            if rate < goal_rate:
                failures.append(f"explicit rate {rate:,.0f} states/s < {goal_rate:,}")
        else:
            print(f"explicit FJ({lanes},5): {facts.states:,} states in {seconds:.2f} s = {figure}")
    return failures


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="verifier speed on FJ(N, M)")
    parser.add_argument("--pm4py", action="store_true", help="also time pm4py's Woflan on FJ(4,5) and FJ(5,5) (minutes)")
    parser.add_argument("--pm4py-timeout", type=float, default=600.0, metavar="S", help="seconds Woflan may take per net (default 600)")
    parser.add_argument("--pm4py-venv", type=Path, metavar="DIR", help="pm4py's environment (default .venv-pm4py/, created if missing)")
    args = parser.parse_args(argv)
    failures = []
    # Issue 4's goal is ">= 1000x faster than pm4py's Woflan"; only --pm4py measures that reference.
    # The brute-force explorer is a same-run reference, not the goal's, so its ratio is reported only.
    print("== FJ(4,5): the reduced search against the brute-force explorer (reported; the goal needs --pm4py) ==")
    library = fork_join(4, 5)
    reference, ref_time = verify(library, "full")
    ref_time = min([ref_time] + [verify(library, "full")[1] for _ in range(2)])
    repeat = 200
    auto_time = auto_seconds(library, repeat)
    ratio = ref_time / auto_time
    print(f"brute force: {reference.verdict}, {reference.states} states, {ref_time * 1000:.1f} ms")
    print(f"auto:        {verify(library, 'auto')[0].verdict}, {auto_time * 1000:.3f} ms (mean of {repeat})  -> {ratio:,.0f}x faster")
    # At 1,300 markings the brute force takes ~80 ms, while auto's fixed cost (the net, the guard
    # analysis, the reduction, the report: ~0.4 ms) is most of its time; the ratio grows with N.
    brute_force_line(auto_time, ref_time)
    if not args.pm4py:
        print("             pm4py's Woflan took 194 s on FJ(4,5) on this machine class (not measured here; --pm4py measures it)")
    library = fork_join(6, 5)
    reference, ref_time = verify(library, "full")
    auto_time = auto_seconds(library, repeat)
    print(f"FJ(6,5): brute force {reference.states:,} states {ref_time:.2f} s, auto {auto_time * 1000:.3f} ms -> {ref_time / auto_time:,.0f}x")

    print("\n== FJ(16,5) and its broken variants (goal: each decided with a counterexample in < 1 s) ==")
    from goals import goal  # this folder's module; tests load this file only for fork_join

    for variant in VARIANTS:
        library = fork_join(16, 5, variant)
        floor = min(timed(build_net, library, library.get("fj"))[1] for _ in range(2))
        result, seconds = verify(library, "auto")
        goal(f"verify FJ(16,5) {variant}: {result.verdict}", f"{seconds * 1000:.1f} ms",
             f"{floor * 1000:.1f} ms (build the net)", seconds / floor, "< 1 s", seconds < 1.0)
        kinds = sorted({f.kind for f in result.findings})
        longest = max((len(f.trace) for f in result.findings), default=0)
        print(f"{variant:9s} {result.verdict:9s} {seconds * 1000:8.1f} ms  kernel states {result.states:5d}  findings {kinds}  trace length {longest}")
        expected_sound = variant == "sound"
        if result.sound != expected_sound or (not expected_sound and not all(f.trace for f in result.findings if f.kind != "dead_node")):
            failures.append(f"FJ(16,5) {variant}: unexpected verdict {result.verdict}")
        if seconds >= 1.0:
            failures.append(f"FJ(16,5) {variant}: {seconds:.2f} s")

    failures += at_scale()

    print("\n== structural reduction is linear: block-structured FJ(N,10) reduced to its kernel ==")
    for lanes in (64, 128, 256, 512):
        library = fork_join(lanes, 10)
        net = build_net(library, library.get("fj"))
        kernel, seconds = timed(reduce_net, net)
        print(f"FJ({lanes},10): {len(net.transitions):5d} transitions -> {len(kernel.transitions)} in {seconds * 1000:6.1f} ms ({seconds / len(net.transitions) * 1e6:.1f} us per transition)")

    print("\n== stubborn sets on the unreduced FJ(16,5) deadlock variant (6^16 markings in full) ==")
    net = build_net(fork_join(16, 5, "deadlock"), fork_join(16, 5, "deadlock").get("fj"))
    facts, seconds = timed(explore_stubborn, net, 1_000_000)
    print(f"stubborn: {facts.states} states, {len(facts.deadlocks)} deadlock(s), complete={facts.complete}, {seconds * 1000:.1f} ms")

    failures += explicit_rate()

    if args.pm4py:
        failures += against_pm4py(args.pm4py_timeout, args.pm4py_venv)

    print("\nall goals met" if not failures else "\nGOALS MISSED:\n  " + "\n  ".join(failures))
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
