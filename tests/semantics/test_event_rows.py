"""A run records its events as rows (``trace.EventRows``); ``ExecutionResult.events`` makes them
``Event`` objects when first read, and the JSON is the same whether or not they were read."""

from __future__ import annotations

import io
import json
from dataclasses import replace

from actgen.cli.output import print_json
from actgen.semantics import Event, EventKind, Status, execute
from actgen.semantics.trace import EventRows, as_row, critical_chain

RACE = """
activities:
  - activity: slow
    layer: primitive
    lanes: [vision]
    outputs: [{name: result, type: int}]
    nodes:
      - {id: start, kind: initial, lane: vision}
      - {id: grind, kind: action, op: noop, duration: 10, lane: vision}
      - {id: done, kind: final, lane: vision}
    flow: [start, grind, done]
  - activity: add
    layer: primitive
    outputs: [{name: result, type: int}]
    nodes:
      - {id: start, kind: initial}
      - {id: plus, kind: action, op: IntegerPlus, args: {x: 2, y: 3}, outputs: [result]}
      - {id: done, kind: final}
    flow: [start, plus, done]
    edges:
      - {from: plus.result, to: $result}
  - activity: race
    layer: primitive
    lanes: [robot, vision]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: split, kind: fork, lane: robot}
      - {id: quick, kind: action, op: noop, duration: 1, lane: robot}
      - {id: long, kind: call, behavior: slow, lane: vision}
      - {id: stop, kind: final, lane: robot}
      - {id: end, kind: flow_final, lane: vision}
    flow: [[start, split, quick, stop], [split, long, end]]
  - activity: outer
    layer: primitive
    lanes: [robot]
    nodes:
      - {id: start, kind: initial, lane: robot}
      - {id: sum, kind: call, behavior: add, lane: robot}
      - {id: inner, kind: call, behavior: race, lane: robot}
      - {id: after, kind: action, op: noop, duration: 2, lane: robot}
      - {id: done, kind: final, lane: robot}
    flow: [start, sum, inner, after, done]
"""


def _json(result, lazy: bool) -> str:
    out = io.StringIO()
    print_json(result.to_json(lazy_events=lazy), out, pretty=False)
    return out.getvalue()


def test_events_read_late_are_the_events_the_run_made(model):
    result = execute(model(RACE), "outer")
    assert result.status is Status.IMPROPER_COMPLETION, result.message
    before, before_lazy = _json(result, False), _json(result, True)  # written from the rows
    events = result.events
    assert events is result.events  # made once: identities stay (the Gantt marks events by id)
    assert all(type(e) is Event for e in events)
    (grind,) = [e for e in events if e.node == "grind"]
    assert grind.cancelled and grind.end == 1.0 and grind.start == 0.0  # cut short when race's final ran
    (race,) = [e for e in events if e.path == "outer/race"]
    assert race.kind is EventKind.CALL and race.end == 1.0 and race.outputs == {}
    (sum_call,) = [e for e in events if e.path == "outer/add"]
    assert sum_call.outputs == {"result": 5} and sum_call.depth == 0
    assert _json(result, False) == before and _json(result, True) == before_lazy  # written from the events
    assert json.loads(before)["events"][[e.node for e in events].index("grind")]["cancelled"] is True


def test_the_rows_hold_every_field_of_the_events_in_order(model):
    result = execute(model(RACE), "outer")
    rows = result.__dict__["events"]
    assert isinstance(rows, EventRows) and len(rows) == len(result.events)
    assert [as_row(e) for e in result.events] == rows.rows
    assert critical_chain(rows.rows) == critical_chain(result.events) == result.critical_events


def test_replaced_events_are_the_ones_written(model):
    result = execute(model(RACE), "outer")
    extra = Event(9.0, 9.5, "robot", "x", "outer/x", "outer", EventKind.ACTION, "x")
    grown = replace(result, events=[*result.events, extra])
    assert grown.events[-1] is extra and len(grown.events) == len(result.events) + 1
    assert json.loads(_json(grown, True))["events"][-1] == extra.to_json()
    assert json.loads(_json(result, True))["events"] == json.loads(_json(grown, True))["events"][:-1]
