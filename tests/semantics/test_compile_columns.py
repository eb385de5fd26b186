"""The executor's compiled form read straight from a loader's columns (``semantics/columns.py``) is
the one compiled from the records (``compiled.compile_records``), field by field, for every
shipped and test model; and a run of a plain model makes no node or edge record at all."""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import pytest
from semantics_support import SHIPPED

from actgen.errors import ModelError, SourceLocation
from actgen.library import Library
from actgen.model.elements import Activity, Columns, Edge, Node, NodeKind
from actgen.semantics import DefaultDevices, execute
from actgen.semantics.compiled import compile_activity
from actgen.semantics.executor import run_compiled
from actgen.semantics.inputs import bind_inputs

DATA = Path(__file__).resolve().parents[1] / "data"
MODEL_FILES = sorted(
    [*SHIPPED.rglob("*.yaml"), *SHIPPED.rglob("*.json"), *DATA.glob("xmi/*.xmi"), *DATA.glob("invalid/*.yaml")]
)


def _columns(records: tuple, kind: type) -> Columns:
    return Columns(kind.build, kind.FIELDS, {f: [getattr(r, f) for r in records] for f in kind.FIELDS}, len(records))


def _rebuilt(activity: Activity, nodes: bool, edges: bool) -> Activity:
    """``activity`` again, its nodes and/or edges given as columns (records not made)."""
    return Activity(
        activity.name, activity.layer, activity.doc, activity.parameters, activity.outputs, activity.lanes,
        _columns(activity.nodes, Node) if nodes else tuple(activity.nodes),
        _columns(activity.edges, Edge) if edges else tuple(activity.edges), activity.loc,
    )  # fmt: skip


def _compiled(activity: Activity):
    """The compiled form, or the diagnostics (everything in them) of the error compiling it."""
    try:
        return compile_activity(activity)
    except ModelError as exc:
        return [(d.code, d.message, str(d.location), d.element) for d in exc.diagnostics]


def _assert_same(mine, theirs) -> None:
    if isinstance(theirs, list) or isinstance(mine, list):
        assert mine == theirs
        return
    assert len(mine.nodes) == len(theirs.nodes) and len(mine.edges) == len(theirs.edges)
    for left, right in [*zip(mine.nodes, theirs.nodes), *zip(mine.edges, theirs.edges)]:
        assert type(left) is type(right)
        for field in fields(left):
            if field.name == "test":  # a closure: the same guard compiled, or none
                assert (left.test is None) == (right.test is None)
            elif field.name not in ("fire", "finish"):  # (filled in by the run)
                assert getattr(left, field.name) == getattr(right, field.name), (left, field.name)
    assert (mine.param_edges, mine.roots, mine.root_accepts, mine.single_action) == (
        theirs.param_edges, theirs.roots, theirs.root_accepts, theirs.single_action)  # fmt: skip


# What the shipped and test models lack: a flow final, weights, two flows into one pin, a
# parameter into a pin, a $ argument, whole-number and expression durations, starts without a token.
EXTRA = """
activity: extra
layer: primitive
parameters: [{name: speed, type: float, default: 1.0}]
lanes: [robot, {name: cam, concurrent: true}]
nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: lone, kind: action, op: w, duration: 2, lane: cam}
  - {id: hear, kind: accept, signal: go}
  - {id: tell, kind: send, signal: go}
  - {id: one, kind: action, op: value, args: {value: 1}, outputs: [{name: result, type: int}]}
  - {id: two, kind: action, op: value, args: {value: 2}, outputs: [{name: result, type: int}]}
  - {id: add, kind: action, op: IntegerPlus, args: {y: $speed}, outputs: [{name: result, type: int}]}
  - {id: slow, kind: action, op: w, duration: "speed * 2", lane: robot, args: {speed: $speed}}
  - {id: twice, kind: join}
  - {id: stop, kind: flow_final}
  - {id: done, kind: final}
edges:
  - {from: start, to: one}
  - {from: start, to: two}
  - {from: one.result, to: add.x}
  - {from: two.result, to: add.x}
  - {from: $speed, to: slow.speed}
  - {from: add, to: slow}
  - {from: slow, to: twice, weight: 2}
  - {from: lone, to: twice}
  - {from: twice, to: done}
  - {from: hear, to: stop}
"""


@pytest.fixture(scope="module")
def activities(tmp_path_factory) -> list[Activity]:
    extra = tmp_path_factory.mktemp("models") / "extra.yaml"
    extra.write_text(EXTRA)
    found = []
    for path in [*MODEL_FILES, extra]:
        found += Library.load([path]).activities.values()
    whole = (Node("start", "initial"), Node("a", "action", op="w", duration=2), Node("end", "final"))  # (an int)
    return [*found, Activity("whole", "primitive", nodes=whole, edges=(Edge("start", "a"), Edge("a", "end")))]


