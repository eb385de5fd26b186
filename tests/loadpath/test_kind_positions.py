"""``Activity.kind_positions`` (a pass in C per kind) is each kind's node positions in order, kinds
in the order they first occur, as one walk of the nodes gives them, for every shipped and test
model and for a model of every kind mixed."""

from __future__ import annotations

import pytest
from test_yaml_events import FILES, ROOT

from actgen.loaders.yaml_loader import load_yaml
from actgen.model.elements import Activity, Node, NodeKind


def _walked(activity: Activity) -> dict:
    table: dict = {}
    for position, node in enumerate(activity.nodes):
        table.setdefault(node.kind, []).append(position)
    return table


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_kind_positions_are_one_walks(path):
    for activity in load_yaml(str(path), path.read_bytes()).activities:
        found = activity.kind_positions
        assert found == _walked(activity) and list(found) == list(_walked(activity))


def test_every_kind_mixed():
    kinds = list(NodeKind)
    nodes = [Node(id=f"n{i}", kind=kinds[(i * 7) % len(kinds)]) for i in range(200)]
    activity = Activity(name="mixed", layer="primitive", nodes=nodes)
    assert activity.kind_positions == _walked(activity)
    assert list(activity.kind_positions) == list(_walked(activity))
