"""The token-flow executor: fUML token game plus simulated time, lanes, devices and nested calls.

``execute(library, name, inputs)`` plays one activity to its end. Zero-time steps (control nodes,
calls, send/accept) fire from a ready queue whose order is a policy (``ordered``: first enabled,
first fired; ``random``: seeded choice), never an accident of dict order. Actions take time: each
occupies its lane (a global lifeline by name, sequential unless the declaring activity says
``concurrent: true``) and ends through a heap of timed completions. A call runs its callee as a
nested execution; an activity final ends its own execution and everything below it.
"""

from __future__ import annotations

import heapq
import random
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from functools import partial
from typing import Any

from actgen.errors import InputError
from actgen.gcpause import paused_gc
from actgen.model.elements import NodeKind
from actgen.semantics.builtins import BuiltinError
from actgen.semantics.compiled import CNode, CompiledActivity, compiled
from actgen.semantics.console import CONSOLE_OPS, Console
from actgen.semantics.devices import DefaultDevices, DeviceError, DeviceHandler, new_request
from actgen.semantics.firing import FIRE, block_token, guard_holds
from actgen.semantics.inputs import bind_inputs
from actgen.semantics.report import build_result, leftovers
from actgen.semantics.state import Execution, LaneState, RunFailure, Running, Token, check_duration
from actgen.semantics.steps import steps_of
from actgen.semantics.timed import finish_plain
from actgen.semantics.trace import EventKind, ExecutionResult, Row, Status, StuckToken

DEFAULT_MAX_STEPS = 1_000_000
_ACTION = EventKind.ACTION  # enum member lookups are slow in the hot path
_INF = float("inf")


def _pick_first(queue: deque, rng: random.Random) -> Any:
    return queue.popleft()


def _pick_random(queue: deque, rng: random.Random) -> Any:
    index = rng.randrange(len(queue))
    if index:
        queue[0], queue[index] = queue[index], queue[0]
    return queue.popleft()


POLICIES: dict[str, Callable[[deque, random.Random], Any]] = {"ordered": _pick_first, "random": _pick_random}


