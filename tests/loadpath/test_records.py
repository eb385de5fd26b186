"""``Record.build`` (``actgen.model.records.fast_builder``) makes the same frozen record as the
record's own constructor: the loaders build every node, edge and location through it."""

from __future__ import annotations

import copy
import dataclasses

import pytest

from actgen.errors import SourceLocation
from actgen.model.elements import Edge, EdgeKind, Node, NodeKind, Parameter, Pin
from actgen.model.records import fast_builder

HERE = SourceLocation("m.yaml", 7)


@pytest.mark.parametrize(
    ("cls", "args", "kwargs"),
    [
        (Node, ("a", NodeKind.ACTION), {"lane": "l", "op": "w", "loc": HERE}),
        (Node, ("b", "decision"), {}),  # a kind given as text: __post_init__ makes it the enum
        (Node, ("c", NodeKind.ACTION, "C", None, None, "w", {"x": 1}, 0.5, None, [Pin("ok")], None, "", HERE), {}),
        (Edge, ("a", "b"), {"guard": "x > 1", "kind": "object"}),
        (Parameter, ("p",), {"range": [0, 1], "has_default": True, "default": 2}),
        (SourceLocation, ("m.yaml", 3), {}),
    ],
)
def test_build_makes_what_the_constructor_makes(cls, args, kwargs):
    build = getattr(cls, "build", None) or fast_builder(cls)
    made, expected = build(*args, **kwargs), cls(*args, **kwargs)
    assert type(made) is cls and made == expected and repr(made) == repr(expected)
    if cls is not Node:  # a node holds a dict: unhashable either way
        assert hash(made) == hash(expected)
    assert dataclasses.replace(made) == expected and copy.deepcopy(made) == expected


def test_a_built_record_is_frozen_and_gets_its_own_defaults():
    first, second = Node.build("a", NodeKind.ACTION), Node.build("b", NodeKind.ACTION)
    with pytest.raises(dataclasses.FrozenInstanceError):
        first.id = "z"  # type: ignore[misc]
    assert first.args == {} and first.args is not second.args  # default_factory: one dict each
    assert first.outputs == () and first.kind is NodeKind.ACTION


def test_build_refuses_what_the_constructor_refuses():
    with pytest.raises(TypeError):
        Edge.build("a")  # type: ignore[call-arg]
    with pytest.raises(ValueError):
        Node.build("a", "no-such-kind")
    assert Edge.build("a", "b", kind="object").kind is EdgeKind.OBJECT


def test_a_builder_without_post_init_makes_the_same_record_from_finished_values():
    """The loader's fast path passes a NodeKind, a tuple of pins, an EdgeKind: skipping
    ``__post_init__`` then gives the very record the constructor gives."""
    node = fast_builder(Node, post_init=False)(
        "a", NodeKind.ACTION, "", "l", None, "w", {}, 0.5, None, (), None, "", HERE
    )
    edge = fast_builder(Edge, post_init=False)("a", "b", None, None, None, 1, EdgeKind.CONTROL, "", HERE)
    assert type(node) is Node and node == Node("a", NodeKind.ACTION, lane="l", op="w", duration=0.5, loc=HERE)
    assert type(edge) is Edge and edge == Edge("a", "b", loc=HERE) and hash(edge) == hash(Edge("a", "b", loc=HERE))
    # and it is what skips the conversion: text stays text (the loader never passes any)
    assert fast_builder(Edge, post_init=False)("a", "b", kind="object").kind == "object"