def test_the_models_cover_every_shape_the_column_compile_hands_on(activities):
    nodes = [n for a in activities for n in a.nodes]
    edges = [e for a in activities for e in a.edges]
    assert {n.kind for n in nodes} == set(NodeKind) and len(activities) > 40
    assert any(n.args for n in nodes) and any(n.decision_input for n in nodes) and any(n.outputs for n in nodes)
    assert {type(n.duration) for n in nodes} == {int, float, str, type(None)}
    assert any(e.guard for e in edges) and any(e.source_pin for e in edges) and any(e.target_pin for e in edges)
    assert any(e.source.startswith("$") for e in edges) and any(e.target.startswith("$") for e in edges)
    assert any(e.weight > 1 for e in edges)


@pytest.mark.parametrize("nodes, edges", [(True, True), (True, False), (False, True)])
def test_every_model_compiles_the_same_from_columns_as_from_records(activities, nodes, edges):
    for activity in activities:
        from_columns = _rebuilt(activity, nodes, edges)
        form = _compiled(from_columns)
        _assert_same(form, _compiled(_rebuilt(activity, False, False)))
        if not isinstance(form, list):
            assert ("nodes" in from_columns.__dict__) is not nodes  # read from the columns, no record made


def _broken(**edge: str) -> Activity:
    duration = edge.pop("duration", None)
    nodes = (Node("start", "initial", loc=_at(1)), Node("a", "action", op="w", duration=duration, loc=_at(2)),
             Node("end", "final", loc=_at(3)))  # fmt: skip
    edges = (Edge("start", "a", loc=_at(4)), Edge(**{"source": "a", "target": "end", "loc": _at(5), **edge}))
    return Activity("broken", "primitive", nodes=nodes, edges=edges, loc=_at(0))


def _at(line: int) -> SourceLocation:
    return SourceLocation("broken.yaml", line)


@pytest.mark.parametrize(
    "activity, code, line",
    [
        (_broken(guard="x <"), "guard-syntax", 5),
        (_broken(duration="1 +"), "duration-syntax", 2),
        (_broken(target="nowhere"), "unknown-node", 5),
    ],
)
def test_a_model_that_cannot_be_compiled_fails_the_same_from_columns(activity, code, line):
    expected = _compiled(_rebuilt(activity, False, False))
    assert expected[0][0] == code and expected[0][2] == f"broken.yaml:{line}"
    assert _compiled(_rebuilt(activity, True, True)) == expected


PLAIN = """\
activities:
- activity: plain
  layer: primitive
  lanes: [robot, {name: camera, concurrent: true}]
  nodes:
  - {id: start, kind: initial, lane: robot}
  - {id: split, kind: fork, lane: robot}
  - {id: a1, kind: action, op: w, lane: robot, duration: 2.0}
  - {id: a2, kind: action, op: noop, lane: camera}
  - {id: a3, kind: action, op: noop, name: third}
  - {id: a4, kind: action, op: w, lane: camera, duration: 0.5}
  - {id: sync, kind: join, lane: robot}
  - {id: again, kind: merge}
  - {id: done, kind: final, lane: robot}
  edges:
  - {from: start, to: split}
  - {from: split, to: a1}
  - {from: split, to: a2}
  - {from: a2, to: a3}
  - {from: a3, to: a4}
  - {from: a1, to: sync}
  - {from: a4, to: sync}
  - {from: sync, to: again}
  - {from: again, to: done}
"""


def test_a_run_of_a_plain_model_makes_no_record(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE", "off")  # (writing the load cache reads the records)
    path = tmp_path / "plain.yaml"
    path.write_text(PLAIN)
    library = Library.load([path])
    library.raise_for_errors()
    activity = library.get("plain")
    assert "nodes" not in activity.__dict__ and "edges" not in activity.__dict__  # the loader's columns
    result = execute(library, "plain", devices=DefaultDevices())
    assert "nodes" not in activity.__dict__ and "edges" not in activity.__dict__
    assert result.ok and result.makespan == 2.0 and result.steps == 9
    records = _rebuilt(activity, False, False)
    _assert_same(compile_activity(activity), compile_activity(records))
    again = run_compiled(compile_activity(records), {"plain": records}, bind_inputs(records, {}), DefaultDevices())
    assert json.dumps(again.to_json()) == json.dumps(result.to_json())


def test_of_two_nodes_that_cannot_be_compiled_the_first_is_reported_from_columns():
    """The nodes of other shapes are compiled in node order: the first bad one is named, as from
    the records (they had been taken in a set's order: {3, 8} iterates 8 first)."""
    durations = {3: "bogus ((", 8: "also bad (("}
    nodes = (
        Node("s", "initial", loc=_at(1)),
        *(Node(f"a{i}", "action", op="w", duration=durations.get(i, 1.0), loc=_at(1 + i)) for i in range(1, 12)),
        Node("f", "final", loc=_at(13)),
    )
    ids = [n.id for n in nodes]
    edges = tuple(Edge(a, b, loc=_at(20 + k)) for k, (a, b) in enumerate(zip(ids, ids[1:])))
    activity = Activity("two_bad", "primitive", nodes=nodes, edges=edges, loc=_at(0))
    expected = _compiled(_rebuilt(activity, False, False))
    assert expected[0][:4] == ("duration-syntax", expected[0][1], "broken.yaml:4", "a3")
    for nodes_as_columns, edges_as_columns in ((False, True), (True, True), (True, False)):
        assert _compiled(_rebuilt(activity, nodes_as_columns, edges_as_columns)) == expected
