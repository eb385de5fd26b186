"""The step of a timed action with one control edge in, and its end: the commonest node of a big
model (a device operation in a chain), so one function each for every such node, the node's
constants a tuple bound to them (``Constants``), not a closure per node (``steps.py`` builds them).
"""

from __future__ import annotations

from collections import deque
from heapq import heappush
from types import MethodType
from typing import TYPE_CHECKING

from actgen.model.elements import NodeKind
from actgen.semantics.console import CONSOLE_OPS
from actgen.semantics.form import NO_NODE, CNode, CompiledActivity
from actgen.semantics.state import Execution, LaneState, RunFailure, Running, Token
from actgen.semantics.trace import EventKind

if TYPE_CHECKING:
    from actgen.semantics.executor import Run

# A plain timed action's constants, shared by its step and its end (``finish_plain``): the node,
# its number, its edge in, whether nothing is asked (``unasked``), its edge out, the edge's target
# and the lane it releases (the last three None when its end is not of ``_constants``' shape).
Constants = tuple[CNode, int, int, bool, "int | None", "int | None", "str | None"]
_ACTION = EventKind.ACTION
_ACTION_NODE = NodeKind.ACTION
_INF = float("inf")


def too_many(run: Run, execution: Execution, node: CNode) -> RunFailure:
    """The ``max_steps`` failure, worded as ``Run.try_fire`` words it."""
    return RunFailure(
        f"stopped after {run.max_steps} steps (max_steps) at {execution.node_path(node)}: the run does not end; "
        "raise --max-steps if the model really needs more"
    )


def timed_action(compiled: CompiledActivity, node: CNode) -> MethodType | None:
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
    """The step of every timed action ``timed_action`` accepts: one function, the node's
    ``Constants`` bound to it (a bound method: a closure per node, or a function with its
    constants as defaults, cost three times the memory and time to make for 100,000 nodes)."""
    node, index, into, unasked, _out, _target, _lane = constants
    live = execution.live
    if execution.busy[index] or not live[into]:
        return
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
