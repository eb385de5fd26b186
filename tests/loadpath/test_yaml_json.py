"""A model written as indented JSON is read by the C decoder (``loaders/yaml_json.py``): its tree,
activities, locations and diagnostics must be what the full way (libyaml's events for every line)
gives, for every shipped and test model written as JSON, bad JSON models and texts laid out in
ways the fast path must leave to the full way."""

from __future__ import annotations

import json
import sys
import textwrap

import pytest
import yaml
from test_yaml_events import FILES, ROOT

from actgen.loaders import yaml_loader
from actgen.loaders.yaml_events import YList, YMap, parse_tree
from actgen.loaders.yaml_json import json_tree
from actgen.loaders.yaml_loader import load_yaml
from actgen.model.wellformed import check_activity


def _as_json(path, indent: int = 2) -> str | None:
    try:
        data = yaml.load(path.read_text(encoding="utf-8"), Loader=yaml.CSafeLoader)
    except (yaml.YAMLError, UnicodeDecodeError):
        return None
    if not isinstance(data, (dict, list)):
        return None
    return json.dumps(data, indent=indent, default=str)


JSON_FILES = [(p, t) for p in FILES if (t := _as_json(p)) is not None]


def _same_tree(fast, full, where: str = "root") -> None:
    """``fast`` is ``full`` with each flat mapping of a list left a plain dict at its item line."""
    if isinstance(full, YMap):
        assert list(fast) == list(full), where
        if fast.__class__ is YMap:
            assert (fast.line, fast.key_lines) == (full.line, full.key_lines), where
        for key in full:
            _same_tree(fast[key], full[key], f"{where}.{key}")
    elif isinstance(full, YList):
        assert fast.__class__ is YList and len(fast) == len(full), where
        assert (fast.line, fast.item_lines) == (full.line, full.item_lines), where
        for index, (mine, theirs) in enumerate(zip(fast, full)):
            if mine.__class__ is dict:  # at its item line, every value a scalar
                assert theirs.line == full.item_lines[index], where
            _same_tree(mine, theirs, f"{where}[{index}]")
    else:
        assert fast.__class__ is full.__class__ and fast == full, (where, fast, full)


def _load(text: str, monkeypatch, fast: bool):
    with monkeypatch.context() as patch:
        if not fast:
            patch.setattr(yaml_loader, "json_tree", lambda _text: None)
        result = load_yaml("m.json", text.encode("utf-8"))
    checks = [check_activity(activity) for activity in result.activities]
    return result.activities, result.diagnostics, checks


def _same(text: str, monkeypatch) -> None:
    assert _load(text, monkeypatch, fast=True) == _load(text, monkeypatch, fast=False)


@pytest.mark.parametrize("path,text", JSON_FILES, ids=lambda v: str(v.relative_to(ROOT)) if hasattr(v, "parts") else "")
def test_every_shipped_and_test_model_as_json_reads_and_loads_the_same_both_ways(path, text, monkeypatch):
    tree = json_tree(text)
    assert tree is not None  # json.dumps(indent=2) of every model the tests hold is taken
    _same_tree(tree, parse_tree("m.json", text, one_line_items=False))
    _same(text, monkeypatch)


def test_other_indents_and_a_final_line_break_are_taken_too(monkeypatch):
    path, _text = next((p, t) for p, t in JSON_FILES if "flow" in t and "nodes" in t)
    for indent in (1, 4, 0):
        for text in (_as_json(path, indent), _as_json(path, indent) + "\n"):
            tree = json_tree(text)
            assert tree is not None, (indent, text[-3:])
            _same_tree(tree, parse_tree("m.json", text, one_line_items=False))
            _same(text, monkeypatch)


BAD_MODEL = {
    "activity": "bad",
    "layer": "primitive",
    "lanes": ["l", {"name": "m", "concurrent": "maybe"}],
    "parameters": [{"name": "p", "type": "float", "default": [1, 2]}, {"name": "2q"}],
    "nodes": [
        {"id": "start", "kind": "initial"},
        {"id": "b", "kind": "action", "op": "w", "speed": 3},
        {"id": "c", "kind": "nosuch"},
        {"id": "d.x", "kind": "action", "op": "w", "duration": "fast"},
        {"kind": "final"},
        {"id": "e", "kind": "action", "op": "w", "args": {"x": {"y": [1, {}]}}, "outputs": [{"name": "ok"}]},
        {"id": "done", "kind": "final"},
    ],
    "flow": [["start", "b", 7], ["b", "done"]],
    "edges": [{"from": "b", "to": "c", "weight": 0}, {"to": "done"}, {"from": "b", "to": "done", "colour": "red"}],
}
BAD_GRAPH = {  # loads, but the single-activity checks find the problems (a node's line in each)
    "activity": "graph",
    "layer": "primitive",
    "nodes": [
        {"id": "start", "kind": "initial"},
        {"id": "a", "kind": "action", "op": "w", "lane": "nowhere", "duration": 1.5},
        {"id": "a", "kind": "fork"},
        {"id": "lost", "kind": "action", "op": "w"},
        {"id": "done", "kind": "final"},
    ],
    "edges": [{"from": "start", "to": "a"}, {"from": "a", "to": "done"}, {"from": "a", "to": "ghost"}],
}


