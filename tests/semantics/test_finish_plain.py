"""A timed action with one control edge in, no output pins and one unguarded edge out to a node
ends through ``timed.finish_plain`` instead of ``Run.complete_action``: the same lane release (the
next waiting action begins), token, queue order and events. Each model runs with the specialised
steps and with every node on the general rule (``SPECIALISED`` emptied, so no node has a plain
finish), and the two runs must agree in every field of every event."""

from __future__ import annotations

import dataclasses

import pytest

from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind, Pin
from actgen.semantics import NominalDevices, execute
from actgen.semantics import compiled as compiled_module
from actgen.semantics import steps as steps_module


def _snapshot(result) -> dict:
    data = result.to_json()
    data["events"] = [dataclasses.asdict(e) for e in result.events]
    data["critical_events"] = list(result.critical_events)
    return data


def _both(monkeypatch, library: Library, **options) -> tuple[dict, dict, int]:
    """(specialised run, general run, how many nodes ended through finish_plain's shape)."""
    monkeypatch.setattr(compiled_module, "_COMPILED", {})
    fast = _snapshot(execute(library, "a", **options))
    plain = sum(n.finish is not None for c in compiled_module._COMPILED.values() for n in c.nodes)
    monkeypatch.setattr(compiled_module, "_COMPILED", {})
    monkeypatch.setattr(steps_module, "SPECIALISED", {})
    general = _snapshot(execute(library, "a", **options))
    monkeypatch.undo()
    return fast, general, plain


def _lanes_model() -> Library:
    """Two chains of timed actions from a fork, both on one sequential lane (one waits for the
    other at every step), a third on a concurrent lane, one action with a pin (the general end)."""
    nodes = [Node("start", NodeKind.INITIAL), Node("split", NodeKind.FORK), Node("sync", NodeKind.JOIN),
             Node("done", NodeKind.FINAL)]  # fmt: skip
    chains = {"a": "robot", "b": "robot", "c": "camera"}
    edges = [Edge("start", "split"), Edge("sync", "done")]
    for chain, lane in chains.items():
        ids = [f"{chain}{k}" for k in range(4)]
        nodes += [Node(i, NodeKind.ACTION, lane=lane, op="move", duration=0.25 * (k + 1)) for k, i in enumerate(ids)]
        edges += [Edge("split", ids[0]), *(Edge(x, y) for x, y in zip(ids, ids[1:])), Edge(ids[-1], "sync")]
    nodes.append(Node("look", NodeKind.ACTION, lane="camera", op="detect", duration=0.5, outputs=(Pin("seen"),)))
    edges += [Edge("c3", "look"), Edge("look", "sync")]
    edges.remove(Edge("c3", "sync"))
    lanes = (Lane("robot"), Lane("camera", concurrent=True))
    activity = Activity("a", Layer.PRIMITIVE, lanes=lanes, nodes=tuple(nodes), edges=tuple(edges))
    library = Library.from_activities([activity])
    assert library.ok, library.diagnostics
    return library


@pytest.mark.parametrize("devices", [None, NominalDevices()], ids=["timing", "nominal"])
@pytest.mark.parametrize(("policy", "seed"), [("ordered", 0), ("random", 1), ("random", 7)])
def test_actions_waiting_for_their_lane_end_the_same(monkeypatch, devices, policy, seed):
    fast, general, plain = _both(monkeypatch, _lanes_model(), devices=devices, policy=policy, seed=seed)
    assert fast == general
    assert plain == 12  # every action of the three chains has the plain shape, 'look' (a pin) not
    robot = [e for e in fast["events"] if e["lane"] == "robot"]
    # the robot lane is shared: its eight actions run one after another, 5 s in all
    assert all(x["end"] <= y["start"] for x, y in zip(robot, robot[1:])) and len(robot) == 8
    assert fast["makespan"] == 5.0 and fast["status"] == "completed"


def test_a_chain_of_one_lane_ends_each_action_before_the_next_starts(monkeypatch):
    nodes = [Node("start", NodeKind.INITIAL), Node("done", NodeKind.FINAL)]
    nodes += [Node(f"a{k}", NodeKind.ACTION, lane="l", op="w", duration=1.0) for k in range(5)]
    ids = ["start", *(f"a{k}" for k in range(5)), "done"]
    activity = Activity("a", Layer.PRIMITIVE, lanes=(Lane("l"),), nodes=tuple(nodes),
                        edges=tuple(Edge(x, y) for x, y in zip(ids, ids[1:])))  # fmt: skip
    fast, general, plain = _both(monkeypatch, Library.from_activities([activity]))
    assert fast == general and plain == 5
    assert [(e["start"], e["end"], e["after"]) for e in fast["events"]] == [
        (float(k), float(k + 1), k - 1 if k else None) for k in range(5)
    ]
