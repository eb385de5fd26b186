"""A big run of one-line nodes or edges is decoded column by column (``loaders/yaml_rows.py``, no
dict per item): the activities, locations and diagnostics must be what the dict way and the full
way (libyaml's events for every line) give, whatever the run holds: items of other keys among
them, typed values, an item the column path refuses, a block item or a second run in the list."""

from __future__ import annotations

import pytest

from actgen.loaders import yaml_events, yaml_lines
from actgen.loaders.yaml_events import Rows, parse_tree
from actgen.loaders.yaml_loader import load_yaml
from actgen.loaders.yaml_rows import MIN_ROWS
from actgen.model.wellformed import check_activity

COUNT = MIN_ROWS + 40


def _model(node=lambda i: f"{{id: a{i}, kind: action, op: w, lane: l}}", middle: str = "", edges: bool = True) -> str:
    lines = ["activity: big", "layer: primitive", "lanes: [l]", "nodes:", "  - {id: start, kind: initial, lane: l}"]
    lines += [f"  - {node(i)}" for i in range(COUNT // 2)]
    lines += [middle] if middle else []
    lines += [f"  - {node(i)}" for i in range(COUNT // 2, COUNT)]
    lines += ["  - {id: done, kind: final, lane: l}"]
    if edges:
        ids = ["start", *(f"a{i}" for i in range(COUNT)), "done"]
        lines += ["edges:", *(f"  - {{from: {a}, to: {b}}}" for a, b in zip(ids, ids[1:]))]
    return "\n".join(lines) + "\n"


def _load(text: str, monkeypatch, way: str):
    with monkeypatch.context() as patch:
        if way == "dicts":
            patch.setattr(yaml_lines, "MIN_ROWS", 10**9)
        elif way == "full":
            patch.setattr(yaml_events, "find_runs", lambda _text: None)
        result = load_yaml("m.yaml", text.encode())
    return result.activities, result.diagnostics, [check_activity(a) for a in result.activities]


def _same(text: str, monkeypatch):
    columns = _load(text, monkeypatch, "columns")
    assert columns == _load(text, monkeypatch, "dicts") == _load(text, monkeypatch, "full")
    return columns


def test_a_big_run_is_read_as_columns_and_loads_as_the_dict_and_full_ways(monkeypatch):
    text = _model()
    tree = parse_tree("m.yaml", text, plain_items=True)
    assert tree["nodes"].__class__ is Rows and tree["edges"].__class__ is Rows
    assert len(tree["nodes"].run.others) == 2  # the initial and final nodes, of other keys
    activities, diagnostics, checks = _same(text, monkeypatch)
    assert activities and not diagnostics and checks == [[]]
    assert [n.loc.line for n in activities[0].nodes[:3]] == [5, 6, 7]


@pytest.mark.parametrize(
    "node",
    [
        lambda i: f"{{id: a{i}, kind: action, op: w, lane: l, duration: {i % 7}.5}}",  # floats
        lambda i: f"{{id: a{i}, kind: action, op: w, lane: l, duration: {i}}}",  # ints: the loader's floats
        lambda i: f"{{id: a{i}, kind: action, op: {'yes' if i % 3 else 'null'}, lane: l}}",  # typed texts
        lambda i: f"{{id: a{i}, kind: action, op: 2026-01-0{i % 9 + 1}, lane: l}}",  # dates
        lambda i: f"{{id: a{i}, kind: action, op: -x{i}, lane: l}}",
        lambda i: f"{{id: a{i}, kind: {'action' if i % 50 else 'nosuch'}, op: w, lane: l}}",  # refused
        lambda i: f"{{id: a{i}, kind: action, op: w, lane: l{'' if i % 60 else ', speed: 3'}}}",  # other keys
        lambda i: f"{{id: a{i}, op: w, kind: action, lane: l}}" if i % 2 else f"{{id: a{i}, kind: action, op: w}}",
        lambda i: f"{{id: a{i}, kind: action, op: w, op: v}}" if i == 5 else f"{{id: a{i}, kind: action, op: w}}",
        lambda i: f"{{id: a{i}, kind: action, op: w, lane: on}}",
    ],
)
def test_what_a_big_run_holds_loads_the_same_three_ways(node, monkeypatch):
    _same(_model(node), monkeypatch)


@pytest.mark.parametrize(
    "middle",
    [
        "  - id: block\n    kind: action\n    op: w",  # a block item between two runs
        "  - {id: b1, kind: action, op: w, args: {x: 1}}",  # an item no run takes
        "  # a comment between two runs",
    ],
)
def test_a_list_of_more_than_one_run_is_made_of_items(middle, monkeypatch):
    text = _model(middle=middle)
    tree = parse_tree("m.yaml", text, plain_items=True)
    assert tree["nodes"].__class__ is not Rows
    _same(text, monkeypatch)


def test_a_big_run_under_other_keys_stays_dicts(monkeypatch):
    text = _model(edges=False).replace("nodes:\n", "nodes:\n  - {id: x, kind: action, op: w, lane: l}\n", 1)
    text += "parameters:\n" + "".join(f"  - {{name: p{i}, type: float}}\n" for i in range(COUNT))
    tree = parse_tree("m.yaml", text, plain_items=True)
    assert tree["parameters"].__class__ is not Rows and all(type(p) is dict for p in tree["parameters"])
    _same(text, monkeypatch)


def test_activities_in_a_list_read_their_runs_as_columns(monkeypatch):
    body = _model().replace("\n", "\n    ").rstrip()
    text = "activities:\n  - " + body + "\n  - {activity: small, layer: primitive}\n"
    tree = parse_tree("m.yaml", text, plain_items=True)
    assert tree["activities"][0]["nodes"].__class__ is Rows
    activities, diagnostics, _checks = _same(text, monkeypatch)
    assert len(activities) == 2 and not diagnostics