class Run:
    """The state of one run: clock, ready queue, timed completions, lanes, signals, trace."""

    def __init__(self, activities: Mapping[str, Any], devices: DeviceHandler, policy: str, seed: int, max_steps: int,
                 console: Console | None = None):
        self.activities = activities
        self.devices = devices
        self.timing_only = devices.__class__ is DefaultDevices  # exactly (a subclass may answer otherwise)
        self.console = console or Console()
        self.pick = POLICIES[policy]
        self.chaining = policy == "ordered"  # a step may run the node it alone made ready (steps.Step)
        self.rng = random.Random(seed)
        self.max_steps = max_steps
        self.steps, self.now = 0, 0.0
        self.ready: deque[tuple[Execution, int]] = deque()
        self.heap: list[tuple[float, int, Running]] = []
        self.seq = 0
        self.lanes: dict[str, LaneState] = {}
        self.signals: dict[str, deque[int | None]] = {}
        self.accepts: dict[str, list[tuple[Execution, int]]] = {}
        self.events: list[Row] = []  # trace.EventRows rows: start, end (1), ..., after (10), cancelled, outputs
        self.executions: list[Execution] = []
        self.stuck: list[StuckToken] = []
        self.env_templates: dict[str, dict[str, Any]] = {}

    # --- tokens ---------------------------------------------------------------------------------

    def enqueue(self, execution: Execution, node: int) -> None:
        if not execution.queued[node]:
            execution.queued[node] = True
            self.ready.append((execution, node))

    def put(self, execution: Execution, edge: int, token: Token) -> None:
        target = execution.put(edge, token)
        if target >= 0:
            execution.active += 1
            self.enqueue(execution, target)

    def put_shared(self, execution: Execution, edges: Iterable[int], value: Any, is_object: bool,
                   cause: int | None) -> None:
        """One token offered on several edges (initial, merge, join, decision): first taker wins."""
        cedges = execution.compiled.edges
        targets = []
        for edge in edges:
            if cedges[edge].target < 0:
                execution.outputs[cedges[edge].output] = value
            else:
                targets.append(edge)
        if not targets:
            return
        token = Token(value, is_object, cause, tuple(targets) if len(targets) > 1 else None)
        for edge in targets:
            execution.enqueue_token(edge, token)
            self.enqueue(execution, cedges[edge].target)
        execution.active += 1

    def latest(self, causes: Iterable[int | None]) -> int | None:
        """The cause whose event ended last (ties: the first seen)."""
        best, best_end = None, -1.0
        events = self.events
        for cause in causes:
            if cause is not None and events[cause][1] > best_end:
                best, best_end = cause, events[cause][1]
        return best

    def take_inputs(self, execution: Execution, node: CNode) -> tuple[dict[str, Any], int | None]:
        """Consume one token per control edge and one value per input pin (fUML input pins)."""
        groups = node.groups
        if len(groups) == 1 and groups[0].pin is None and groups[0].weight == 1:
            return {}, execution.take(groups[0].edges[0]).cause  # one control edge: the common case
        values: dict[str, Any] = {}
        causes = []
        for group in groups:
            for token in execution.take_group(group):
                causes.append(token.cause)
                if group.pin is not None:
                    values[group.pin] = token.value
        if not node.groups:
            return values, execution.start_cause
        return values, causes[0] if len(causes) == 1 else self.latest(causes)

    def produce(self, execution: Execution, node: CNode, outputs: Mapping[str, Any], pins: Iterable[str],
                cause: int | None) -> None:
        """Record a node's output pins for guards, then offer its tokens on every outgoing edge."""
        env = execution.env
        for pin in pins:
            env[pin] = env[f"{node.id}.{pin}"] = outputs.get(pin)
        edges = execution.compiled.edges
        filtered = placed = False
        for index in node.outgoing:
            edge = edges[index]
            pin = edge.source_pin
            token = Token(outputs.get(pin), True, cause) if pin is not None else Token(None, False, cause)
            if edge.guard is not None and not guard_holds(self, execution, edge, token.value, False):
                filtered = True
                continue
            placed = True
            target = execution.put(index, token)
            if target >= 0:
                execution.active += 1
                if not execution.queued[target]:
                    execution.queued[target] = True
                    self.ready.append((execution, target))
        if filtered and not placed:
            block_token(execution, node, "no outgoing guard holds")

    # --- the loop -------------------------------------------------------------------------------

    def run(self, root: Execution) -> None:
        ready, heap = self.ready, self.heap
        # ordered: the deque's own popleft, no Python call per step
        next_ready = ready.popleft if self.pick is _pick_first else partial(self.pick, ready, self.rng)
        while not root.done:
            if ready:
                execution, node = next_ready()
                execution.queued[node] = False
                if not execution.done:
                    step = execution.step
                    node = step[node](self, execution)
                    while node is not None:  # a step handed over the node to run next
                        node = step[node](self, execution)
            elif heap:
                time, _seq, running = heapq.heappop(heap)
                if running.alive:
                    self.now = time
                    ends = running.node.finish  # a plain timed action's (timed.finish_plain)
                    if ends is None:
                        self.complete_action(running)
                    else:
                        finish_plain(self, running, ends)
            else:
                return

    def try_fire(self, execution: Execution, node: CNode) -> None:
        index = node.index
        if execution.busy[index]:
            return
        if node.is_accept:
            if (node.groups and not execution.ready(node)) or not self.signals.get(node.signal):
                return
        elif not execution.ready(node):
            return
        self.steps += 1
        if self.steps > self.max_steps:
            raise RunFailure(f"stopped after {self.max_steps} steps (max_steps) at {execution.node_path(node)}: the "
                             "run does not end; raise --max-steps if the model really needs more")
        if not node.groups and not node.is_accept:
            execution.active -= 1  # a start node's implicit token
        execution.counts[index] += 1
        fire = node.fire
        if fire is None:
            fire = node.fire = FIRE[node.kind]
        fire(self, execution, node)
        if not execution.done:
            if not execution.busy[index] and node.groups and execution.ready(node):
                self.enqueue(execution, index)
            if execution.active == 0:
                self.maybe_finish(execution)

    # --- executions -----------------------------------------------------------------------------

    def env_template(self, compiled_activity: CompiledActivity) -> dict[str, Any]:
        """Every name a guard may read, preset to null: pins (bare and dotted) of nodes and calls."""
        template = self.env_templates.get(compiled_activity.name)
        if template is None:
            template = {}
            call = NodeKind.CALL  # (an enum member looked up once, not per node)
            for node in compiled_activity.nodes:
                if not node.pins and node.kind is not call:
                    continue  # most nodes: nothing a guard could read
                pins = list(node.pins)
                callee = self.activities.get(node.behavior) if node.kind is call else None
                if callee is not None:
                    pins += [p.name for p in callee.outputs]
                for pin in pins:
                    template[pin] = None
                    template[f"{node.id}.{pin}"] = None
            self.env_templates[compiled_activity.name] = template
        return template

    def start_execution(self, execution: Execution, params: dict[str, Any], cause: int | None) -> None:
        compiled_activity = execution.compiled
        execution.step = steps_of(compiled_activity)
        self.executions.append(execution)
        execution.params = params
        execution.env = dict(self.env_template(compiled_activity))
        execution.env.update(params)
        execution.start_cause = execution.last_cause = cause
        for edge in compiled_activity.param_edges:
            self.put(execution, edge, Token(params.get(compiled_activity.edges[edge].param), True, cause))
        for node in compiled_activity.roots:
            execution.active += 1
            self.enqueue(execution, node)
        execution.unfired_accepts = len(compiled_activity.root_accepts)
        accept = NodeKind.ACCEPT
        for node in compiled_activity.nodes:
            if node.kind is accept:
                self.accepts.setdefault(node.signal, []).append((execution, node.index))
        self.maybe_finish(execution)

    def maybe_finish(self, execution: Execution | None) -> None:
        """An execution with nothing left to do has completed: hand its outputs to the caller."""
        if execution is not None and not execution.done and execution.active == 0 and execution.unfired_accepts == 0:
            execution.done = True
            self.end_execution(execution)

    def end_execution(self, execution: Execution) -> None:
        parent = execution.parent
        if parent is None:
            return
        index = execution.call_node
        node = parent.compiled.nodes[index]
        events, at = self.events, execution.call_event  # the call's row: its end and the callee's outputs
        events[at] = (events[at][0], self.now, *events[at][2:12], dict(execution.outputs))
        parent.busy[index] = False
        parent.active -= 1
        parent.children.pop(index, None)
        cause = execution.last_cause
        parent.last_cause = self.latest((parent.last_cause, cause))
        pins = [p.name for p in execution.compiled.activity.outputs]
        self.produce(parent, node, execution.outputs, pins, cause)
        if parent.done:
            return
        if parent.ready(node):
            self.enqueue(parent, index)
        self.maybe_finish(parent)

    def terminate(self, execution: Execution, cause: int | None, final: CNode) -> None:
        """Activity final: stop this execution and everything below it; leftovers are improper."""
        self.stuck.extend(leftovers(self, execution, f"left when {execution.node_path(final)} ended the activity"))
        self.cancel(execution)
        execution.done = True
        execution.last_cause = cause if cause is not None else execution.last_cause
        self.end_execution(execution)

    def cancel(self, execution: Execution) -> None:
        """Drop everything running under ``execution``: actions, lane requests, nested calls."""
        stack, subtree = [execution], []
        while stack:
            current = stack.pop()
            subtree.append(current)
            stack.extend(current.children.values())
        started = []
        for current in subtree:
            for running in current.running.values():
                running.alive = False
                if running.event is None:
                    self.lanes[running.node.lane].waiting.remove(running)
                else:
                    started.append(running)
            current.running.clear()
            if current is not execution:
                current.done = True
                row = self.events[current.call_event]
                self.events[current.call_event] = (row[0], self.now, *row[2:])
            current.children.clear()
        for running in started:
            row = self.events[running.event]
            if row[1] > self.now:
                self.events[running.event] = (row[0], self.now, *row[2:11], True, row[12])
            self.release_lane(running)

    # --- actions --------------------------------------------------------------------------------

    def compute_now(self, execution: Execution, node: CNode, pins: dict[str, Any], cause: int | None) -> None:
        """A zero-time built-in outside sequential lanes ends the moment it starts: no lane, no heap."""
        path = f"{execution.path}/{node.id}"
        try:
            args = execution.arguments(node, pins) if pins or node.literal_args or node.param_args else {}
            outputs = node.builtin(args)
        except BuiltinError as exc:
            raise RunFailure(f"{path}: {node.op}: {exc}") from None
        events = self.events
        events.append((self.now, self.now, node.lane, node.id, path, execution.compiled.activity.name,
                       _ACTION, execution.action_label or node.label, node.op, execution.depth, cause, False, None))
        execution.last_cause = len(events) - 1
        self.produce(execution, node, outputs, node.pins, execution.last_cause)

    def start_action(self, execution: Execution, node: CNode, pins: dict[str, Any], cause: int | None) -> None:
        running = Running(execution, node, execution.arguments(node, pins), cause)
        execution.busy[node.index] = True
        execution.active += 1
        execution.running[node.index] = running
        if node.lane is not None and node.sequential:
            lane = self.lanes.get(node.lane)
            if lane is None:
                lane = self.lanes[node.lane] = LaneState()
            if lane.holder is not None:
                lane.waiting.append(running)
                return
            lane.holder = running
        self.begin(running)

    def begin(self, running: Running) -> None:
        """The action gets its lane now: ask the builtin or the device how long it takes."""
        execution, node = running.execution, running.node
        nominal = node.duration if node.duration.__class__ is float else execution.nominal_duration(node)
        path = f"{execution.path}/{node.id}"
        if node.builtin is not None:
            try:
                outputs = node.builtin(running.args)
            except BuiltinError as exc:
                raise RunFailure(f"{path}: {node.op}: {exc}") from None
            duration = nominal
        elif node.op in CONSOLE_OPS:  # fUML WriteLine / ReadLine: the run's own channels
            try:
                outputs = self.console.run(node.op, running.args)
            except BuiltinError as exc:
                raise RunFailure(f"{path}: {node.op}: {exc}") from None
            duration = nominal
        elif self.timing_only:  # DefaultDevices answers the nominal time, no outputs: no request needed
            duration, outputs = nominal, {}
            if not 0.0 <= duration < _INF:  # as the device path checks what a handler returned
                duration = check_duration(duration, path, f"the duration {type(self.devices).__name__} returned")
        else:
            duration, outputs = self.ask_device(execution, running, nominal, path)
        after = running.cause
        if node.lane is not None and node.sequential:
            last = self.lanes[node.lane].last_event  # Run.latest of (after, last), without the call
            if last is not None and self.events[last][1] > (self.events[after][1] if after is not None else -1.0):
                after = last
        label = execution.action_label or node.label
        self.events.append(
            (self.now, self.now + duration, node.lane, node.id, path, execution.compiled.activity.name,
             _ACTION, label, node.op, execution.depth, after, False, None)
        )
        running.event = len(self.events) - 1
        running.outputs = outputs
        self.seq += 1
        heapq.heappush(self.heap, (self.now + duration, self.seq, running))

    def ask_device(self, execution: Execution, running: Running, nominal: float, path: str) -> tuple[float, Any]:
        """One device operation: the handler's duration (checked) and output pins."""
        node = running.node
        model_node = execution.compiled.activity.nodes[node.index]
        request = new_request(node.op or "", running.args, node.lane, path, model_node, nominal, self.now)
        try:
            result = self.devices.run(request)
        except DeviceError as exc:
            raise RunFailure(f"{path}: device operation {node.op!r} failed: {exc}") from None
        duration = result.duration
        if duration.__class__ is not float or not 0.0 <= duration < _INF:  # NaN fails the test too
            duration = check_duration(duration, path, f"the duration {type(self.devices).__name__} returned")
        return duration, result.outputs or {}

    def complete_action(self, running: Running) -> None:
        execution, node = running.execution, running.node
        running.alive = False
        execution.busy[node.index] = False
        execution.active -= 1
        del execution.running[node.index]
        execution.last_cause = running.event
        if node.lane is not None:
            self.release_lane(running)
        self.produce(execution, node, running.outputs, node.pins, running.event)
        if node.groups and execution.ready(node):
            self.enqueue(execution, node.index)
        if execution.active == 0:
            self.maybe_finish(execution)

    def release_lane(self, running: Running) -> None:
        node = running.node
        if node.lane is None or not node.sequential:
            return
        lane = self.lanes[node.lane]
        if lane.holder is not running:
            return
        lane.last_event = running.event
        lane.holder = None
        if lane.waiting:
            lane.holder = self.pick(lane.waiting, self.rng)
            self.begin(lane.holder)

    # --- calls and signals ----------------------------------------------------------------------

    def start_call(self, execution: Execution, node: CNode, pins: dict[str, Any], cause: int | None) -> None:
        name = node.behavior or ""
        activity = self.activities.get(name)
        if activity is None:
            raise RunFailure(f"{execution.node_path(node)}: call to unknown behaviour {name!r}")
        args = execution.arguments(node, pins)
        params = {}
        for param in activity.parameters:
            if param.name in args:
                params[param.name] = args[param.name]
            elif param.has_default:
                params[param.name] = param.default
            else:
                raise RunFailure(f"{execution.node_path(node)}: call to {name!r} gives no value for parameter "
                                 f"{param.name!r}")
        count = execution.callee_counts.get(name, 0) + 1
        execution.callee_counts[name] = count
        path = f"{execution.path}/{name}" if count == 1 else f"{execution.path}/{name}#{count}"
        child = Execution(compiled(activity), path, execution, node.index, execution.depth + 1)
        child.action_label = node.label if child.compiled.single_action else ""
        execution.busy[node.index] = True
        execution.active += 1
        execution.children[node.index] = child
        self.events.append(
            (self.now, self.now, node.lane, node.id, path, execution.compiled.name, EventKind.CALL, node.label,
             name, execution.depth, None, False, None)
        )
        child.call_event = len(self.events) - 1
        self.start_execution(child, params, cause)