def test_a_bad_json_model_is_reported_as_the_full_way_reports_it(monkeypatch):
    text = json.dumps(BAD_MODEL, indent=2)
    activities, diagnostics, _checks = _load(text, monkeypatch, fast=True)
    assert not activities and diagnostics
    _same(text, monkeypatch)
    lines = text.split("\n")
    speed = next(number for number, line in enumerate(lines, 1) if '"speed"' in line)
    item = next(number for number, line in enumerate(lines, 1) if '"id": "b"' in line) - 1  # its "{"
    found = {(d.code, d.location.line) for d in diagnostics}
    assert ("unknown-key", speed) in found and speed != item  # the key's own line, not the item's


def test_a_json_model_the_checks_refuse_names_each_nodes_line(monkeypatch):
    text = json.dumps(BAD_GRAPH, indent=2)
    activities, diagnostics, checks = _load(text, monkeypatch, fast=True)
    assert activities and not diagnostics and checks[0]
    _same(text, monkeypatch)
    lines = text.split("\n")
    lost = next(number for number, line in enumerate(lines, 1) if '"id": "lost"' in line) - 1
    assert lost in {d.location.line for d in checks[0]}


def test_a_big_json_model_takes_the_column_path(monkeypatch):
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_load import library_activity, sequential

    for document in (sequential(2000), library_activity(3, 46)):
        text = json.dumps(document, indent=1)
        tree = json_tree(text)
        assert tree is not None
        _same_tree(tree, parse_tree("m.json", text, one_line_items=False))
        activities, diagnostics, checks = _load(text, monkeypatch, fast=True)
        assert activities and not diagnostics and checks == [[]]
        assert "_nodes_columns" in activities[0].__dict__  # no record made per node at load
        assert (activities, diagnostics, checks) == _load(text, monkeypatch, fast=False)


LEFT_TO_THE_FULL_WAY = [
    '{\n  "activity": "a",\n  "activity": "b",\n  "layer": "primitive"\n}',  # a key twice
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "doc": 1e5\n}',  # YAML 1.1: text
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "doc": 1.0e+5\n}',
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "doc": NaN\n}',
    '{\n  "activity": "a\\ud83d\\ude00",\n  "layer": "primitive"\n}',  # a surrogate pair: libyaml refuses it
    '{\n  "activity": "a",\n\n  "layer": "primitive"\n}',  # a blank line
    '{\n  "activity": "a", \n  "layer": "primitive"\n}',  # a trailing space
    '{\n  "activity": "a"\n  , "layer": "primitive"\n}',  # a comma first
    '{\n  "activity":\n  "a",\n  "layer": "primitive"\n}',  # a key alone on its line
    '{\n  "activity"\n  : "a",\n  "layer": "primitive"\n}',
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "lanes": ["l", "m"]\n}',  # two values on a line
    '{"activity": "a", "layer": "primitive"}',  # on one line
    '{\n\t"activity": "a",\n\t"layer": "primitive"\n}',  # tabs
    '{\r\n  "activity": "a",\r\n  "layer": "primitive"\r\n}',
    '{\n  "activity": "\x7f",\n  "layer": "primitive"\n}',
    '{\n  "activity": "a\u2028b",\n  "layer": "primitive"\n}',  # a line break to YAML
    '{\n  "activity": "a\x85b",\n  "layer": "primitive"\n}',
    '{\n  "activity": "a\ufeffb",\n  "layer": "primitive"\n}',
    '{\n  "activity": "a\x9fb",\n  "layer": "primitive"\n}',  # unprintable to YAML
    '{\n  "' + "k" * 1100 + '": 1,\n  "activity": "a",\n  "layer": "primitive"\n}',  # longer than libyaml's keys
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "nodes": [\n    {\n      "' + "k" * 1100 + '": 1\n    }\n  ]\n}',
    "[\n" * 250 + "]\n" * 250,  # deeper than the event pass allows
    '{\n  "activity": "a",\n  "layer": "primitive"\n}\n{\n}',  # two documents
    '{\n  "activity": "a",\n  "layer": "primitive",\n}',  # not JSON
]


@pytest.mark.parametrize("text", LEFT_TO_THE_FULL_WAY)
def test_what_the_fast_path_cannot_vouch_for_goes_the_full_way(text, monkeypatch):
    assert json_tree(text) is None
    _same(text, monkeypatch)


TAKEN = [
    '{\n  "activity": "caf\u00e9 \u4e00 \U0001f600",\n  "layer": "primitive"\n}',
    '{\n  "activity": "a\\u00e9\\n\\t\\"\\\\\\/",\n  "layer": "primitive"\n}',  # escapes YAML reads alike
    '{\n  "activity": "a",\n  "layer": "primitive",\n  "doc": "- {x: y}, [a] # no comment: &b *c !d"\n}',
]


@pytest.mark.parametrize("text", TAKEN)
def test_text_both_readers_take_alike_is_taken(text, monkeypatch):
    tree = json_tree(text)
    assert tree is not None
    _same_tree(tree, parse_tree("m.json", text, one_line_items=False))
    _same(text, monkeypatch)


def test_json_values_are_typed_as_yaml_types_them(monkeypatch):
    text = textwrap.dedent(
        """\
        {
          "activity": "a",
          "layer": "primitive",
          "parameters": [
            {
              "name": "p",
              "type": "float",
              "default": -0.5
            },
            {
              "name": "q",
              "default": 12345678901234567890
            },
            {
              "name": "r",
              "default": null
            },
            {
              "name": "s",
              "default": "yes"
            },
            {
              "name": "t",
              "default": true
            }
          ]
        }"""
    )
    tree = json_tree(text)
    assert [p["default"] for p in tree["parameters"]] == [-0.5, 12345678901234567890, None, "yes", True]
    _same_tree(tree, parse_tree("m.json", text, one_line_items=False))
    _same(text, monkeypatch)
