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
from heapq import heappush
from types import MethodType
from typing import TYPE_CHECKING, Any

from actgen.model.elements import NodeKind
from actgen.semantics.builtins import Builtin, BuiltinError
from actgen.semantics.compiled import NO_NODE, CNode, CompiledActivity
from actgen.semantics.console import CONSOLE_OPS
from actgen.semantics.firing import block_token, guard_holds, offer_shared
from actgen.semantics.state import Execution, LaneState, RunFailure, Running, Token
from actgen.semantics.trace import EventKind

if TYPE_CHECKING:
    from actgen.semantics.executor import Run

# A step may return the node to run next in the same execution, instead of queueing it, when the
# queue is empty and the policy is ``ordered`` (the node would be popped next anyway).
Step = Callable[["Run", Execution], "int | None"]
Builder = Callable[[CompiledActivity, CNode], "Step | None"]
Offer = Callable[["Run", Execution, Token], None]  # also a merge's or decision's firing, given its token
# A plain timed action's constants, shared by its step and its end (``finish_plain``): the node,
# its number, its edge in, whether nothing is asked (``unasked``), its edge out, the edge's target
# and the lane it releases (the last three None when its end is not of ``_constants``' shape).
Constants = tuple[CNode, int, int, bool, "int | None", "int | None", "str | None"]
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


def _too_many(run: Run, execution: Execution, node: CNode) -> RunFailure:
    """The ``max_steps`` failure, worded as ``Run.try_fire`` words it."""
    return RunFailure(
        f"stopped after {run.max_steps} steps (max_steps) at {execution.node_path(node)}: the run does not end; "
        "raise --max-steps if the model really needs more"
    )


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
    return _instant_action(compiled, node) if node.instant else _timed_action(compiled, node)


def _timed_action(compiled: CompiledActivity, node: CNode) -> Step | None:
    """A timed action whose one input is one control edge: ``Run.try_fire`` and ``fire_action``
    for that shape (ready when the edge has a token and the node is not running), then
    ``Run.start_action``, which takes its lane or waits for it. A device operation of fixed
    duration without ``$`` arguments, when the handler is exactly ``DefaultDevices`` (its answer
    is the nominal time and no outputs, so nothing is asked), starts here: ``start_action`` and
    ``begin`` for that case, the same lane, event and completion."""
    groups = node.groups if node.decision_input is None and node.kind is _ACTION_NODE else ()
    group = groups[0] if len(groups) == 1 else None
    if group is None or group.pin is not None or group.weight != 1 or len(group.edges) != 1:  # (_plain_inputs')
        return None
    into, duration = group.edges[0], node.duration
    unasked = (
        node.builtin is None
        and node.op not in CONSOLE_OPS
        and not node.param_args
        and duration.__class__ is float
        and 0.0 <= duration < _INF  # else the general path fails the run, naming the node
    )
    constants = _constants(compiled, node, into, unasked)
    node.finish = constants if constants[4] is not None else None
    return MethodType(_timed_step, constants)


def _timed_step(constants: Constants, run: Run, execution: Execution) -> None:
    """The step of every timed action ``_timed_action`` accepts: one function, the node's
    ``Constants`` bound to it (a bound method: a closure per node, or a function with its
    constants as defaults, cost three times the memory and time to make for 100,000 nodes)."""
    node, index, into, unasked, _out, _target, _lane = constants
    live = execution.live
    if execution.busy[index] or not live[into]:
        return
    run.steps += 1
    if run.steps > run.max_steps:
        raise _too_many(run, execution, node)
    execution.counts[index] += 1
    queues = execution.queues
    token = queues[into].popleft()
    if token.alive and token.edges is None:  # Execution.take, its common case inlined
        token.alive = False
        live[into] -= 1
        if not queues[into]:
            queues[into] = None
        # the token taken and the action started: ``active`` is unchanged
    else:
        queues[into].appendleft(token)
        token = execution.take(into)
        execution.active += 1  # take counted it off; the running action counts it back
    cause = token.cause
    if not unasked or not run.timing_only:
        execution.active -= 1  # start_action counts the running action itself
        run.start_action(execution, node, {}, cause)
    else:
        literal = node.literal_args
        running = Running(execution, node, dict(literal) if literal else {}, cause)  # (its outputs: {})
        execution.busy[index] = True
        execution.running[index] = running
        lane = None
        lane_name = node.lane
        if lane_name is not None and node.sequential:
            lane = run.lanes.get(lane_name)
            if lane is None:
                lane = run.lanes[lane_name] = LaneState()
        if lane is None or lane.holder is None:
            events = run.events
            if lane is not None:
                lane.holder = running
                last = lane.last_event
                if last is not None and events[last][1] > (events[cause][1] if cause is not None else -1.0):
                    cause = last
            now = run.now
            end = now + node.duration
            events.append((now, end, lane_name, node.id, f"{execution.path}/{node.id}",  # an event row
                           execution.compiled.activity.name, _ACTION, execution.action_label or node.label,
                           node.op, execution.depth, cause, False, None))  # fmt: skip
            running.event = len(events) - 1
            run.seq += 1
            heappush(run.heap, (end, run.seq, running))
        else:
            lane.waiting.append(running)
    if execution.active == 0 and not execution.done:
        run.maybe_finish(execution)


