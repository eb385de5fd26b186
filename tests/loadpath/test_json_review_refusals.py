"""What the indented-JSON fast path (``loaders/yaml_json.py``) and the node columns
(``loaders/yaml_columns.py``) once took that the full way refuses: a key written twice on a line
that holds two values, a node id holding a line break, a key whose escapes make it longer than
libyaml's limit, and an id or name ending in a line break (``$`` matched before it)."""

from __future__ import annotations

import json

import pytest
from test_yaml_json import _load, _same

from actgen.loaders.yaml_columns import plain_nodes
from actgen.loaders.yaml_events import YList
from actgen.loaders.yaml_json import json_tree
from actgen.loaders.yaml_keys import ID_PATTERN, NAME_PATTERN
from actgen.loaders.yaml_loader import load_yaml

_TAIL = '\n  "layer": "primitive",\n  "lanes": [\n    "robot"\n  ]\n}'
TWICE = [
    '{\n  "activity": "a", "activity": "b",' + _TAIL,  # the reviewer's: one line, two values, one lost
    '{\n  "activity": "a", "activity": "b",\n  "doc": "say \\"hi\\"",' + _TAIL,  # a quote escaped
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "nodes": [\n    {\n      "id": "s", "id": "t",\n'
    '      "kind": "initial"\n    }\n  ]\n}',  # in a flat mapping of a list
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "parameters": [\n    {\n      "name": "p",\n'
    '      "default": {\n        "x": 1, "x": 2\n      }\n    }\n  ]\n}',  # in a nested mapping
]


@pytest.mark.parametrize("text", TWICE, ids=["top", "quoted", "flat", "nested"])
def test_a_key_written_twice_on_a_line_with_two_values_goes_the_full_way(text, monkeypatch):
    assert json_tree(text) is None
    _activities, diagnostics, _checks = _load(text, monkeypatch, fast=True)
    twice = [d for d in diagnostics if "appears twice in one mapping" in d.message]
    line = next(number for number, row in enumerate(text.split("\n"), 1) if row.count(":") == 2)
    assert twice and twice[0].location.line == line
    _same(text, monkeypatch)


def test_a_text_with_an_escaped_quote_and_no_key_twice_is_still_taken(monkeypatch):
    text = '{\n  "activity": "a",\n  "doc": "say \\"hi\\": \\"x\\"",' + _TAIL
    tree = json_tree(text)
    assert tree is not None and tree["doc"] == 'say "hi": "x"'
    _same(text, monkeypatch)


def _nodes(count: int, odd: str) -> str:
    nodes = [{"id": "s", "kind": "initial", "lane": "robot"}]
    nodes += [{"id": f"a{i}", "kind": "action", "lane": "robot", "op": "w"} for i in range(count)]
    nodes += [{"id": odd, "kind": "final", "lane": "robot"}]
    document = {"activity": "a", "layer": "primitive", "lanes": ["robot"], "nodes": nodes}
    return json.dumps(document, indent=2)


@pytest.mark.parametrize("count", [0, 300])
def test_a_node_id_holding_a_line_break_is_named_as_the_full_way_names_it(count, monkeypatch):
    text = _nodes(count, "f\nx")
    assert json_tree(text) is not None  # the tree is right; the node columns must refuse the id
    activities, diagnostics, _checks = _load(text, monkeypatch, fast=True)
    line = next(number for number, row in enumerate(text.split("\n"), 1) if '"f\\nx"' in row)
    assert not activities
    assert [(d.message, d.location.line) for d in diagnostics] == [
        ("'id' value 'f\\nx' is not a valid name (letters, digits, '_' and '-')", line)
    ]
    _same(text, monkeypatch)


def test_the_node_columns_refuse_any_id_with_a_line_break():
    for ids in (["s\nx", "f"], ["s", "f\n"], ["s\n", "f"], ["s", "\nf"]):
        items = YList({"id": node_id, "kind": "action"} for node_id in ids)
        items.item_lines = list(range(1, len(ids) + 1))
        assert plain_nodes(items, "m.yaml") is None, ids
    items = YList({"id": node_id, "kind": "action"} for node_id in ("s", "f"))
    items.item_lines = [1, 2]
    assert plain_nodes(items, "m.yaml") is not None


def test_an_id_or_a_name_ending_in_a_line_break_is_refused():
    assert ID_PATTERN.match("s\n") is None and NAME_PATTERN.match("p\n") is None
    assert ID_PATTERN.match("s-1") and NAME_PATTERN.match("p_1")
    text = (
        'activity: a\nlayer: primitive\nlanes: [robot]\nparameters:\n  - {name: "p\\n", type: float}\n'
        'nodes:\n  - {id: "s\\n", kind: initial, lane: robot}\n  - {id: f, kind: final, lane: robot}\n'
    )
    result = load_yaml("m.yaml", text.encode())
    found = {(d.location.line, d.message.split(" is ")[0]) for d in result.diagnostics}
    assert (5, "'name' value 'p\\n'") in found and (7, "'id' value 's\\n'") in found, found


LONG = [("\\u00e9" * 171, 0, ""), ("\\u00e9" * 900, 0, ""), ("k" * 1000, 30, ""), ("k" * 100, 950, 'say \\"hi\\"')]


@pytest.mark.parametrize("key,spaces,doc", LONG, ids=["escapes-171", "escapes-900", "spaces-30", "quoted-spaces-950"])
def test_a_key_written_longer_than_libyamls_limit_goes_the_full_way(key, spaces, doc, monkeypatch):
    """libyaml counts the written characters up to the ':': an escape is six, spaces before the ':' count."""
    text = '{\n  "activity": "a",\n  "doc": "' + doc + '",\n  "parameters": [\n    {\n      "name": "p",\n'
    text += '      "default": {\n        "'
    text += key + '"' + " " * spaces + ": 1\n      }\n    }\n  ]," + _TAIL
    assert json_tree(text) is None
    _activities, diagnostics, _checks = _load(text, monkeypatch, fast=True)
    assert [d.code for d in diagnostics] == ["yaml-syntax"], diagnostics  # libyaml's limit, its line
    _same(text, monkeypatch)


@pytest.mark.parametrize(
    "key,spaces", [("\\u00e9" * 160, 0), ("k" * 1000, 0), ("k" * 980, 10)], ids=["escapes", "plain", "spaces"]
)
def test_a_key_within_libyamls_limit_is_taken(key, spaces, monkeypatch):
    text = '{\n  "activity": "a",\n  "parameters": [\n    {\n      "name": "p",\n      "default": {\n        "'
    text += key + '"' + " " * spaces + ": 1\n      }\n    }\n  ]," + _TAIL
    assert json_tree(text) is not None
    assert load_yaml("m.json", text.encode()).diagnostics == []
    _same(text, monkeypatch)


SPLIT_EMPTY = [  # an empty container over two lines (a line with no value) and a line with two values
    '{\n  "activity": "a", "layer": "primitive",\n  "outputs": [\n  ],\n  "lanes": [\n    "robot"\n  ]\n}',
    '{\n  "activity": "a", "layer": "primitive",\n  "doc": {\n  },\n  "lanes": [\n    "robot"\n  ]\n}',
]


@pytest.mark.parametrize("text", SPLIT_EMPTY, ids=["list", "mapping"])
def test_an_empty_container_split_over_two_lines_goes_the_full_way(text, monkeypatch):
    """Its closing line holds no value, so one line holding two values elsewhere evened the count
    of lines: every later element's line was one off."""
    assert json_tree(text) is None
    _same(text, monkeypatch)
    assert json_tree(json.dumps(json.loads(text), indent=2)) is not None  # (json.dump writes [] and {})
