"""``DefaultDevices`` answers every device operation with its nominal time and no outputs, so a
run with exactly that handler asks it nothing (no request, no result per action). Any other
handler, a subclass that changes nothing included, is asked: both ways must give the same run,
event for event, and the same failure for a duration no handler may return."""

from __future__ import annotations

import dataclasses

import pytest

from actgen.library import Library
from actgen.model.elements import Activity, Edge, Lane, Layer, Node, NodeKind
from actgen.semantics import DefaultDevices, execute, sample_inputs


class _Asked(DefaultDevices):
    """The same answers, through the request path (not the exact class): counts its calls."""

    def __init__(self) -> None:
        self.calls = 0

    def run(self, request):
        self.calls += 1
        return super().run(request)


def _snapshot(result) -> dict:
    data = result.to_json()
    data["events"] = [dataclasses.asdict(e) for e in result.events]
    return data


@pytest.mark.parametrize("policy", ["ordered", "random"])
def test_shipped_models_run_the_same_unasked(shipped, policy):
    asked_total = 0
    for name, activity in shipped.activities.items():
        inputs = sample_inputs(activity)
        asked = _Asked()
        through_requests = _snapshot(execute(shipped, name, inputs, devices=asked, policy=policy, seed=5))
        assert _snapshot(execute(shipped, name, inputs, devices=DefaultDevices(), policy=policy, seed=5)) == (
            through_requests
        ), name
        asked_total += asked.calls
    assert asked_total > 100  # the comparison went through device operations at all


def _chain(duration: float) -> Library:
    nodes = [Node("start", NodeKind.INITIAL), Node("move", NodeKind.ACTION, lane="robot", op="move", duration=duration),
             Node("done", NodeKind.FINAL)]  # fmt: skip
    edges = [Edge("start", "move"), Edge("move", "done")]
    return Library.from_activities([Activity("a", Layer.PRIMITIVE, nodes=tuple(nodes), edges=tuple(edges))])


@pytest.mark.parametrize("duration", [float("inf"), float("nan"), -1.0])
def test_a_duration_no_handler_may_return_fails_the_same_way(duration):
    library = _chain(duration)  # refused by validate; execute still refuses to run on it
    unasked = execute(library, "a", devices=DefaultDevices())
    asked = execute(library, "a", devices=_Asked())
    assert unasked.status.value == "failed" and "must be a number of seconds >= 0" in unasked.message
    named = asked.message.replace("_Asked", "DefaultDevices")  # the message names the handler's class
    assert (unasked.status, unasked.message, len(unasked.events)) == (asked.status, named, len(asked.events))
    assert "a/move" in unasked.message and "DefaultDevices" in unasked.message


def test_actions_that_wait_for_their_lane_run_the_same_unasked():
    """A fork into three actions of one sequential lane (two wait) and one of a concurrent lane."""
    ids = ["a", "b", "c", "d"]
    nodes = [Node("start", NodeKind.INITIAL), Node("split", NodeKind.FORK), Node("sync", NodeKind.JOIN),
             Node("done", NodeKind.FINAL)]  # fmt: skip
    nodes += [Node(i, NodeKind.ACTION, lane="robot" if i != "d" else "camera", op="move", duration=0.5 + k,
                   args={"speed": k}) for k, i in enumerate(ids)]  # fmt: skip
    edges = [Edge("start", "split"), Edge("sync", "done")]
    edges += [Edge("split", i) for i in ids] + [Edge(i, "sync") for i in ids]
    lanes = (Lane("robot"), Lane("camera", concurrent=True))
    activity = Activity("a", Layer.PRIMITIVE, lanes=lanes, nodes=tuple(nodes), edges=tuple(edges))
    library = Library.from_activities([activity])
    assert library.ok, library.diagnostics
    asked = _Asked()
    expected = _snapshot(execute(library, "a", devices=asked))
    assert _snapshot(execute(library, "a", devices=DefaultDevices())) == expected and asked.calls == 4
    robot = [e for e in expected["events"] if e["lane"] == "robot"]
    assert [e["start"] for e in robot] == [0.0, 0.5, 2.0] and expected["makespan"] == 4.5
