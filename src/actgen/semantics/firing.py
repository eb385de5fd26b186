"""Firing rules, one function per node kind, registered in ``FIRE``.

Each function runs when its node is ready (see ``Execution.ready``) and moves tokens: control
nodes take no time and do not hold a lane; actions, calls and send/accept are handed to the run
(``executor.Run``), which owns time, lanes, devices and nested executions.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from actgen.model.elements import NodeKind
from actgen.model.expr import ExpressionError, Literal
from actgen.semantics.compiled import CEdge, CNode
from actgen.semantics.state import Execution, RunFailure, Token
from actgen.semantics.trace import EventKind

if TYPE_CHECKING:
    from actgen.semantics.executor import Run

Fire = Callable[["Run", Execution, CNode], None]


def guard_holds(run: Run, execution: Execution, edge: CEdge, value: Any, has_value: bool) -> bool:
    """A guard's verdict. With a decision value, a bare literal guard means equality (fUML)."""
    guard = edge.guard
    if guard is None:
        return True
    if has_value and isinstance(guard, Literal):
        return same_value(guard.value, value)
    env = execution.env
    previous = env.get("value", _ABSENT)
    env["value"] = value
    try:
        return bool(edge.test(env))
    except ExpressionError as exc:
        where = execution.compiled.activity.edges[edge.index].loc
        raise RunFailure(
            f"{where}: guard of edge {execution.compiled.edge_text(edge.index)} in {execution.path}: {exc}"
        ) from None
    finally:
        if previous is _ABSENT:
            del env["value"]
        else:
            env["value"] = previous


_ABSENT = object()


def same_value(a: Any, b: Any) -> bool:
    """Equality that keeps booleans apart from the numbers 0 and 1."""
    return a == b and isinstance(a, bool) == isinstance(b, bool)


def offer_shared(run: Run, execution: Execution, node: CNode, token: Token, edges: list[int] | tuple[int, ...]) -> None:
    """Offer one token on every edge of ``edges``: whichever target takes it first wins."""
    if not edges:
        return
    if len(edges) == 1:
        run.put(execution, edges[0], Token(token.value, token.is_object, token.cause))
        return
    run.put_shared(execution, edges, token.value, token.is_object, token.cause)


def block_token(execution: Execution, node: CNode, reason: str) -> None:
    """The token stays at ``node`` for good: the execution can never finish properly."""
    execution.blocked.append((node.index, reason[:200]))
    execution.active += 1


def _passing(run: Run, execution: Execution, node: CNode, token: Token) -> list[int]:
    """Outgoing edges whose guards let ``token`` through (guards on non-decision edges); when
    every guard is false the token is stuck here, not silently dropped."""
    edges = execution.compiled.edges
    passing = [e for e in node.outgoing if guard_holds(run, execution, edges[e], token.value, False)]
    if node.outgoing and not passing:
        block_token(execution, node, f"no outgoing guard holds (token value {token.value!r})")
    return passing


def fire_initial(run: Run, execution: Execution, node: CNode) -> None:
    token = Token(None, False, execution.start_cause)
    offer_shared(run, execution, node, token, _passing(run, execution, node, token))


def fire_merge(run: Run, execution: Execution, node: CNode) -> None:
    token = execution.take_any(node)
    offer_shared(run, execution, node, token, _passing(run, execution, node, token))


def fire_fork(run: Run, execution: Execution, node: CNode) -> None:
    token = execution.take_any(node)
    for edge in _passing(run, execution, node, token):
        run.put(execution, edge, Token(token.value, token.is_object, token.cause))


def fire_join(run: Run, execution: Execution, node: CNode) -> None:
    taken = [token for group in node.groups for token in execution.take_group(group)]
    cause = run.latest(t.cause for t in taken)
    objects = [t for t in taken if t.is_object]
    for token in objects or [Token(None, False, cause)]:
        offer_shared(run, execution, node, token, _passing(run, execution, node, token))


def fire_decision(run: Run, execution: Execution, node: CNode) -> None:
    token = execution.take_any(node)
    has_value, value = token.is_object, token.value
    if node.decision_input is not None:
        has_value, value = True, execution.take(node.decision_input).value
    elif node.decision_name is not None:
        has_value, value = True, execution.env.get(node.decision_name)
    edges = execution.compiled.edges
    chosen = [
        e for e in node.outgoing if not edges[e].is_else and guard_holds(run, execution, edges[e], value, has_value)
    ]
    if not chosen:
        chosen = [e for e in node.outgoing if edges[e].is_else]
    if not chosen:
        block_token(execution, node, f"no branch guard holds (decision value {value!r})")
        return
    offer_shared(run, execution, node, Token(token.value, token.is_object, token.cause), chosen)


def fire_flow_final(run: Run, execution: Execution, node: CNode) -> None:
    execution.take_any(node)


def fire_final(run: Run, execution: Execution, node: CNode) -> None:
    token = execution.take_any(node)
    run.terminate(execution, token.cause, node)


def fire_action(run: Run, execution: Execution, node: CNode) -> None:
    inputs, cause = run.take_inputs(execution, node)
    if node.instant:
        run.compute_now(execution, node, inputs, cause)
    else:
        run.start_action(execution, node, inputs, cause)


def fire_call(run: Run, execution: Execution, node: CNode) -> None:
    inputs, cause = run.take_inputs(execution, node)
    run.start_call(execution, node, inputs, cause)


def _instant(run: Run, execution: Execution, node: CNode, kind: EventKind, cause: int | None) -> None:
    run.events.append(
        (
            run.now,
            run.now,
            node.lane,
            node.id,
            execution.node_path(node),
            execution.compiled.name,
            kind,
            node.label,
            node.signal,
            execution.depth,
            cause,
            False,
            None,
        )
    )  # an event row (trace.EventRows)


def fire_send(run: Run, execution: Execution, node: CNode) -> None:
    """Post the signal (buffered until an accept takes it) and wake every accept of its name."""
    _inputs, cause = run.take_inputs(execution, node)
    _instant(run, execution, node, EventKind.SEND, cause)
    run.signals.setdefault(node.signal, deque()).append(cause)
    for waiter, index in run.accepts.get(node.signal, ()):
        if not waiter.done:
            run.enqueue(waiter, index)
    run.produce(execution, node, {}, (), cause)


def fire_accept(run: Run, execution: Execution, node: CNode) -> None:
    """Take one pending signal; an accept without incoming edges re-arms for the next one."""
    _inputs, cause = run.take_inputs(execution, node)
    cause = run.latest((cause, run.signals[node.signal].popleft()))
    if not node.groups and node.index not in execution.fired_accepts:
        execution.fired_accepts.add(node.index)
        execution.unfired_accepts -= 1
    _instant(run, execution, node, EventKind.ACCEPT, cause)
    run.produce(execution, node, {}, (), cause)
    if not node.groups and run.signals[node.signal]:
        run.enqueue(execution, node.index)


FIRE: dict[NodeKind, Fire] = {
    NodeKind.INITIAL: fire_initial,
    NodeKind.MERGE: fire_merge,
    NodeKind.FORK: fire_fork,
    NodeKind.JOIN: fire_join,
    NodeKind.DECISION: fire_decision,
    NodeKind.FLOW_FINAL: fire_flow_final,
    NodeKind.FINAL: fire_final,
    NodeKind.ACTION: fire_action,
    NodeKind.CALL: fire_call,
    NodeKind.SEND: fire_send,
    NodeKind.ACCEPT: fire_accept,
}
