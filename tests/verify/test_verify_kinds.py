"""One hand-written model per finding kind: each triggers exactly its kind, in every method."""

from __future__ import annotations

import pytest

from actgen.verify import KINDS, METHODS, Verifier

MODELS = {
    "deadlock": ("deadlock_model", "deadlock.yaml", ["both"]),
    "no_branch": ("no_branch_model", "no_branch.yaml", ["dec"]),
    "livelock": ("livelock_model", "livelock.yaml", ["again", "gripped", "retry"]),
    "improper_completion": ("improper_model", "improper_completion.yaml", ["done", "look"]),
    "unsafe": ("unsafe_model", "unsafe.yaml", ["meet -> log"]),
    "dead_node": ("dead_node_model", "dead_node.yaml", ["recover"]),
    "lane_conflict": ("lane_conflict_model", "lane_conflict.yaml", ["move", "suck"]),
    "unmatched_signal": ("unmatched_model", "unmatched_signal.yaml", ["tell"]),
}


def test_every_kind_has_a_model():
    assert set(MODELS) == set(KINDS)


@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("kind", sorted(MODELS))
def test_model_triggers_exactly_its_kind(data_library, kind, method):
    activity, filename, elements = MODELS[kind]
    result = Verifier(data_library, method).verify(activity)
    assert result.verdict == "unsound"
    assert {f.kind for f in result.findings} == {kind}
    first = result.findings[0]
    assert first.elements == elements
    assert first.file.endswith(filename) and isinstance(first.line, int) and first.line > 1
    if kind != "dead_node":
        assert first.trace and first.trace[0].startswith("start")


@pytest.mark.parametrize("method", sorted(METHODS))
def test_signal_handshake_is_sound(data_library, method):
    result = Verifier(data_library, method).verify("signals_model")
    assert result.verdict == "sound" and result.findings == []


def test_deadlock_trace_is_the_shortest_run(data_library):
    result = Verifier(data_library, "auto").verify("deadlock_model")
    (finding,) = result.findings
    # both lanes must have moved and the decision taken its else branch into the flow final
    assert len(finding.trace) == 6 and finding.trace[:2] == ["start->split", "split"]
    assert set(finding.trace[2:]) == {"move", "look", "check->skip", "skip"}
    assert finding.trace.index("move") < finding.trace.index("check->skip") < finding.trace.index("skip")
    assert "check -> both" in finding.message


def test_lane_conflict_names_lane_and_both_actions(data_library):
    (finding,) = Verifier(data_library, "auto").verify("lane_conflict_model").findings
    assert finding.lane == "robot"
    assert [loc["line"] for loc in finding.locations] == [8, 9]
    assert finding.trace == ["start->split", "split"]


def test_improper_completion_names_the_leftover(data_library):
    (finding,) = Verifier(data_library, "full").verify("improper_model").findings
    assert finding.trace[-1] == "done" and "look" in finding.message


TRAPS = {
    # the initial node offers one token: only one successor runs, so the join starves
    "initial_is_not_a_fork": (
        "[{id: start, kind: initial}, {id: a, kind: action, op: x}, {id: b, kind: action, op: y},"
        " {id: both, kind: join}, {id: done, kind: final}]",
        "[[start, a, both, done], [start, b, both]]",
        {"deadlock", "dead_node"},
    ),
    # an action with one edge from each decision branch waits for both (implicit join)
    "action_joins_implicitly": (
        "[{id: start, kind: initial}, {id: pick, kind: decision}, {id: a, kind: action, op: x},"
        " {id: b, kind: action, op: y}, {id: c, kind: action, op: z}, {id: done, kind: final}]",
        "[[start, pick], [a, c, done], [b, c]]",
        {"deadlock", "dead_node"},
    ),
    # fork, then a merge: the action after the merge runs twice
    "fork_merge_runs_twice": (
        "[{id: start, kind: initial}, {id: split, kind: fork}, {id: m, kind: merge},"
        " {id: c, kind: action, op: z, lane: free}, {id: end, kind: flow_final}]",
        "[[start, split, m, c, end], [split, m]]",
        {"unsafe"},
    ),
    # decision branches that meet at a merge: sound
    "decision_merge_is_sound": (
        "[{id: start, kind: initial}, {id: pick, kind: decision}, {id: a, kind: action, op: x},"
        " {id: b, kind: action, op: y}, {id: m, kind: merge}, {id: done, kind: final}]",
        "[[start, pick], [a, m, done], [b, m]]",
        set(),
    ),
}


@pytest.mark.parametrize("trap", sorted(TRAPS))
@pytest.mark.parametrize("method", ["auto", "full"])
def test_fuml_traps(tmp_path, trap, method):
    from actgen.library import Library

    nodes, flow, kinds = TRAPS[trap]
    text = (
        "activity: trap\nlayer: primitive\nparameters: [{name: c, type: bool}]\n"
        "lanes: [{name: free, concurrent: true}]\n"
        f"nodes: {nodes}\nflow: {flow}\n"
    )
    if "pick" in nodes:
        text += "edges:\n  - {from: pick, to: a, guard: c}\n  - {from: pick, to: b, guard: else}\n"
    (tmp_path / "trap.yaml").write_text(text)
    library = Library.load(tmp_path)
    library.raise_for_errors()
    result = Verifier(library, method).verify("trap")
    assert {f.kind for f in result.findings} == kinds
