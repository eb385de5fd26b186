"""The executor's compiled form of an activity: integer-indexed nodes and edges (``compiled.py``
makes it from a model, ``plan.py`` from a cached plan; the run reads nothing else).

Nodes and edges get integer ids (model order). Each node keeps its incoming edges grouped the way
fUML fires it: an action needs one token from every control edge (implicit join) and one value on
every input pin, where several flows into the same pin form one group any of which will do.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from actgen.model.elements import Activity, NodeKind
from actgen.model.expr import Compiled, Expr
from actgen.semantics.builtins import Builtin

NO_NODE = -1  # an edge end that is the activity's own parameter ($name) or output
_NO_ARGS: Mapping[str, Any] = MappingProxyType({})  # the arguments of most nodes: one shared, read-only

# Nodes that fire on a token from any one incoming edge; the others wait for all their inputs.
ANY_INPUT_KINDS = frozenset({NodeKind.MERGE, NodeKind.DECISION, NodeKind.FORK, NodeKind.FINAL, NodeKind.FLOW_FINAL})


@dataclass(slots=True)
class CEdge:
    index: int
    source: int
    target: int
    source_pin: str | None
    target_pin: str | None
    guard: Expr | None
    is_else: bool
    weight: int
    param: str | None  # $name source: the activity parameter it carries
    output: str | None  # $name target: the activity output it fills
    test: Compiled | None = None  # the guard as a closure over the environment (compile_expr)


@dataclass(slots=True)
class InputGroup:
    """Edges into one input of a node: ``pin`` None means one control edge (needs ``weight``)."""

    pin: str | None
    edges: tuple[int, ...]
    weight: int = 1


@dataclass(slots=True)
class CNode:
    index: int
    id: str
    kind: NodeKind
    lane: str | None
    sequential: bool
    op: str | None
    builtin: Builtin | None
    behavior: str | None
    signal: str | None
    literal_args: Mapping[str, Any]
    param_args: Mapping[str, str]
    duration: float | Expr
    pins: tuple[str, ...]
    groups: tuple[InputGroup, ...]
    outgoing: tuple[int, ...]
    decision_input: int | None = None  # edge index of a decision's decision-input flow
    decision_name: str | None = None  # or the name whose current value is the decision value
    label: str = ""
    # Precomputed flags: testing enum members (Python-level __hash__) on every step is slow.
    any_input: bool = False  # fires on a token from any one incoming edge (merge, fork, ...)
    is_accept: bool = False
    instant: bool = False  # a built-in with no duration outside any sequential lane: no timing needed
    fire: Any = None  # the firing rule, filled in by the executor on first use
    finish: tuple | None = None  # a plain timed action's constants, for its end (timed.Constants, finish_plain)


@dataclass
class CompiledActivity:
    activity: Activity
    nodes: list[CNode]
    edges: list[CEdge]
    param_edges: list[int] = field(default_factory=list)
    roots: list[int] = field(default_factory=list)
    root_accepts: list[int] = field(default_factory=list)
    single_action: bool = False  # a primitive's one device operation: label it by its caller
    steps: list[Any] | None = None  # per-node step closures, built by ``steps.steps_of`` on first run

    @property
    def name(self) -> str:
        return self.activity.name

    def edge_text(self, index: int) -> str:
        """Edge ``index`` as messages name it (from the model: only a message needs it)."""
        return self.activity.edges[index].describe()
