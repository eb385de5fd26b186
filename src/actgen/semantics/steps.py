"""Per-node step closures: one node's firing rule specialised once for its shape.

``Run.try_fire`` with ``FIRE`` is the general rule: every step re-reads the node's kind, input
groups and guards. Most nodes of real and benchmark models have a plain shape (one edge per
input, weight 1, no guard on the way out), and for those the closures built here do exactly what
the general rule does (same readiness test, the same tokens taken and offered in the same order,
the same events, counts and steps) with the node's constants bound once. A node of any other
shape steps through the general rule. ``SPECIALISED`` maps a node kind to its builder; a builder
returns None for a shape it does not handle.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from actgen.model.elements import NodeKind
from actgen.semantics.builtins import Builtin, BuiltinError
from actgen.semantics.compiled import NO_NODE, CNode, CompiledActivity
from actgen.semantics.firing import block_token, guard_holds, offer_shared
from actgen.semantics.state import Execution, RunFailure, Token
from actgen.semantics.timed import timed_action, too_many
from actgen.semantics.trace import EventKind

if TYPE_CHECKING:
    from actgen.semantics.executor import Run

# A step may return the node to run next in the same execution, instead of queueing it, when the
# queue is empty and the policy is ``ordered`` (the node would be popped next anyway).
Step = Callable[["Run", Execution], "int | None"]
Builder = Callable[[CompiledActivity, CNode], "Step | None"]
Offer = Callable[["Run", Execution, Token], None]  # also a merge's or decision's firing, given its token
_ACTION = EventKind.ACTION
_ACTION_NODE = NodeKind.ACTION  # (an enum member's lookup costs 0.2 us: once, not per node)
_INF = float("inf")


def _general(node: CNode) -> Step:
    def step(run: Run, execution: Execution) -> None:
        run.try_fire(execution, node)

    return step


def _plain_inputs(node: CNode) -> tuple[int, ...] | None:
    """The incoming edges, one per input group, when every group is one edge of weight 1."""
    groups = node.groups
    if not groups or node.decision_input is not None:
        return None
    if len(groups) == 1:  # the common case, without a generator
        group = groups[0]
        return (group.edges[0],) if len(group.edges) == 1 and group.weight == 1 else None
    if any(len(g.edges) != 1 or g.weight != 1 for g in node.groups):
        return None
    return tuple(g.edges[0] for g in node.groups)


def _unguarded(compiled: CompiledActivity, node: CNode) -> bool:
    return all(compiled.edges[e].guard is None for e in node.outgoing)


def _no_outputs(builtin: Builtin) -> dict[str, Any] | None:
    """Built-ins are pure: one that takes no inputs and gives no outputs (``noop``) needs no call
    per firing. Anything else, including one that fails without inputs (in whatever way: it
    fails again, and the same way, when it fires), is called every time."""
    try:
        outputs = builtin({})
    except Exception:  # noqa: BLE001 - any failure: leave it to the firing, which reports it
        return None
    return outputs if outputs == {} else None


def _action(compiled: CompiledActivity, node: CNode) -> Step | None:
    """An action: instant built-ins end as they fire; timed ones with one control edge in start."""
    return _instant_action(compiled, node) if node.instant else timed_action(compiled, node)


def _instant_action(compiled: CompiledActivity, node: CNode) -> Step | None:
    """A built-in that ends as it fires (``Run.compute_now``), with plain inputs, unguarded outputs."""
    inputs = _plain_inputs(node)
    if inputs is None or not _unguarded(compiled, node):
        return None
    assert node.builtin is not None
    takes = tuple((g.edges[0], g.pin) for g in node.groups)
    needs_args = bool(any(pin is not None for _e, pin in takes) or node.literal_args or node.param_args)
    constant = _no_outputs(node.builtin) if not needs_args else None
    outs = tuple((e.index, e.target, e.source_pin, e.output) for e in (compiled.edges[i] for i in node.outgoing))
    one_control = len(takes) == 1 and takes[0][1] is None
    one_link = len(outs) == 1 and outs[0][1] != NO_NODE and outs[0][2] is None
    if one_control and constant is not None and not node.pins and one_link:
        return _link(compiled, node, inputs[0], outs[0][0], outs[0][1])
    return _instant_step(compiled, node, inputs, constant)


def _instant_step(compiled: CompiledActivity, node: CNode, inputs: tuple[int, ...], constant: dict | None) -> Step:
    """The general instant step for one plain-shaped built-in node, its constants bound once."""
    index, builtin, op, lane, node_id, label = node.index, node.builtin, node.op, node.lane, node.id, node.label
    takes = tuple((g.edges[0], g.pin) for g in node.groups)
    needs_args = bool(any(pin is not None for _e, pin in takes) or node.literal_args or node.param_args)
    env_pins = tuple((pin, f"{node_id}.{pin}") for pin in node.pins)
    outs = tuple((e.index, e.target, e.source_pin, e.output) for e in (compiled.edges[i] for i in node.outgoing))
    activity_name = compiled.activity.name
    first, rest, first_pin = inputs[0], inputs[1:], takes[0][1]
    assert builtin is not None

    def step(run: Run, execution: Execution) -> None:
        live = execution.live
        if not live[first]:
            return
        for edge in rest:
            if not live[edge]:
                return
        run.steps += 1
        if run.steps > run.max_steps:
            raise too_many(run, execution, node)
        execution.counts[index] += 1
        if not rest:  # one input: a control edge or a pin
            token = execution.take(first)
            cause = token.cause
            pins: dict[str, Any] = {} if first_pin is None else {first_pin: token.value}
        else:
            pins, causes = {}, []
            for edge, pin in takes:
                token = execution.take(edge)
                causes.append(token.cause)
                if pin is not None:
                    pins[pin] = token.value
            cause = causes[0] if len(causes) == 1 else run.latest(causes)
        path = f"{execution.path}/{node_id}"
        if constant is not None:
            outputs = constant
        else:
            try:
                outputs = builtin(execution.arguments(node, pins) if needs_args else {})
            except BuiltinError as exc:
                raise RunFailure(f"{path}: {op}: {exc}") from None
        events = run.events
        now = run.now
        events.append((now, now, lane, node_id, path, activity_name, _ACTION,
                       execution.action_label or label, op, execution.depth, cause, False, None))
        cause = execution.last_cause = len(events) - 1
        if env_pins:
            env = execution.env
            for pin, dotted in env_pins:
                env[pin] = env[dotted] = outputs.get(pin)
        queues, queued = execution.queues, execution.queued
        for edge, target, pin, output in outs:
            value = outputs.get(pin) if pin is not None else None
            if target == NO_NODE:
                execution.outputs[output] = value
                continue
            queue = queues[edge]
            if queue is None:
                queue = queues[edge] = deque()
            queue.append(Token(value, pin is not None, cause))
            live[edge] += 1
            execution.active += 1
            if not queued[target]:
                queued[target] = True
                run.ready.append((execution, target))
        if live[first] and all(live[edge] for edge in rest):
            run.enqueue(execution, index)
        if execution.active == 0:
            run.maybe_finish(execution)

    return step


def _link(compiled: CompiledActivity, node: CNode, into: int, out: int, target: int) -> Step:
    """The commonest action of all: one control edge in, one out, nothing computed (a ``noop``
    link of a chain). The same as the general instant step, with its constant parts dropped."""
    index, op, lane, node_id, label = node.index, node.op, node.lane, node.id, node.label
    activity_name = compiled.activity.name

    def step(run: Run, execution: Execution) -> int | None:
        live = execution.live
        if not live[into]:
            return None
        run.steps += 1
        if run.steps > run.max_steps:
            raise too_many(run, execution, node)
        execution.counts[index] += 1
        queues = execution.queues
        token = queues[into].popleft()
        if token.alive and token.edges is None:  # Execution.take, its common case inlined
            token.alive = False
            live[into] -= 1
            if not queues[into]:
                queues[into] = None
        else:
            queues[into].appendleft(token)
            token = execution.take(into)
            execution.active += 1  # take counted it off; the token put below is still one
        events = run.events
        now = run.now
        events.append((now, now, lane, node_id, f"{execution.path}/{node_id}", activity_name, _ACTION,
                       execution.action_label or label, op, execution.depth, token.cause, False, None))
        cause = execution.last_cause = len(events) - 1
        queue = queues[out]
        if queue is None:
            queue = queues[out] = deque()
        queue.append(Token(None, False, cause))
        live[out] += 1
        # one token taken, one put on an edge into a node: ``active`` is unchanged and above 0
        queued, ready = execution.queued, run.ready
        if not live[into] and not ready and run.chaining:
            return target  # it would be the only node in the queue, popped next: run it now
        if not queued[target]:
            queued[target] = True
            ready.append((execution, target))
        if live[into] and not queued[index]:
            queued[index] = True
            ready.append((execution, index))
        return None

    return step


def _offer(compiled: CompiledActivity, node: CNode, edges: tuple[int, ...]) -> Offer:
    """``offer_shared`` over fixed edges; the usual case, one edge into a node, inlined."""
    if len(edges) != 1 or compiled.edges[edges[0]].target == NO_NODE:
        return lambda run, execution, token: offer_shared(run, execution, node, token, edges)
    edge, target = edges[0], compiled.edges[edges[0]].target

    def offer(run: Run, execution: Execution, token: Token) -> None:
        queue = execution.queues[edge]
        if queue is None:
            queue = execution.queues[edge] = deque()
        queue.append(Token(token.value, token.is_object, token.cause))
        execution.live[edge] += 1
        execution.active += 1
        queued = execution.queued
        if not queued[target]:
            queued[target] = True
            run.ready.append((execution, target))

    return offer


def _any_input(build: Callable[[CompiledActivity, CNode], Offer | None]) -> Builder:
    """A merge or decision: fires on the first incoming edge with a token, then re-arms."""

    def builder(compiled: CompiledActivity, node: CNode) -> Step | None:
        inputs = _plain_inputs(node)
        fire = build(compiled, node) if inputs is not None else None
        if fire is None:
            return None
        index = node.index

        def step(run: Run, execution: Execution) -> None:
            live = execution.live
            for edge in inputs:
                if live[edge]:
                    break
            else:
                return
            run.steps += 1
            if run.steps > run.max_steps:
                raise too_many(run, execution, node)
            execution.counts[index] += 1
            fire(run, execution, execution.take(edge))
            for edge in inputs:
                if live[edge]:
                    run.enqueue(execution, index)
                    break
            if execution.active == 0:
                run.maybe_finish(execution)

        return step

    return builder


def _merge(compiled: CompiledActivity, node: CNode) -> Offer | None:
    if not _unguarded(compiled, node):
        return None
    return _offer(compiled, node, node.outgoing)


def _decision(compiled: CompiledActivity, node: CNode) -> Offer:
    branches = tuple(compiled.edges[e] for e in node.outgoing if not compiled.edges[e].is_else)
    otherwise = tuple(e for e in node.outgoing if compiled.edges[e].is_else)
    decision_name = node.decision_name
    offers = {edge: _offer(compiled, node, (edge,)) for edge in node.outgoing}

    def fire(run: Run, execution: Execution, token: Token) -> None:
        has_value, value = token.is_object, token.value
        if decision_name is not None:
            has_value, value = True, execution.env.get(decision_name)
        chosen: list[int] | tuple[int, ...] = [
            e.index for e in branches if guard_holds(run, execution, e, value, has_value)]
        chosen = chosen or otherwise
        if not chosen:
            block_token(execution, node, f"no branch guard holds (decision value {value!r})")
            return
        if len(chosen) == 1:
            offers[chosen[0]](run, execution, token)
        else:
            offer_shared(run, execution, node, token, chosen)

    return fire


def _join(compiled: CompiledActivity, node: CNode) -> Step | None:
    inputs = _plain_inputs(node)
    if inputs is None or not _unguarded(compiled, node):
        return None
    index, offer = node.index, _offer(compiled, node, node.outgoing)

    def step(run: Run, execution: Execution) -> None:
        live = execution.live
        for edge in inputs:
            if not live[edge]:
                return
        run.steps += 1
        if run.steps > run.max_steps:
            raise too_many(run, execution, node)
        execution.counts[index] += 1
        taken = [execution.take(edge) for edge in inputs]
        objects = [t for t in taken if t.is_object]
        for token in objects or [Token(None, False, run.latest(t.cause for t in taken))]:
            offer(run, execution, token)
        for edge in inputs:
            if not live[edge]:
                break
        else:
            run.enqueue(execution, index)
        if execution.active == 0:
            run.maybe_finish(execution)

    return step


SPECIALISED: dict[NodeKind, Builder] = {
    NodeKind.ACTION: _action,
    NodeKind.MERGE: _any_input(_merge),
    NodeKind.DECISION: _any_input(_decision),
    NodeKind.JOIN: _join,
}


def steps_of(compiled: CompiledActivity) -> list[Step]:
    """The step of every node of ``compiled`` (built on first use, kept with the compiled form)."""
    steps = compiled.steps
    if steps is None:
        steps = compiled.steps = []
        append, specialised = steps.append, SPECIALISED
        action = specialised.get(_ACTION_NODE)  # the commonest kind's builder, not an enum hash per node
        for node in compiled.nodes:
            builder = action if node.kind is _ACTION_NODE else specialised.get(node.kind)
            append((builder and builder(compiled, node)) or _general(node))
    return steps
