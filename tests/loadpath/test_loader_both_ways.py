"""The model loader takes the one-line items of a big file as the bulk read decodes them (plain
dicts, each at its list's item line, ``load_tree(plain_items=True)``): every activity, location and
diagnostic must be what the full way (libyaml's events for every line) gives, for every shipped and
test model, the tricky texts of the tree's own tests and generated big models."""

from __future__ import annotations

import sys
import textwrap

import pytest
from test_yaml_events import FILES, ROOT, TRICKY

from actgen.loaders import yaml_events
from actgen.loaders.yaml_loader import load_yaml
from actgen.model.wellformed import check_activity

EDGE_CASES = [
    # items of a run that the fast paths hand on to the checks: each message at the item's line
    """
    activity: a
    layer: primitive
    nodes:
      - {id: start, kind: initial}
      - {id: b, kind: action, op: w, speed: 3}
      - {id: c, kind: nosuch}
      - {id: d.x, kind: action, op: w, duration: 2}
      - {id: -e, kind: action, op: w, duration: fast}
      - {kind: final}
      - {id: done, kind: final}
    edges:
      - {from: start, to: b}
      - {from: b, to: c, weight: 0}
      - {from: c, to: $out}
      - {from: b.ok, to: done, guard: x}
      - {from: b, to: done, colour: red}
      - {to: done}
    """,
    """
    activities:
      - {activity: x, layer: primitive}
      - activity: y
        layer: skill
        parameters:
          - {name: p, type: float, default: 1.5}
          - {name: 2q, type: int}
        outputs:
          - {name: ok, type: bool}
        lanes:
          - {name: robot, concurrent: yes}
          - {name: camera, doc: eyes}
        nodes:
          - {id: s, kind: initial, lane: robot}
          - {id: t, kind: final, lane: camera}
        flow:
          - {from: s, to: t}
    """,
    """
    activity: columns
    layer: primitive
    lanes: [l]
    nodes:
      - {id: s, kind: initial, lane: l}
      - {id: 12, kind: action, op: w, lane: l}
      - {id: b, kind: action, op: w, name: 5, duration: 2}
      - {id: c, kind: action, op: w, lane: yes, doc: x}
      - {id: d, kind: action, op: w, duration: -1.5}
      - {id: e, kind: final, lane: l}
    flow:
      - [s, 12, b]
      - [b, c, d, e]
    edges:
      - {from: s, to: $out}
      - {from: c, to: d}
    """,
]


def _load(text: str, monkeypatch, bulk: bool):
    with monkeypatch.context() as patch:
        if not bulk:
            patch.setattr(yaml_events, "find_runs", lambda _text: None)
        result = load_yaml("m.yaml", text.encode("utf-8"))
    return result.activities, result.diagnostics


def _same(text: str, monkeypatch) -> None:
    assert _load(text, monkeypatch, bulk=True) == _load(text, monkeypatch, bulk=False)


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_shipped_and_test_file_loads_the_same_both_ways(path, monkeypatch):
    _same(path.read_text(encoding="utf-8", errors="replace"), monkeypatch)


@pytest.mark.parametrize("text", TRICKY + [textwrap.dedent(t) for t in EDGE_CASES])
def test_tricky_texts_load_the_same_both_ways(text, monkeypatch):
    _same(text, monkeypatch)


def test_edge_cases_are_read_in_bulk_and_found_wrong_at_their_lines():
    text = textwrap.dedent(EDGE_CASES[0])
    tree = yaml_events.parse_tree("m.yaml", text, plain_items=True)
    assert all(type(item) is dict for key in ("nodes", "edges") for item in tree[key])  # the bulk read took them
    result = load_yaml("m.yaml", text.encode())
    assert not result.activities
    found = {(d.code, d.location.line) for d in result.diagnostics}
    assert {("unknown-key", 6), ("unknown-kind", 7), ("bad-name", 8), ("bad-name", 9), ("missing-key", 10)} <= found
    assert {("bad-value", 14), ("unknown-key", 17), ("missing-key", 18)} <= found


def test_generated_big_models_load_the_same_both_ways(monkeypatch):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_load import flow_yaml, library_activity, sequential

    for document in (sequential(300), library_activity(7, 46)):
        text = flow_yaml(document)
        activities, diagnostics = _load(text, monkeypatch, bulk=True)
        assert activities and not diagnostics
        assert (activities, diagnostics) == _load(text, monkeypatch, bulk=False)
        assert all(n.loc.line for a in activities for n in a.nodes)


def test_a_big_models_one_line_items_are_built_column_by_column(monkeypatch):
    """The column path (``yaml_columns``) builds them, and its records are the per-item path's."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_load import flow_yaml, sequential

    from actgen.loaders import yaml_columns, yaml_loader

    taken: list[str] = []
    for name in ("plain_nodes", "plain_edges"):
        real = getattr(yaml_columns, name)
        monkeypatch.setattr(yaml_loader, name, lambda *a, real=real, name=name: taken.append(name) or real(*a))
    text = flow_yaml(sequential(50)).encode()
    columns = load_yaml("m.yaml", text)
    assert taken == ["plain_nodes", "plain_edges"] and not columns.diagnostics
    monkeypatch.setattr(yaml_loader, "all_plain", lambda items: False)  # the per-item path alone
    one_by_one = load_yaml("m.yaml", text)
    assert columns.activities == one_by_one.activities and columns.activities[0].nodes[5].loc.line == 11


def test_the_column_path_refuses_what_the_per_item_path_reports():
    """Each item the column rules refuse goes the per-item way: its problem at its line, and the
    values that way converts (a number id or name as text, a whole-number duration as a float)."""
    text = textwrap.dedent(EDGE_CASES[2])
    found = [(d.code, d.location.line, d.message) for d in load_yaml("m.yaml", text.encode()).diagnostics]
    assert found == [
        ("bad-value", 9, "'lane' must be a string, got bool True"),
        ("bad-value", 13, "'flow' entries must be node ids"),
        ("bad-value", 13, "'flow' entries must be node ids"),
    ]
    fixed = text.replace("[s, 12, b]", "[s, a, b]").replace("lane: yes", "lane: l").replace("{id: 12", "{id: a")
    result = load_yaml("m.yaml", fixed.encode())
    activity = result.activities[0]
    assert not result.diagnostics and activity.node_map["b"].name == "5" and activity.node_map["b"].duration == 2.0
    problems = [(d.code, d.location.line) for d in check_activity(activity)]
    assert problems == [("unknown-parameter", 16), ("bad-duration", 10)]