def _constants(compiled: CompiledActivity, node: CNode, into: int, unasked: bool) -> Constants:
    """The ``Constants`` of a timed action with one control edge in (``into``); what
    ``finish_plain`` needs (the edge out, its target, the lane released) only when the action has
    no output pins and one unguarded edge out to a node, else Nones."""
    edge = compiled.edges[node.outgoing[0]] if len(node.outgoing) == 1 else None
    if node.pins or edge is None or edge.guard is not None or edge.source_pin is not None or edge.target == NO_NODE:
        return node, node.index, into, unasked, None, None, None
    lane = node.lane if node.sequential else None  # release_lane's lanes only
    return node, node.index, into, unasked, edge.index, edge.target, lane


def finish_plain(run: Run, running: Running, ends: Constants) -> None:
    """``Run.complete_action`` for the shape ``_constants`` accepts (``ends``: the node's constants,
    ``CNode.finish``): the lane released (the next waiting action begins), one control token put
    on the edge out, the target and the node itself queued in that order; like a step, it runs
    the target at once when the target alone would be in the queue. One function with the node's
    numbers, not a closure per node (a closure costs 1 us to make)."""
    _node, index, into, _unasked, out, target, lane_name = ends
    execution = running.execution
    running.alive = False
    execution.busy[index] = False
    del execution.running[index]
    event = execution.last_cause = running.event
    if lane_name is not None:
        lane = run.lanes[lane_name]
        if lane.holder is running:
            lane.last_event = event
            lane.holder = None
            if lane.waiting:
                lane.holder = run.pick(lane.waiting, run.rng)
                run.begin(lane.holder)
    queues = execution.queues
    queue = queues[out]
    if queue is None:
        queue = queues[out] = deque()
    queue.append(Token(None, False, event))
    live, ready = execution.live, run.ready
    live[out] += 1
    # the running action ended, one token was put on an edge into a node: ``active`` is unchanged
    if not live[into] and not ready and run.chaining:  # it would be popped next: run it now
        step, node = execution.step, target
        while node is not None:  # a step may hand over the node to run next (Step)
            node = step[node](run, execution)
        return
    queued = execution.queued
    if not queued[target]:
        queued[target] = True
        ready.append((execution, target))
    if live[into] and not queued[index]:
        queued[index] = True
        ready.append((execution, index))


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
            raise _too_many(run, execution, node)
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
        events.append(
            (
                now,
                now,
                lane,
                node_id,
                path,
                activity_name,
                _ACTION,
                execution.action_label or label,
                op,
                execution.depth,
                cause,
                False,
                None,
            )
        )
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
            raise _too_many(run, execution, node)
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
        events.append(
            (
                now,
                now,
                lane,
                node_id,
                f"{execution.path}/{node_id}",
                activity_name,
                _ACTION,
                execution.action_label or label,
                op,
                execution.depth,
                token.cause,
                False,
                None,
            )
        )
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
                raise _too_many(run, execution, node)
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
            e.index for e in branches if guard_holds(run, execution, e, value, has_value)
        ]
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
            raise _too_many(run, execution, node)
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
            if node.kind is _ACTION_NODE:
                if action is _action:  # (its own choice, without the call)
                    step = _instant_action(compiled, node) if node.instant else _timed_action(compiled, node)
                else:
                    step = action(compiled, node) if action is not None else None
            else:
                builder = specialised.get(node.kind)
                step = builder(compiled, node) if builder is not None else None
            append(step or _general(node))
    return steps
