"""The shipped library, hierarchy (summaries, inlining, call paths), state bounds, FJ goals."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from actgen.errors import InputError, ModelError
from actgen.library import Library
from actgen.verify import Verifier, verify_activity, verify_library
from actgen.verify.build import build_net
from actgen.verify.stubborn import explore_stubborn

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("bench_verify", ROOT / "benchmarks" / "bench_verify.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # type: ignore[union-attr]
    return module


@pytest.mark.parametrize("method", ["auto", "explicit", "full"])
def test_shipped_library_is_sound(method):
    results = verify_library(Library.load(ROOT / "activity_models"), method)
    assert len(results) >= 19
    assert [r.activity for r in results if not r.sound] == []


def test_sound_callees_are_summarised():
    library = Library.load(ROOT / "activity_models")
    summarised = verify_activity(library, "assembly", "auto")
    inlined = verify_activity(library, "assembly", "explicit")
    assert summarised.sound and inlined.sound
    assert summarised.states < 10 < inlined.states


def test_finding_inside_a_callee_names_the_call_path(data_library):
    result = verify_activity(data_library, "top")
    (finding,) = result.findings
    assert finding.kind == "lane_conflict"
    assert finding.call_path == "top/middle/twin_moves"
    assert finding.elements == ["outer/inner/left", "outer/inner/right"]
    assert finding.file.endswith("hierarchy.yaml") and finding.line == 10
    assert finding.trace[:2] == ["start->outer", "outer"]


def test_summarised_call_occupies_the_lanes_its_callee_uses(data_library):
    result = verify_activity(data_library, "busy_robot")
    assert {f.kind for f in result.findings} == {"lane_conflict"}
    (finding,) = result.findings
    assert set(finding.elements) == {"approach", "suck"} and finding.lane == "robot"


def test_state_bound_gives_inconclusive_never_sound():
    library = _bench().fork_join(5, 5)
    result = Verifier(library, "explicit", max_states=100).verify("fj")
    assert result.verdict == "inconclusive" and "100" in result.note
    assert Verifier(library, "explicit").verify("fj").verdict == "sound"


def _signal_lanes(lanes: int) -> list[str]:
    """Lanes that each signal themselves half-way (signals break the block structure the
    reduction takes), and a decision at the end of the last lane that may skip the join."""
    text = [
        "activity: relay",
        "layer: primitive",
        "parameters: [{name: ok, type: bool}]",
        f"lanes: [{', '.join(f'l{i}' for i in range(lanes))}]",
        "nodes:",
    ]
    text += [
        "  - {id: start, kind: initial, lane: l0}",
        "  - {id: split, kind: fork, lane: l0}",
        "  - {id: both, kind: join, lane: l0}",
        "  - {id: done, kind: final, lane: l0}",
        "  - {id: check, kind: decision, lane: l0}",
        "  - {id: skip, kind: flow_final, lane: l0}",
    ]
    flow = ["  - [start, split]", "  - [both, done]"]
    for i in range(lanes):
        text += [
            f"  - {{id: a{i}, kind: action, lane: l{i}, op: work}}",
            f"  - {{id: b{i}, kind: action, lane: l{i}, op: work}}",
            f"  - {{id: tell{i}, kind: send, lane: l{i}, signal: s{i}}}",
            f"  - {{id: hear{i}, kind: accept, lane: l{i}, signal: s{i}}}",
        ]
        flow.append(f"  - [split, a{i}, tell{i}, hear{i}, b{i}, {'check' if i == lanes - 1 else 'both'}]")
    return text + [
        "flow:",
        *flow,
        "edges:",
        "  - {from: check, to: both, guard: ok}",
        "  - {from: check, to: skip, guard: else}",
    ]


def test_state_bound_still_proves_unsound_with_a_trace(tmp_path):
    lines = _signal_lanes(8)
    (tmp_path / "relay.yaml").write_text("\n".join(lines) + "\n")
    library = Library.load(tmp_path)
    library.raise_for_errors()
    bounded = Verifier(library, "explicit", max_states=2000).verify("relay")
    assert bounded.verdict == "inconclusive"  # the plain search runs out of states
    result = Verifier(library, "auto", max_states=2000).verify("relay")
    assert result.verdict == "unsound"  # the stubborn-set search still finds the deadlock
    assert [f.kind for f in result.findings] == ["deadlock"]
    assert result.findings[0].trace[-2:] == ["check->skip", "skip"]


def test_bad_input_is_an_input_error(tmp_path):
    (tmp_path / "bad.yaml").write_text("activity: x\nlayer: primitive\nnodes:\n  - {id: a, kind: nonsense}\n")
    with pytest.raises(ModelError):
        Verifier(Library.load(tmp_path))
    with pytest.raises(InputError):
        Verifier(Library.load(ROOT / "activity_models"), method="magic")
    with pytest.raises(InputError):
        verify_activity(Library.load(ROOT / "activity_models"), "no_such_activity")


@pytest.mark.parametrize(
    "variant, kinds",
    [
        ("sound", set()),
        ("deadlock", {"deadlock"}),
        ("improper", {"improper_completion"}),
        ("unsafe", {"unsafe", "improper_completion"}),
    ],
)
def test_fj_16_5_is_decided_with_the_familys_findings(variant, kinds):
    """What the verifier finds on FJ(16,5); how fast is a goal of ``make bench`` (bench_verify.py:
    FJ(16,5) each variant < 1 s, beside FJ(256,5) < 0.2 s), not a timed test."""
    result = verify_activity(_bench().fork_join(16, 5, variant), "fj")
    assert {f.kind for f in result.findings} == kinds
    assert result.verdict == ("sound" if not kinds else "unsound")
    assert all(f.trace for f in result.findings)


def test_fj_deadlock_trace_runs_every_other_lane_to_the_join():
    result = verify_activity(_bench().fork_join(16, 5, "deadlock"), "fj")
    (finding,) = result.findings
    assert len(finding.trace) == 2 + 16 * 5 + 2  # start, fork, every action, the skip branch and its flow final
    assert finding.trace.index("check->bypass") < finding.trace.index("bypass")
    assert {f"a{lane}_{step}" for lane in range(16) for step in range(5)} <= set(finding.trace)


def test_stubborn_search_is_linear_on_independent_lanes():
    library = _bench().fork_join(16, 5, "deadlock")
    facts = explore_stubborn(build_net(library, library.get("fj")), 100_000)
    assert facts.complete and len(facts.deadlocks) == 1
    assert facts.states < 16 * 5 * 4  # full space: 6**16 markings


def test_reduced_traces_are_cut_to_what_the_finding_needs():
    result = verify_activity(_bench().fork_join(16, 5, "unsafe"), "fj")
    traces = {f.kind: f.trace for f in result.findings}
    # two lanes run to the merge: start, fork, 2 x (5 actions + the merge)
    assert len(traces["unsafe"]) == 2 + 2 * 6 and traces["unsafe"][-1] == "meet->done"
    # one lane reaches the final while the other fifteen still run
    assert len(traces["improper_completion"]) == 2 + 6 + 1 and traces["improper_completion"][-1] == "done"
