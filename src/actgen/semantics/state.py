"""Run-time state of one activity execution: tokens on edges, and the fUML readiness rules.

Tokens sit on edges. A control node with several outgoing edges offers *one* token to all of them
(the first target to take it wins and the other offers go stale); an action or fork puts its own
copy on each edge. ``live[e]`` counts the takeable tokens on edge ``e``; ``active`` counts what keeps
the execution alive (tokens, running nodes, decisions that found no branch), so an execution with
``active == 0`` has finished.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from typing import Any

from actgen.errors import ActgenError
from actgen.model.expr import ExpressionError, evaluate
from actgen.semantics.form import NO_NODE, CNode, CompiledActivity, InputGroup


class RunFailure(ActgenError):
    """Stops a run with status ``failed``; the message names the node or edge."""


def check_duration(value: Any, path: str, what: str) -> float:
    """A duration in seconds: a finite number >= 0, else the run fails naming the node."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise RunFailure(f"{path}: {what} must be a number of seconds >= 0, got {value!r}"[:300])
    return float(value)


class Token:
    """A control token (``is_object`` False) or an object token, possibly carrying null.

    ``cause`` is the index of the action event whose end produced it (for the critical path);
    ``edges`` lists the edges a shared offer sits on."""

    __slots__ = ("value", "is_object", "cause", "alive", "edges")

    def __init__(self, value: Any, is_object: bool, cause: int | None, edges: tuple[int, ...] | None = None):
        self.value = value
        self.is_object = is_object
        self.cause = cause
        self.alive = True
        self.edges = edges


