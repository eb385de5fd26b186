"""``simulate --json`` writes events through ``EventStream.encoded``: the same text the standard
library's encoder makes of ``Event.to_json``, for every kind of value an event holds."""

from __future__ import annotations

import io
import json

from actgen.cli.output import print_json
from actgen.semantics.trace import Event, EventKind, EventStream

EVENTS = [
    Event(0.0, 1.5, "robot", "a1", "seq/a1", "seq", EventKind.ACTION, "a1", "w"),
    Event(1.5, 1.5, None, "c", "seq/sub#2", "seq", EventKind.CALL, "c", "sub", 1),
    Event(0.1 + 0.2, 1e300, 'l"\\\n', "ünï", "seq/ünï", "seq", EventKind.SEND, "x", None, cancelled=True),
    Event(float("inf"), float("nan"), "l", "x", "p", "seq", EventKind.ACCEPT, "x"),
    Event(-float("inf"), 3, "l", "y", "p", "seq", EventKind.ACTION, "y"),
]


def test_encoded_events_are_what_the_standard_encoder_writes():
    encoder = json.JSONEncoder(separators=(",", ":"))
    expected = [encoder.encode([e.to_json() for e in EVENTS[k : k + 2]])[1:-1] for k in range(0, len(EVENTS), 2)]
    assert list(EventStream(EVENTS).encoded(2)) == expected


def test_the_streamed_payload_is_the_json_of_the_dicts():
    streamed, plain = io.StringIO(), io.StringIO()
    print_json({"a": 1, "events": EventStream(EVENTS), "z": [2]}, streamed, pretty=False)
    print_json({"a": 1, "events": [e.to_json() for e in EVENTS], "z": [2]}, plain, pretty=False)
    assert streamed.getvalue() == plain.getvalue()
    assert json.loads(streamed.getvalue().replace("NaN", "0").replace("Infinity", "1"))["events"][2]["cancelled"]


def test_an_empty_trace_is_an_empty_list():
    out = io.StringIO()
    print_json({"events": EventStream([])}, out, pretty=False)
    assert out.getvalue() == '{"events":[]}\n'


def test_a_piece_of_finite_float_times_is_written_as_json_writes_it():
    """The fast path of a piece (every time a finite float): big, tiny, negative zero, float
    subclasses and ints sent the slow way, an overflowing sum too."""

    class Seconds(float):
        def __repr__(self) -> str:
            return "Seconds(...)"  # a subclass's own repr is not what json writes

    events = [
        Event(0.0, 1e-320, "l", "a", "s/a", "s", EventKind.ACTION, "a"),
        Event(-0.0, 123456789.125, None, "b", "s/b", "s", EventKind.CALL, "b"),
        Event(1e308, 1e308, "l", "c", "s/c", "s", EventKind.ACTION, "c"),  # the sum overflows
        Event(Seconds(2.5), 3, "l", "d", "s/d", "s", EventKind.ACTION, "d"),
        Event(0.1, 0.30000000000000004, "l", "e", "s/e", "s", EventKind.ACTION, "e"),
    ]
    encoder = json.JSONEncoder(separators=(",", ":"))
    for size in (1, 2, 5):
        expected = [
            encoder.encode([e.to_json() for e in events[k : k + size]])[1:-1] for k in range(0, len(events), size)
        ]
        assert list(EventStream(events).encoded(size)) == expected
