"""The checks' column verdicts (``model.wellformed_columns``) only ever say "nothing to report"
where the per-record walk finds nothing: every check gives the same diagnostics with its verdict
and without it, on every shipped and test model and on plain models with one thing wrong each.
And a plain big model is loaded and checked without a node or edge record being made, records
made on first read equal to the per-item path's."""

from __future__ import annotations

import sys
import textwrap

import pytest
from test_loader_both_ways import EDGE_CASES
from test_yaml_events import FILES, ROOT, TRICKY

from actgen.library import Library
from actgen.loaders import yaml_loader
from actgen.loaders.yaml_loader import load_yaml
from actgen.model import wellformed
from actgen.model.wellformed import check_activity

sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_load import flow_yaml, library_activity  # noqa: E402

VERDICTS = ("arities_hold", "no_guards", "node_to_node", "plain_fields", "reached_in_flow_order")
PLAIN = flow_yaml(library_activity(3, 8))
# one thing wrong each, in a model the column path takes whole
BROKEN = {
    "missing op": ("{id: a1, kind: action, lane: robot, op: noop, duration: 0.5}",
                   "{id: a1, kind: action, lane: robot}"),
    "negative duration": ("{id: a2, kind: action, lane: robot, op: noop, duration: 0.5}",
                          "{id: a2, kind: action, lane: robot, op: noop, duration: -0.5}"),
    "nan duration": ("{id: a2, kind: action, lane: robot, op: noop, duration: 0.5}",
                     "{id: a2, kind: action, lane: robot, op: noop, duration: .nan}"),
    "huge duration": ("duration: 0.5}", "duration: 1e9}"),
    "expression duration": ("{id: a3, kind: action, lane: robot, op: noop, duration: 0.5}",
                            "{id: a3, kind: action, lane: robot, op: noop, duration: speedy}"),
    "unknown lane": ("{id: a5, kind: action, lane: vision", "{id: a5, kind: action, lane: camera"),
    "duplicate id": ("{id: a6, kind: action", "{id: a5, kind: action"),
    "call without behaviour": ("{id: a7, kind: action, lane: vision, op: noop, duration: 0.5}",
                               "{id: a7, kind: call, lane: vision}"),
    "send without signal": ("{id: a7, kind: action, lane: vision, op: noop, duration: 0.5}",
                            "{id: a7, kind: send, lane: vision}"),
    "fork of one": ("- [split, a4, a5, a6, a7, sync]", "- [a3, a4, a5, a6, a7, sync]"),
    "join of one": ("- [split, a4, a5, a6, a7, sync]", "- [split, a4, a5, a6, a7]"),
    "edge out of final": ("- [start, split, a0, a1, a2, a3, sync, done]",
                          "- [start, split, a0, a1, a2, a3, sync, done, a0]"),
    "edge into initial": ("- [split, a4, a5, a6, a7, sync]", "- [split, a4, a5, a6, a7, sync, start]"),
    "unknown node": ("- [split, a4, a5, a6, a7, sync]", "- [split, a4, a5, nosuch, a6, a7, sync]"),
    "no final": ("{id: done, kind: final, lane: robot}", "{id: done, kind: merge, lane: robot}"),
    "no initial": ("{id: start, kind: initial, lane: robot}", "{id: start, kind: merge, lane: robot}"),
    "unreachable": ("- [split, a4, a5, a6, a7, sync]", "- [split, a4, a5, a7, sync]"),
}  # fmt: skip
# nothing wrong, but not plain: each verdict hands it to the walk
UNUSUAL = {
    "accept": ("{id: a7, kind: action, lane: vision, op: noop, duration: 0.5}",
               "{id: a7, kind: accept, lane: vision, signal: go}"),
    "decision": ("{id: a7, kind: action, lane: vision, op: noop, duration: 0.5}",
                 "{id: a7, kind: decision, lane: vision}"),
    "backward edge": ("- [split, a4, a5, a6, a7, sync]", "- [split, a4, a6, a5, a7, sync]"),
    "expression duration": ("duration: 0.5}", "duration: 2 * speed}"),
}  # fmt: skip


def _texts() -> list[str]:
    texts = [path.read_text(encoding="utf-8", errors="replace") for path in FILES]
    texts += TRICKY + [textwrap.dedent(text) for text in EDGE_CASES] + [PLAIN]
    for old, new in [*BROKEN.values(), *UNUSUAL.values()]:
        assert old in PLAIN
        texts.append(PLAIN.replace(old, new, 1))
    return texts


def _checks(text: str, monkeypatch, verdicts: bool) -> list[list]:
    """Each activity's checks, with the verdicts or with each one forced to "look at the records"."""
    with monkeypatch.context() as patch:
        if not verdicts:
            for name in VERDICTS:
                patch.setattr(wellformed, name, lambda *args: False)
        return [check_activity(activity) for activity in load_yaml("m.yaml", text.encode()).activities]


@pytest.mark.parametrize("text", _texts())
def test_each_check_finds_the_same_with_its_column_verdict_and_without(text, monkeypatch):
    assert _checks(text, monkeypatch, verdicts=True) == _checks(text, monkeypatch, verdicts=False)


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_a_plain_model_with_one_thing_wrong_is_reported(case):
    old, new = BROKEN[case]
    (activity,) = load_yaml("m.yaml", PLAIN.replace(old, new, 1).encode()).activities
    assert check_activity(activity), case  # the verdicts above compared something, not two empty lists


def test_a_plain_library_is_checked_without_making_a_record(tmp_path, monkeypatch):
    monkeypatch.setenv("ACTGEN_CACHE", "off")
    for index in range(3):
        (tmp_path / f"gen_{index}.yaml").write_text(flow_yaml(library_activity(index, 12)))
    library = Library.load(tmp_path)
    assert library.ok and len(library.activities) == 3
    for activity in library.activities.values():
        assert "_nodes_columns" in activity.__dict__ and "_edges_columns" in activity.__dict__  # none made
        assert activity.node_count == 16 and len(activity.nodes) == 16 and len(activity.edges) == 16
        assert "_nodes_columns" not in activity.__dict__  # made once, on the first read
        assert activity.nodes[5].loc.line == 13 and activity.edges[0].loc.line == activity.edges[1].loc.line


def test_records_made_from_columns_are_the_per_item_paths(monkeypatch):
    lazy = load_yaml("m.yaml", PLAIN.encode()).activities
    kinds, ids = lazy[0].kinds, lazy[0].node_column("id")  # columns read before the records
    monkeypatch.setattr(yaml_loader, "all_plain", lambda items: False)
    monkeypatch.setattr(yaml_loader, "chain_edges", lambda *args: False)
    eager = load_yaml("m.yaml", PLAIN.encode()).activities
    assert "nodes" in eager[0].__dict__ and "edges" in eager[0].__dict__
    assert lazy == eager
    assert kinds == [node.kind for node in eager[0].nodes] and ids == [node.id for node in eager[0].nodes]