def execute(
    library: Any,
    name: str,
    inputs: Mapping[str, Any] | None = None,
    devices: DeviceHandler | None = None,
    seed: int = 0,
    policy: str = "ordered",
    max_steps: int = DEFAULT_MAX_STEPS,
    console_input: Iterable[str] | None = None,
) -> ExecutionResult:
    """Run activity ``name`` of ``library`` to its end and return the trace and outcome.
    ``console_input``: the lines fUML ReadLine returns (read lazily); WriteLine's are ``result.console``.
    Bad inputs (unknown activity or parameter, missing or mistyped input, unknown policy) raise
    ``InputError``; everything that happens during the run is reported in the result's status."""
    _check_options(policy, max_steps)
    activity = library.get(name)
    params = bind_inputs(activity, inputs)
    return run_compiled(compiled(activity), library.activities, params, devices, seed, policy, max_steps, console_input)


def _check_options(policy: str, max_steps: int) -> None:  # (InputError)
    if policy not in POLICIES:
        raise InputError(f"unknown policy {policy!r}; known policies: {', '.join(POLICIES)}")
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise InputError(f"max_steps must be a positive whole number, got {max_steps!r}")


def run_compiled(form: CompiledActivity, activities: Mapping[str, Any], params: dict[str, Any],
                 devices: DeviceHandler | None = None, seed: int = 0, policy: str = "ordered",
                 max_steps: int = DEFAULT_MAX_STEPS, console_input: Iterable[str] | None = None) -> ExecutionResult:
    """``execute`` of an activity already compiled, parameters bound (a plan from the cache)."""
    _check_options(policy, max_steps)
    with paused_gc():  # a run makes an event, token and record per step and frees little until it ends
        run = Run(activities, devices or DefaultDevices(), policy, seed, max_steps, Console(console_input))
        root = Execution(form, form.name, None, None, 0)
        try:
            run.start_execution(root, params, None)
            run.run(root)
        except RunFailure as exc:
            return build_result(run, root, Status.FAILED, str(exc))
        return build_result(run, root, None, "")