class Execution:
    """One run of one activity (the root, or a callee under a call node)."""

    __slots__ = (
        "compiled",
        "path",
        "parent",
        "call_node",
        "call_event",
        "depth",
        "action_label",
        "queues",
        "live",
        "busy",
        "queued",
        "counts",
        "env",
        "outputs",
        "active",
        "children",
        "running",
        "blocked",
        "done",
        "callee_counts",
        "unfired_accepts",
        "fired_accepts",
        "start_cause",
        "last_cause",
        "params",
        "step",
    )

    def __init__(
        self, compiled: CompiledActivity, path: str, parent: Execution | None, call_node: int | None, depth: int
    ):
        edge_count = len(compiled.edges)
        node_count = len(compiled.nodes)
        self.compiled = compiled
        self.path = path
        self.parent = parent
        self.call_node = call_node
        self.call_event: int | None = None
        self.depth = depth
        self.action_label = ""  # a single-action callee's events are labelled by the calling node
        self.queues: list[deque[Token] | None] = [None] * edge_count  # made on first use: big models stay cheap
        self.live = [0] * edge_count
        self.busy = [False] * node_count
        self.queued = [False] * node_count
        self.counts = [0] * node_count
        self.params: dict[str, Any] = {}
        self.env: dict[str, Any] = {}
        self.outputs: dict[str, Any] = {}
        self.active = 0
        self.children: dict[int, Execution] = {}
        self.running: dict[int, Any] = {}
        self.blocked: list[tuple[int, str]] = []
        self.done = False
        self.callee_counts: dict[str, int] = {}
        self.unfired_accepts = 0
        self.fired_accepts: set[int] = set()
        self.start_cause: int | None = None
        self.last_cause: int | None = None
        self.step: list[Any] = compiled.steps or []  # per-node step closures (steps.steps_of)

    def node_path(self, node: CNode) -> str:
        return f"{self.path}/{node.id}"

    def arguments(self, node: CNode, pins: dict[str, Any]) -> dict[str, Any]:
        """A node's inputs: literal ``args``, ``$name`` args read from the parameters, then pins."""
        if not node.param_args and not pins:
            return dict(node.literal_args)
        args = dict(node.literal_args)
        params = self.params
        for name, param in node.param_args.items():
            args[name] = params.get(param)
        args.update(pins)
        return args

    def nominal_duration(self, node: CNode) -> float:
        """The node's ``duration``: a number, or an expression of the activity's parameters."""
        if isinstance(node.duration, float):
            return node.duration
        try:
            value = evaluate(node.duration, self.params)
        except ExpressionError as exc:
            raise RunFailure(f"{self.node_path(node)}: duration: {exc}") from None
        return check_duration(value, self.node_path(node), "duration")

    # --- tokens ---------------------------------------------------------------------------------

    def put(self, edge: int, token: Token) -> int:
        """Put ``token`` on ``edge``; returns the target node (or NO_NODE for an output edge)."""
        cedge = self.compiled.edges[edge]
        if cedge.target == NO_NODE:
            self.outputs[cedge.output] = token.value
            return NO_NODE
        queue = self.queues[edge]
        if queue is None:
            queue = self.queues[edge] = deque()
        queue.append(token)
        self.live[edge] += 1
        return cedge.target

    def enqueue_token(self, edge: int, token: Token) -> None:
        queue = self.queues[edge]
        if queue is None:
            queue = self.queues[edge] = deque()
        queue.append(token)
        self.live[edge] += 1

    def take(self, edge: int) -> Token:
        """Take the oldest live token from ``edge`` (stale shared offers are dropped on the way)."""
        queue = self.queues[edge]
        token = queue.popleft()
        while not token.alive:
            token = queue.popleft()
        if not queue:  # an empty deque is 600 bytes: one per edge of a 100,000-node chain was most of a run
            self.queues[edge] = None
        token.alive = False
        self.live[edge] -= 1
        if token.edges is not None:
            live = self.live
            for other in token.edges:
                if other != edge:
                    live[other] -= 1
        self.active -= 1
        return token

    def take_any(self, node: CNode) -> Token:
        """One token from the first incoming edge that has one (merge, decision, fork, finals)."""
        live = self.live
        for group in node.groups:
            for edge in group.edges:
                if live[edge]:
                    return self.take(edge)
        raise LookupError(f"{node.id} has no token")  # callers check readiness first

    def take_group(self, group: InputGroup) -> list[Token]:
        """The tokens one input group consumes: ``weight`` from a control edge, one for a pin."""
        if group.pin is None:
            return [self.take(group.edges[0]) for _ in range(group.weight)]
        for edge in group.edges:
            if self.live[edge]:
                return [self.take(edge)]
        raise LookupError(f"input {group.pin} has no token")  # callers check readiness first

    def tokens_on(self, edge: int) -> list[Token]:
        return [t for t in self.queues[edge] or () if t.alive]

    # --- readiness ------------------------------------------------------------------------------

    def ready(self, node: CNode) -> bool:
        """fUML firing rule for ``node`` given the tokens on its incoming edges."""
        live = self.live
        groups = node.groups
        if not groups:
            return self.counts[node.index] == 0 and node.decision_input is None
        if node.any_input:
            if node.decision_input is not None and not live[node.decision_input]:
                return False
            for group in groups:
                for edge in group.edges:
                    if live[edge] >= group.weight:
                        return True
            return False
        for group in groups:
            if group.pin is None:
                if live[group.edges[0]] < group.weight:
                    return False
            else:
                for edge in group.edges:
                    if live[edge]:
                        break
                else:
                    return False
        return True

    def missing_inputs(self, node: CNode) -> list[str]:
        """The incoming edges that still lack a token, for deadlock reports."""
        missing = []
        for group in node.groups:
            if not any(self.live[e] >= group.weight for e in group.edges):
                missing.append(" | ".join(self.compiled.edge_text(e) for e in group.edges))
        return missing


class Running:
    """An action that fired: waiting for its lane (``event`` None) or running until its end."""

    __slots__ = ("execution", "node", "args", "cause", "event", "outputs", "alive")

    def __init__(self, execution: Execution, node: CNode, args: dict[str, Any], cause: int | None):
        self.execution = execution
        self.node = node
        self.args = args
        self.cause = cause
        self.event: int | None = None
        self.outputs: Mapping[str, Any] = {}
        self.alive = True


class LaneState:
    """A sequential lane: the action holding it, those waiting, the event that last held it."""

    __slots__ = ("holder", "waiting", "last_event")

    def __init__(self) -> None:
        self.holder: Running | None = None
        self.waiting: deque[Running] = deque()
        self.last_event: int | None = None
