"""The hand-written frozen records (``actgen.records``) behave as the frozen dataclasses they
replace: same constructor arguments and defaults, equality, hash, repr, copies and refused
assignment; and ``semantics``' builder (``actgen.model.records.fast_builder``) still makes its
dataclass records as their own constructor does."""

from __future__ import annotations

import copy
import dataclasses
import pickle
import subprocess
import sys

import pytest

from actgen.errors import Diagnostic, Severity, SourceLocation
from actgen.model.elements import Activity, Edge, EdgeKind, Lane, Layer, Node, NodeKind, Parameter, Pin
from actgen.model.records import fast_builder

HERE = SourceLocation("m.yaml", 7)

CASES = [
    (Node, ("a", NodeKind.ACTION), {"lane": "l", "op": "w", "loc": HERE}),
    (Node, ("b", "decision"), {}),  # a kind given as text becomes the enum
    (Node, ("c", NodeKind.ACTION, "C", None, None, "w", {"x": 1}, 0.5, None, [Pin("ok")], None, "", HERE), {}),
    (Edge, ("a", "b"), {"guard": "x > 1", "kind": "object"}),
    (Parameter, ("p",), {"range": [0, 1], "has_default": True, "default": 2}),
    (Pin, ("ok",), {"range": [1, 2]}),
    (Lane, ("robot",), {"concurrent": True}),
    (SourceLocation, ("m.yaml", 3), {}),
    (Diagnostic, ("c", "m", HERE), {"hint": "h", "severity": Severity.WARNING}),
]


@dataclasses.dataclass(frozen=True)
class _Twin:  # the dataclass shape the records had: what their repr and equality must stay
    a: object
    b: object = None


@pytest.mark.parametrize(("cls", "args", "kwargs"), CASES)
def test_a_record_copies_compares_and_prints_as_a_dataclass_did(cls, args, kwargs):
    made = cls(*args, **kwargs)
    assert type(made) is cls and made == cls(*args, **kwargs)
    assert made.replace() == made and made.model_copy() == made and copy.deepcopy(made) == made
    assert pickle.loads(pickle.dumps(made)) == made and copy.copy(made) == made
    assert list(cls.model_fields) == list(cls.FIELDS) and made.values() == tuple(getattr(made, f) for f in cls.FIELDS)
    shown = ", ".join(f"{name}={getattr(made, name)!r}" for name in cls.FIELDS)
    assert repr(made) == f"{cls.__qualname__}({shown})"
    if cls is not Node:  # a node holds a dict: unhashable, as the dataclass was
        assert hash(made) == hash(cls(*args, **kwargs))
    else:
        with pytest.raises(TypeError):
            hash(made)
    changed = made.replace(**{cls.FIELDS[0]: "other"})
    assert changed != made and getattr(changed, cls.FIELDS[0]) == "other"
    assert made != _Twin(1) and (made == object()) is False


def test_the_shape_of_repr_is_the_dataclass_one():
    assert repr(SourceLocation("f", 1)) == "SourceLocation(file='f', line=1, xmi_id=None)"
    assert repr(_Twin(1)) == "_Twin(a=1, b=None)"  # the form the records keep


def test_a_record_is_frozen_and_gets_its_own_defaults():
    first, second = Node("a", NodeKind.ACTION), Node("b", NodeKind.ACTION)
    with pytest.raises(AttributeError):
        first.id = "z"  # type: ignore[misc]
    with pytest.raises(AttributeError, match="frozen"):  # what code written for dataclasses catches
        del first.kind
    with pytest.raises(AttributeError):
        SourceLocation("f").line = 3  # type: ignore[misc]
    assert first.args == {} and first.args is not second.args  # one dict each
    assert first.outputs == () and first.kind is NodeKind.ACTION and first.loc == SourceLocation()


def test_a_record_refuses_what_the_dataclass_refused():
    with pytest.raises(TypeError):
        Edge("a")  # type: ignore[call-arg]
    with pytest.raises(ValueError):
        Node("a", "no-such-kind")
    with pytest.raises(TypeError):
        Node("a", NodeKind.ACTION).replace(colour="red")
    assert Edge("a", "b", kind="object").kind is EdgeKind.OBJECT


def test_an_activity_caches_tables_and_a_copy_builds_them_afresh():
    nodes = (Node("s", "initial"), Node("e", "final"))
    activity = Activity("a", "primitive", nodes=list(nodes), edges=[Edge("s", "e")])
    assert activity.layer is Layer.PRIMITIVE and activity.nodes == nodes and activity.edges.__class__ is tuple
    assert activity.node_map == {"s": nodes[0], "e": nodes[1]}
    with pytest.raises(AttributeError):
        activity.name = "b"  # type: ignore[misc]
    copied = activity.model_copy(update={"nodes": nodes[:1]})
    assert list(copied.node_map) == ["s"] and list(activity.node_map) == ["s", "e"]
    assert copy.deepcopy(activity) == activity and activity.model_copy(deep=True) == activity
    assert repr(activity).startswith("Activity(name='a', layer=<Layer.PRIMITIVE: 'primitive'>, doc=''")


def test_validate_starts_without_dataclasses():
    """The start-up share the records saved: the metamodel, the diagnostics and the loaders come
    without ``dataclasses`` (and the ``inspect`` it imports), and no module on that path needs ``typing``."""
    code = (
        "import sys; import actgen.library, actgen.loaders.cache_codec, actgen.cli.validate; "
        "print(sorted(m for m in ('dataclasses', 'inspect', 'typing') if m in sys.modules))"
    )
    found = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert found.stdout.strip() == "[]", found.stdout + found.stderr


def test_the_semantics_builder_makes_what_the_constructor_makes():
    @dataclasses.dataclass(frozen=True, slots=True)
    class Request:
        op: str
        args: dict = dataclasses.field(default_factory=dict)
        timeout: float = 1.0

        def __post_init__(self) -> None:
            object.__setattr__(self, "op", self.op.strip())

    build = fast_builder(Request)
    made = build(" move ", {"x": 1})
    assert type(made) is Request and made == Request(" move ", {"x": 1}) and made.op == "move"
    assert build("a").args == {} and build("a").args is not build("b").args
    with pytest.raises(dataclasses.FrozenInstanceError):
        made.op = "z"  # type: ignore[misc]
    assert fast_builder(Request, post_init=False)(" x ").op == " x "
